"""The Python API against the command line: the same answers, bit for bit, and tables
that cross without a copy. Run by .ci/run after `cargo test`, in a venv it prepares."""
import json
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import rollsweep

ROOT = Path(__file__).resolve().parents[2]
TYRE = ROOT / "sweeps" / "tyres" / "MagicFormula61_Parameters.tir"
BIN = ROOT / "target" / "release" / "rollsweep"


def cli(*args):
    return subprocess.run([str(BIN), *args], check=True, capture_output=True, text=True).stdout


def test_sim_equals_the_cli_key_for_key_and_bit_for_bit():
    ours = rollsweep.sim(case=3, speed_kmh=75, height_m=0.62, set={"spring_front_n_per_m": 40000})
    theirs = json.loads(cli("sim", "--case", "3", "--speed-kmh", "75", "--height-m", "0.62",
                            "--set", "spring_front_n_per_m=40000", "--json"))
    assert ours == theirs
    for key, value in theirs.items():
        if isinstance(value, float):
            assert ours[key].hex() == value.hex(), key


def test_a_coast_slows_the_car_and_its_trace_says_how_fast_it_went():
    run = rollsweep.sim(case=3, speed_kmh=80, speed="coast", trace=True)
    theirs = json.loads(cli("sim", "--case", "3", "--speed-kmh", "80", "--speed", "coast", "--json"))
    speed = run["speed"]
    assert speed == theirs["speed"]
    assert speed["final_kmh"] < speed["at_peak_roll_kmh"] < 80
    kmh = run["trace"].column("speed_kmh").to_pylist()
    assert kmh[0] == 80 and min(kmh) == kmh[-1] and abs(kmh[-1] - speed["final_kmh"]) < 0.5
    with pytest.raises(TypeError, match="brake_decel_g"):
        rollsweep.sim(case=3, speed="brake", brake_decel=0.3)


def test_braking_in_a_turn_on_a_tyre_file_equals_the_cli():
    """A speed program on a property-file vehicle runs in the file's combined slip."""
    ours = rollsweep.sim(vehicle="paper_sedan_mf61", manoeuvre="braking_in_turn", brake_decel_g=0.6)
    theirs = json.loads(cli("sim", "--vehicle", "paper_sedan_mf61", "--manoeuvre", "braking_in_turn",
                            "--brake-decel-g", "0.6", "--json"))
    assert ours == theirs
    assert ours["speed"]["final_kmh"] < ours["speed"]["at_peak_roll_kmh"] < 60


def test_threshold_and_calibrate_equal_the_cli():
    ours = rollsweep.threshold(case=2, amplitude_deg=8, height_m=0.9, axis="speed_kmh", range=[40, 200], tolerance=0.5)
    theirs = json.loads(cli("threshold", "--case", "2", "--amplitude-deg", "8", "--height-m", "0.9",
                            "--axis", "speed_kmh", "--range", "40", "200", "--tolerance", "0.5", "--json"))
    assert ours == theirs and ours["status"] == "found"
    ours = rollsweep.calibrate(case=1, speed_kmh=60, parameter="amplitude_deg", metric="peak_roll_deg",
                               target=4.84, range=[1, 15])
    theirs = json.loads(cli("calibrate", "--case", "1", "--speed-kmh", "60", "--parameter", "amplitude_deg",
                            "--metric", "peak_roll_deg", "--target", "4.84", "--range", "1", "15", "--json"))
    assert ours == theirs


def test_a_threshold_below_its_range_is_a_bound_not_a_value(tmp_path):
    ours = rollsweep.threshold(case=2, amplitude_deg=8, height_m=1.2, axis="speed_kmh", range=[40, 200])
    theirs = json.loads(cli("threshold", "--case", "2", "--amplitude-deg", "8", "--height-m", "1.2",
                            "--axis", "speed_kmh", "--range", "40", "200", "--json"))
    assert ours == theirs
    assert ours["status"] == "below_range" and ours["value"] is None and ours["bracket"] == [None, 40.0]
    spec = {"name": "below", "manoeuvre": {"kind": "case2", "amplitude_deg": 8},
            "threshold": {"axis": "speed_kmh", "range": [40, 200], "tolerance": 0.5, "criterion": "rollover"},
            "axis": [{"param": "height_m", "values": [0.9, 1.2]}]}
    table = rollsweep.sweep(spec, out=str(tmp_path / "below"), progress=False)
    rows = table.select(["status", "threshold_speed_kmh", "bracket_lo_speed_kmh", "bracket_hi_speed_kmh"]).to_pylist()
    assert rows[0]["status"] == "found"
    assert rows[1] == {"status": "below_range", "threshold_speed_kmh": None, "bracket_lo_speed_kmh": None,
                       "bracket_hi_speed_kmh": 40.0}
    manifest = json.loads((tmp_path / "below" / "manifest.json").read_text())
    assert (manifest["found"], manifest["below_range"]) == (1, 1)


