//! Criterion benchmark of sweep throughput: 1 000 runs of the paper's cases through the
//! engine — simulation, Parquet output, compaction — at one and at two threads.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rollsweep::engine::{Options, Quiet};
use rollsweep::sweep::plan::Plan;

const SPEC: &str = r#"
name = "bench1000"
[manoeuvre]
kind = "case1"
[[axis]]
param = "manoeuvre"
values = ["case1", "case2"]
[[axis]]
param = "speed_kmh"
start = 40
stop = 138
step = 2
[[axis]]
param = "height_m"
start = 0.50
stop = 0.95
count = 10
"#;

fn plan() -> Plan {
    let (spec, inputs) = rollsweep::sweep::parse(std::path::Path::new("bench1000.toml"), SPEC).unwrap();
    Plan::from_spec(&spec, inputs, u64::MAX).unwrap()
}

fn throughput(c: &mut Criterion) {
    let plan = plan();
    assert_eq!(plan.total, 1000);
    let mut group = c.benchmark_group("sweep: 1000 runs of 12 s, output included");
    group.sample_size(10).throughput(Throughput::Elements(plan.total));
    for threads in [1, 2] {
        let dir = std::env::temp_dir().join(format!("rollsweep-criterion-{}-{threads}", std::process::id()));
        group.bench_function(format!("{threads} thread(s)"), |b| {
            b.iter(|| {
                let opts = Options { overwrite: true, ..Options::new(dir.clone(), threads) };
                rollsweep::jobs::run_plan(&plan, "bench1000.toml", SPEC, &opts, &Quiet).unwrap()
            })
        });
        let _ = std::fs::remove_dir_all(&dir);
    }
    group.finish();
}

criterion_group!(benches, throughput);
criterion_main!(benches);