def test_lane_change_equals_the_cli_and_hands_over_both_paths(tmp_path):
    chart = tmp_path / "path.png"
    ours = rollsweep.lane_change("iso3888-2", vehicle="ford_escort", set={"friction_scale": 0.9}, chart=str(chart))
    theirs = json.loads(cli("lane-change", "--standard", "iso3888-2", "--vehicle", "ford_escort",
                            "--set", "friction_scale=0.9", "--json"))
    for side in ("passing", "failing"):
        trace = ours[side].pop("trace")
        assert isinstance(trace, pa.Table) and {"x_m", "y_m", "yaw_deg"} <= set(trace.column_names)
    assert ours == theirs
    assert ours["passing"]["lane"]["passed"] and not ours["failing"]["lane"]["passed"]
    assert chart.read_bytes()[1:4] == b"PNG"
    run = rollsweep.sim(manoeuvre="iso3888-2", vehicle="ford_escort", set={"friction_scale": 0.9},
                        speed_kmh=ours["first_failing_kmh"])
    assert run["lane"]["cone_strikes"] > 0 or run["rollover"]
    with pytest.raises(ValueError, match="--preview-time-s: -1 is out of range"):
        rollsweep.lane_change("iso3888-1", preview_time_s=-1)


def test_an_error_names_the_keyword_not_a_flag_or_the_command_line():
    with pytest.raises(ValueError) as short:
        rollsweep.lane_change("iso3888-1", range_kmh=[50])
    assert str(short.value) == "range_kmh: give two numbers, LO and HI (got 1)"
    with pytest.raises(ValueError) as slow:
        rollsweep.sim(speed_kmh=-3)
    assert str(slow.value).startswith("keywords: 1 invalid value")
    for e in (short, slow):
        assert "--" not in str(e.value) and "command line" not in str(e.value)


def test_a_trace_comes_as_a_table():
    r = rollsweep.sim(case=1, trace=True, trace_rate_hz=50)
    t = r["trace"]
    assert isinstance(t, pa.Table)
    assert t.num_rows == 601 and "roll_deg" in t.column_names
    assert t.schema.field("roll_deg").metadata[b"unit"] == b"deg"


def test_sweep_equals_the_cli_runs_parquet_row_for_row(tmp_path):
    spec = ROOT / "sweeps" / "paper_case1.toml"
    cli("sweep", str(spec), "--out", str(tmp_path / "cli"), "--quiet")
    theirs = pq.read_table(tmp_path / "cli" / "runs.parquet")
    in_memory = rollsweep.sweep(spec, progress=False)
    on_disk = rollsweep.sweep(spec, out=tmp_path / "py", progress=False)
    for ours in (in_memory, on_disk):
        assert ours.schema.remove_metadata() == theirs.schema.remove_metadata()
        assert ours.to_pylist() == theirs.to_pylist()
        assert ours.schema.metadata[b"rollsweep.spec_hash"] == theirs.schema.metadata[b"rollsweep.spec_hash"]
    # The directory is the CLI's, byte for byte.
    assert (tmp_path / "py" / "runs.parquet").read_bytes() == (tmp_path / "cli" / "runs.parquet").read_bytes()
    # pandas and Polars take it as it comes.
    assert len(in_memory.to_pandas()) == 12
    pl = pytest.importorskip("polars")
    assert pl.from_arrow(in_memory).height == 12


def test_a_spec_as_text_or_dict_is_the_same_sweep():
    text = 'name = "d"\n[manoeuvre]\nkind = "case2"\n[sim]\nt_end_s = 3\n[[axis]]\nparam = "speed_kmh"\nvalues = [50, 70]\n'
    as_dict = {"name": "d", "manoeuvre": {"kind": "case2"}, "sim": {"t_end_s": 3},
               "axis": [{"param": "speed_kmh", "values": [50, 70]}]}
    a, b = rollsweep.sweep(text, progress=False), rollsweep.sweep(as_dict, progress=False)
    assert a.column("peak_roll_deg").to_pylist() == b.column("peak_roll_deg").to_pylist()


def test_tables_cross_without_a_copy():
    spec = {"name": "big", "manoeuvre": {"kind": "case2"}, "sim": {"t_end_s": 1},
            "axis": [{"param": "speed_kmh", "start": 40, "stop": 120, "count": 4000}]}
    before = pa.total_allocated_bytes()
    t = rollsweep.sweep(spec, progress=False)
    assert t.nbytes > 1_000_000
    # The buffers are Rust's: pyarrow's own pool allocated (almost) nothing for them.
    assert pa.total_allocated_bytes() - before < 10_000


def test_a_bad_spec_raises_with_every_problem():
    with pytest.raises(rollsweep.SpecError) as e:
        rollsweep.sweep('name = "x"\nspeeed_kmh = 3\n[manoeuvre]\nkind = "case1"\n')
    assert "did you mean `speed_kmh`?" in str(e.value)
    with pytest.raises(ValueError, match=r"`speed_kmh`: -3 is out of range: allowed is a number in \(0, 500\] km/h"):
        rollsweep.sim(speed_kmh=-3)
    with pytest.raises(TypeError, match="unexpected keyword argument 'wingspan'"):
        rollsweep.sim(wingspan=3)


def test_vehicles_and_params_are_tables():
    v = rollsweep.vehicles()
    assert v.column("name").to_pylist() == ["paper_sedan", "ford_escort", "bmw_320i", "vw_vanagon", "paper_sedan_mf61", "vw_vanagon_mf52"]
    p = rollsweep.params()
    assert "height_m" in p.column("parameter").to_pylist()


def test_vehicles_gives_a_vehicle_files_static_measures_as_the_command_line(tmp_path):
    suv = tmp_path / "suv.toml"
    suv.write_text('base = "vw_vanagon"\ncg_height_m = 0.8\n')
    t = rollsweep.vehicles(vehicle=suv)
    assert t.column("name").to_pylist() == [str(suv)]
    assert t.column("h_cg_m").to_pylist()[0] == pytest.approx(0.8, rel=1e-12)
    theirs = json.loads(cli("vehicles", "--vehicle", str(suv), "--json"))
    assert t.to_pylist() == theirs
    assert rollsweep.vehicles(vehicle=[suv, "bmw_320i"]).num_rows == 2
    with pytest.raises(FileNotFoundError, match="nope.toml"):
        rollsweep.vehicles(vehicle=tmp_path / "nope.toml")


def test_sensitivity_of_a_sampled_dataset(tmp_path):
    spec = {"name": "s", "speed_kmh": 70, "manoeuvre": {"kind": "case3", "amplitude_deg": 6.662363},
            "sim": {"t_end_s": 6}, "sample": {"method": "saltelli", "n": 16, "seed": 1,
            "param": [{"name": "height_m", "lo": 0.45, "hi": 0.85},
                      {"name": "sprung_mass_kg", "lo": 1392, "hi": 2088}]}}
    rollsweep.sweep(spec, out=tmp_path / "s", progress=False)
    t = rollsweep.sensitivity(tmp_path / "s", metrics=["peak_roll_deg"], resamples=100)
    assert t.column("parameter").to_pylist() == ["height_m", "sprung_mass_kg"]
    assert (tmp_path / "s" / "sensitivity.parquet").exists()
    # The values are the command line's, bit for bit.
    theirs = json.loads(cli("sensitivity", str(tmp_path / "s"), "--metric", "peak_roll_deg",
                            "--resamples", "100", "--json"))["rows"]
    ours = t.to_pylist()
    assert len(ours) == len(theirs) == 2
    for a, b in zip(ours, theirs):
        for key in ("s1", "s1_conf", "st", "st_conf"):
            assert a[key] == b[key], (key, a, b)


def _stolen_s():
    """CPU seconds the hypervisor has taken from this machine so far (Linux's steal time,
    0 where it is not reported)."""
    try:
        with open("/proc/stat") as f:
            fields = f.readline().split()
        return int(fields[8]) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return 0.0


def _sweep_on_two_threads(spec):
    """One sweep on two threads, run from a worker thread while this one ticks: the wall
    and CPU seconds, the ticks seen, and the CPU seconds the host had to give."""
    span = {}

    def work():
        span["stolen"] = _stolen_s()
        span["start"] = time.perf_counter()
        c0 = time.process_time()
        rollsweep.sweep(spec, threads=2, progress=False)
        span["cpu"] = time.process_time() - c0
        span["end"] = time.perf_counter()
        span["stolen"] = _stolen_s() - span["stolen"]

    worker = threading.Thread(target=work)
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    wall = span["end"] - span["start"]
    inside = [t for t in ticks if span["start"] + 0.1 < t < span["end"] - 0.1]
    available = min(os.cpu_count() or 1, 2) * wall - span["stolen"]
    return wall, span["cpu"], len(inside), available


def test_a_sweep_releases_the_gil_and_uses_every_core():
    """While a sweep runs, another Python thread keeps running (a build that held the GIL
    would stop it), and the process's CPU time grows faster than the wall clock. A shared
    host may take a core away for a while (steal time): the CPU the sweep gets is judged
    against what the host gave, and an attempt during which it gave less than 1.5 cores
    cannot tell and is made again."""
    if (os.cpu_count() or 1) < 2:
        pytest.skip("SKIPPED: one core: a sweep cannot use more than one here")
    spec = {"name": "gil", "manoeuvre": {"kind": "case3"},
            "axis": [{"param": "speed_kmh", "start": 40, "stop": 120, "count": 6000}]}
    for _ in range(4):
        wall, cpu, ticks, available = _sweep_on_two_threads(spec)
        assert wall > 0.3, f"the sweep took {wall:.3f} s: too short to tell"
        assert ticks > 0.5 * (wall - 0.2) / 0.002, f"{ticks} ticks in {wall:.2f} s: the GIL was held"
        if available >= 1.5 * wall:
            assert cpu > 1.3 * wall, f"{cpu:.2f} s of CPU in {wall:.2f} s ({available:.2f} s available): one core only"
            return
    pytest.skip(f"SKIPPED: the host gave {available / wall:.2f} cores in each of four attempts")


def test_calls_from_several_threads_at_once_are_safe():
    want = [rollsweep.sim(case=2, speed_kmh=s)["peak_roll_deg"] for s in (50, 60, 70, 80)]
    got = [None] * 4

    def work(i, s):
        got[i] = rollsweep.sim(case=2, speed_kmh=s)["peak_roll_deg"]

    threads = [threading.Thread(target=work, args=(i, s)) for i, s in enumerate((50, 60, 70, 80))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert got == want


def test_ctrl_c_leaves_a_resumable_directory(tmp_path):
    spec = tmp_path / "long.toml"
    spec.write_text(textwrap.dedent("""\
        name = "long"
        [manoeuvre]
        kind = "case3"
        [[axis]]
        param = "speed_kmh"
        start = 40
        stop = 120
        count = 20000
        """))
    out = tmp_path / "out"
    script = f"import rollsweep\nrollsweep.sweep({str(spec)!r}, out={str(out)!r}, threads=1, progress=False)\n"
    p = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while not (out / "manifest.json").exists() and time.time() < deadline:
        time.sleep(0.05)
    assert (out / "manifest.json").exists(), "the sweep never started writing"
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode != 0
    assert "KeyboardInterrupt" in err and "to resume" in err, err
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "running" and 0 < manifest["completed"] < 20000
    assert not list(out.rglob("*.tmp*")), "a temporary file was left"
    # Resuming finishes it, keeping what was done.
    t = rollsweep.sweep(spec, out=out, progress=False)
    assert t.num_rows == 20000


def test_every_function_has_a_docstring_and_a_stub():
    stub = Path(rollsweep.__file__).with_name("__init__.pyi")
    text = stub.read_text()
    for name in ("sim", "sweep", "threshold", "calibrate", "lane_change", "sensitivity", "vehicles", "params"):
        assert getattr(rollsweep, name).__doc__, name
        assert f"def {name}(" in text, name
    assert (stub.parent / "py.typed").exists()
    # The stubs are generated from the flags and the registry: types, units and ranges.
    assert "    speed_kmh: float | None = None," in text
    assert "`speed_kmh`: km/h, a number in (0, 500]" in text


@pytest.mark.parametrize("call", [
    lambda: rollsweep.sim(sped_kmh=70),
    lambda: rollsweep.threshold(case=2, axiss="speed_kmh"),
    lambda: rollsweep.lane_change("iso3888-2", vehicel="bmw_320i"),
])
def test_a_misspelled_keyword_is_a_type_error_naming_the_closest(call):
    with pytest.raises(TypeError) as e:
        call()
    assert "unexpected keyword argument" in str(e.value) and "did you mean" in str(e.value), str(e.value)


def test_the_closest_keyword_is_the_intended_one():
    with pytest.raises(TypeError, match="did you mean 'speed_kmh'"):
        rollsweep.sim(sped_kmh=70)


def _kind_kwargs(row):
    kinds = [k for k in row["applies_to"].split(", ") if k not in ("all", "table")]
    kind = "fishhook" if row["parameter"] == "amplitude_x_delta03g" else (kinds[0] if kinds else "case1")
    if kind.startswith("case"):
        return {"case": int(kind[4:]), **_speed_kwargs(row)}
    needs = kind in ("ramp", "sine", "step_steer", "double_lane_change") and "amplitude" not in row["parameter"]
    return {"manoeuvre": kind, **({"amplitude_deg": 4} if needs else {}), **_speed_kwargs(row)}


def _speed_kwargs(row):
    """A speed program's parameter needs its mode: the brake's, the hold's, or the coast's start."""
    if row["group"] != "speed":
        return {}
    key = row["parameter"]
    return {"speed": next((m for m in ("brake", "hold") if key.startswith(m)), "coast")}


def test_the_registry_walk_every_listed_entry_is_settable_and_checked_from_python():
    rows = rollsweep.params().to_pylist()
    assert len(rows) > 60
    for row in rows:
        key, allowed = row["parameter"], row["allowed"]
        good = row["default"]
        if good is None:
            good = {"amplitude_x_delta03g": 1.5, "handwheel_amplitude_deg": 90.0}.get(key, 4.0)

        def setting(v):
            if row["group"] == "run" or "amplitude" in key:
                extra = {"trace": True} if key == "trace_rate_hz" else {}
                return {key: v, **extra}
            return {"set": {key: v}}

        base = {"t_end_s": 0.3, **_kind_kwargs(row)}
        if key == "t_end_s":
            base.pop("t_end_s")
        rollsweep.sim(**base, **setting(good))
        if allowed != "a finite number":
            with pytest.raises(ValueError) as refused:
                rollsweep.sim(**base, **setting(-1e30))
            assert key in str(refused.value) and allowed in str(refused.value), (key, str(refused.value))


def test_an_unknown_rollsweep_variable_refuses_the_import_with_the_allowed_names():
    env = {**os.environ, "ROLLSWEEP_SIMD": "bogus"}
    r = subprocess.run([sys.executable, "-c", "import rollsweep"], env=env, capture_output=True, text=True)
    assert r.returncode != 0
    assert 'ROLLSWEEP_SIMD="bogus" is not allowed: one of sse2' in r.stderr, r.stderr


SHARDED = textwrap.dedent("""\
    name = "sharded"
    [manoeuvre]
    kind = "case3"
    [sim]
    t_end_s = 5
    [trace]
    enabled = true
    rate_hz = 20
    [[axis]]
    param = "speed_kmh"
    start = 40
    stop = 120
    count = 60
    [[axis]]
    param = "height_m"
    values = [0.5, 0.7, 0.9, 1.1]
    """)


def files_of(d):
    return {p.relative_to(d): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file() and p.name != "manifest.json"}


def test_plan_reports_what_the_cli_plans_and_its_shards():
    p = rollsweep.plan(str(ROOT / "sweeps" / "envelope_demo.toml"))
    theirs = json.loads(cli("plan", str(ROOT / "sweeps" / "envelope_demo.toml"), "--json"))
    assert (p.name, p.runs, p.items) == ("envelope_demo", 10800, "runs")
    assert p.spec_hash == theirs["spec_hash"]
    assert p.estimate["wall_s"] > 0 and p.estimate["rhs_per_run"] == theirs["estimate"]["rhs_per_run"]
    assert p.shards(3) == [(0, 3), (1, 3), (2, 3)]
    with pytest.raises(ValueError, match="shard count 0"):
        p.shards(0)


def test_shards_from_python_merge_to_the_single_process_bytes(tmp_path):
    spec = tmp_path / "sharded.toml"
    spec.write_text(SHARDED)
    whole, sharded = tmp_path / "whole", tmp_path / "sharded"
    cli("sweep", str(spec), "--out", str(whole), "--quiet")
    p = rollsweep.plan(spec)
    for shard in p.shards(3):
        assert rollsweep.sweep(spec, out=sharded, shard=shard, progress=False) is None
    assert not (sharded / "runs.parquet").exists(), "a shard writes no table"
    t = rollsweep.merge(sharded)
    assert t.num_rows == p.runs == 240
    assert files_of(sharded) == files_of(whole), "merged shards differ from one process"
    with pytest.raises(ValueError, match="needs out="):
        rollsweep.sweep(spec, shard=(0, 2))


def test_chosen_rows_in_memory_equal_the_datasets(tmp_path):
    spec = tmp_path / "sharded.toml"
    spec.write_text(SHARDED)
    full = rollsweep.sweep(spec, out=tmp_path / "out", progress=False)
    chosen = list(range(0, 240, 7))
    rows = rollsweep.runs(spec, range(0, 240, 7))
    assert rows.to_pylist() == full.take(chosen).to_pylist()
    assert rows.schema.metadata == full.schema.metadata
    with pytest.raises(rollsweep.RollsweepError, match="index 240 is beyond"):
        rollsweep.runs(spec, [240])


def test_the_stubs_and_the_module_hold_the_same_functions_and_keywords():
    import ast
    stub = ast.parse((ROOT / "python" / "rollsweep" / "__init__.pyi").read_text())
    declared = {n.name for n in stub.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    import types
    public = {n for n in dir(rollsweep) if not n.startswith("_") and not isinstance(getattr(rollsweep, n), types.ModuleType)}
    assert declared == public, (declared ^ public)
    functions = {n.name: n for n in stub.body if isinstance(n, ast.FunctionDef)}
    for name, command in (("sim", "sim"), ("threshold", "threshold"), ("calibrate", "calibrate"),
                          ("lane_change", "lane-change")):
        keywords = {a.arg for a in functions[name].args.kwonlyargs}
        # The flags --help defines: its option lines start with the flag (`-o, --out <OUT>`).
        flags = {w.strip(",")[2:].replace("-", "_") for line in cli(command, "--help").splitlines()
                 if line.strip().startswith("-") for w in line.split()[:2] if w.startswith("--")}
        # `sim --from-record FILE` is the command line's: Python reruns a record by its keywords.
        cli_only = {"help", "version", "json", "trace", "standard", "from_record"}
        assert keywords == flags - cli_only | ({"trace"} if name == "sim" else set())
        # Every keyword is accepted at run time (None: the command's default).
        call = getattr(rollsweep, name)
        others = {k: None for k in keywords if k != "trace"}
        try:
            call(**others) if name != "lane_change" else call("iso3888-2", **others)
        except TypeError as e:
            pytest.fail(f"{name}: {e}")
        except (ValueError, rollsweep.RollsweepError):
            pass  # a command whose required flags are missing says so: not a keyword problem


def test_the_module_is_the_installed_wheel_and_needs_no_rust():
    """.ci/run installs the wheel into a fresh venv with cargo and rustc off the PATH and
    sets TEST_ROLLSWEEP_WHEEL; elsewhere (a source install) there is nothing to check."""
    if not os.environ.get("TEST_ROLLSWEEP_WHEEL"):
        pytest.skip("SKIPPED: not run against the wheel (.ci/run does that)")
    import shutil
    import sysconfig
    assert Path(rollsweep.__file__).resolve().is_relative_to(Path(sysconfig.get_paths()["purelib"]).resolve())
    assert shutil.which("cargo") is None and shutil.which("rustc") is None
    from importlib.metadata import distribution
    wheel = distribution("rollsweep").read_text("WHEEL")
    assert "Tag: cp311-abi3-manylinux" in wheel, wheel


def test_a_sweep_on_dask_equals_one_process_byte_for_byte_even_when_a_worker_dies(tmp_path):
    """envelope_demo on a two-worker LocalCluster, one worker killed mid-shard: Dask
    retries the shard, it resumes from its parts, and every file is the single process's."""
    if not os.environ.get("TEST_ROLLSWEEP_WHEEL"):
        pytest.importorskip("dask.distributed", reason="SKIPPED: the dask extra is not installed")
    import rollsweep.dask
    from dask.distributed import Client, LocalCluster, WorkerPlugin

    spec = ROOT / "sweeps" / "envelope_demo.toml"
    whole, on_dask, marker = tmp_path / "whole", tmp_path / "dask", tmp_path / "killed"
    cli("sweep", str(spec), "--out", str(whole), "--quiet")

    class KillOnce(WorkerPlugin):
        """Ends its worker's process abruptly 0.3 s into the first shard any worker starts."""

        def __init__(self, marker):
            self.marker = str(marker)

        def transition(self, key, start, finish, **kwargs):
            if finish == "executing" and "shard" in str(key) and not os.path.exists(self.marker):
                open(self.marker, "w").close()
                threading.Timer(0.3, lambda: os._exit(1)).start()

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            client.register_plugin(KillOnce(marker))
            t = rollsweep.dask.sweep(spec, on_dask, client, shards=4, threads=1, progress=False)
    assert marker.exists(), "no worker was killed"
    assert t.num_rows == 10800
    assert files_of(on_dask) == files_of(whole), "the Dask sweep's files differ from one process's"


def test_a_panic_in_the_engine_is_an_error_and_the_interpreter_goes_on(tmp_path):
    """The test hook ROLLSWEEP_PANIC_AT_FILE_OP makes the engine panic mid-sweep: the call
    raises RollsweepError, and the same interpreter then runs a simulation."""
    script = textwrap.dedent(f"""\
        import rollsweep
        try:
            rollsweep.sweep({str(ROOT / "sweeps" / "paper_case1.toml")!r}, out={str(tmp_path / "out")!r}, progress=False)
        except rollsweep.RollsweepError as e:
            assert "panicked" in str(e), e
            print("caught:", e)
        else:
            raise SystemExit("no error")
        print("then:", rollsweep.sim(case=1)["peak_roll_deg"])
        """)
    env = {**os.environ, "ROLLSWEEP_PANIC_AT_FILE_OP": "4"}
    p = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "caught: internal error: rollsweep panicked" in p.stdout and "then: 4.8" in p.stdout, p.stdout


def _documented_keywords():
    """Every keyword the stub documents for each function, with its annotation's text."""
    import ast
    tree = ast.parse((Path(rollsweep.__file__).parent / "__init__.pyi").read_text())
    found = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and node.name in ("sim", "threshold", "calibrate", "lane_change", "tyre"):
            found[node.name] = [(a.arg, ast.unparse(a.annotation)) for a in node.args.kwonlyargs]
    return found


def _value_of(name, annotation):
    """A value of the keyword's documented type, inside its documented range."""
    if annotation.startswith("Literal"):
        return annotation.split("'")[1] if "'" in annotation else annotation.split('"')[1]
    if annotation == "bool":
        return True
    if annotation.startswith("Sequence"):
        return [50, 60] if name == "range_kmh" else [1, 2]
    if annotation.startswith("Mapping"):
        return {"height_m": 0.6}
    if annotation.startswith("int"):
        return 2
    if annotation.startswith("float"):
        return 0.5
    if name == "table":
        return str(ROOT / "sweeps" / "steer.csv")
    if name in ("out", "chart"):
        return None
    return {"vehicle": "bmw_320i", "axis": "amplitude_deg", "parameter": "amplitude_deg", "metric": "peak_roll_deg"}[name]


def test_every_function_takes_every_keyword_it_documents():
    """Each documented keyword, given alone on top of a cheap base call, either runs or is
    refused with a ValueError that names it: never a TypeError, never silently dropped."""
    base = {
        "sim": {"t_end_s": 1},
        "threshold": {"t_end_s": 1, "range": [40, 60], "tolerance": 10},
        "calibrate": {"t_end_s": 1, "parameter": "amplitude_deg", "metric": "peak_roll_deg", "target": 1,
                      "range": [1, 2], "tolerance": 0.5},
        "lane_change": {"range_kmh": [40, 50], "tolerance_kmh": 5},
        "tyre": {},
    }
    calls = 0
    for function, keywords in _documented_keywords().items():
        call = getattr(rollsweep, function)
        args = {"lane_change": ("iso3888-1",), "tyre": (str(TYRE),)}.get(function, ())
        for name, annotation in keywords:
            value = _value_of(name, annotation)
            kwargs = {**base[function], name: value}
            try:
                call(*args, **kwargs)
            except ValueError as e:
                said = str(e)
                assert name in said or "--" + name.replace("_", "-") in said, f"{function}({name}=...): {said}"
            calls += 1
    assert calls > 130


def test_a_tyre_file_evaluates_over_the_product_of_its_lists(tmp_path):
    """tyre() is `rollsweep tyre --json`: one point per combination, loads outermost, and
    a chart when asked for."""
    chart = tmp_path / "tyre.png"
    view = rollsweep.tyre(TYRE, fz_n=[3000, 6000], slip_deg=[-4, 0, 4], camber_deg=2, chart=chart)
    assert len(view["points"]) == 6
    first = view["points"][0]
    assert (first["fz_n"], first["slip_deg"], first["camber_deg"], first["pressure_kpa"]) == (3000, -4, 2, 260)
    assert set(first) >= {"fy_n", "mx_nm", "mz_nm"}
    assert first["fy_n"] > 0 > view["points"][2]["fy_n"], "ISO-W: positive slip, negative force"
    assert [l["fz_n"] for l in view["loads"]] == [3000, 6000]
    assert chart.stat().st_size > 10_000
    with pytest.raises(ValueError, match="--slip-deg 120: allowed is an angle in \\[-90, 90\\] deg"):
        rollsweep.tyre(TYRE, slip_deg=[120])
    with pytest.raises(ValueError, match="no_such.tir"):
        rollsweep.tyre(tmp_path / "no_such.tir")


def test_a_vehicle_runs_on_a_tyre_file_from_a_spec_and_the_library():
    """A tyre file is a categorical axis beside the paper's tyre, and the library's
    paper_sedan_mf61 runs on it; both say how often a wheel left the file's ranges."""
    spec = {"name": "t", "manoeuvre": {"kind": "case3", "amplitude_deg": 6},
            "axis": [{"param": "tyres", "values": ["paper", str(TYRE)]}]}
    runs = rollsweep.sweep(spec, progress=False)
    assert runs.column("tyres").to_pylist() == ["paper", str(TYRE)]
    assert runs.column("tyre_outside_steps").to_pylist()[0] is None
    roll = runs.column("peak_roll_deg").to_pylist()
    assert roll[0] != roll[1]
    one = rollsweep.sim(vehicle="paper_sedan_mf61", case=3, amplitude_deg=6)
    assert one["peak_roll_deg"] == roll[1]
    assert one["tyre_outside_steps"] == runs.column("tyre_outside_steps").to_pylist()[1]


def test_report_writes_the_page_of_a_results_directory(tmp_path):
    """report() is `rollsweep report`: the page beside the dataset, or where asked."""
    out = tmp_path / "out"
    rollsweep.sweep(ROOT / "sweeps" / "paper_case1.toml", out=out, progress=False)
    page = rollsweep.report(out)
    assert page == str(out / "report.html")
    text = (out / "report.html").read_text()
    assert "<svg" in text and "paper_case1" in text
    elsewhere = rollsweep.report(out, out=tmp_path / "page.html")
    assert elsewhere == str(tmp_path / "page.html")
    with pytest.raises(rollsweep.RollsweepError, match="it has no manifest.json"):
        rollsweep.report(tmp_path)


def test_a_record_reruns_from_python_to_the_same_bits(tmp_path):
    """The record `sim --json` prints holds every input: its keywords give the same run."""
    trace = tmp_path / "run.parquet"
    record = json.loads(cli("sim", "--case", "3", "--speed", "brake", "--brake-decel-g", "0.3",
                            "--set", "spring_front_n_per_m=60000", "--friction-scale", "0.8",
                            "--speed-kmh", "75", "--json", "--trace", str(trace)))
    ours = rollsweep.sim(**record["input"]["request"])
    assert ours == record
    for key, value in record.items():
        if isinstance(value, float):
            assert ours[key].hex() == value.hex(), key
    stored = json.loads(pq.read_schema(trace).metadata[b"rollsweep.run"])
    assert rollsweep.sim(**stored["request"]) == record
