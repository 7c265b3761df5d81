"""Reads a rollsweep results directory with pyarrow, pandas, Polars and DuckDB and prints
what each saw as one JSON object, for tests/readback.rs to compare with the Rust side."""
import json
import sys

import duckdb
import pandas as pd
import polars as pl
import pyarrow.dataset as ds
import pyarrow.parquet as pq

out_dir = sys.argv[1]
runs = f"{out_dir}/runs.parquet"
result = {}

# pyarrow: schema, file and field metadata, values.
table = pq.read_table(runs)
footer = pq.ParquetFile(runs).metadata.metadata or {}
meta = {k.decode(): v.decode() for k, v in footer.items() if not k.startswith(b"ARROW")}
result["pyarrow"] = {
    "rows": table.num_rows,
    "columns": table.column_names,
    "types": {f.name: str(f.type) for f in table.schema},
    "metadata": meta,
    "units": {f.name: f.metadata[b"unit"].decode() for f in table.schema if f.metadata and b"unit" in f.metadata},
    "peak_roll_deg": table.column("peak_roll_deg").to_pylist(),
    "run_id": table.column("run_id").to_pylist(),
}

# pandas.
df = pd.read_parquet(runs)
result["pandas"] = {
    "rows": len(df),
    "max_peak_ri": float(df["peak_ri"].max()),
    "speeds": sorted(set(float(v) for v in df["speed_kmh"])),
    "rollovers": int(df["rollover"].sum()),
}

# Polars, the runs and the traces.
pf = pl.read_parquet(runs)
pt = pl.read_parquet(f"{out_dir}/traces/*.parquet")
result["polars"] = {
    "rows": pf.height,
    "mean_peak_roll_deg": float(pf["peak_roll_deg"].mean()),
    "status": sorted(set(pf["status"].to_list())),
    "trace_rows": pt.height,
    "trace_roll_sum": float(pt["roll_deg"].sum()),
}

# DuckDB: SQL over the runs and the whole trace dataset.
con = duckdb.connect()
rows, max_roll = con.execute(f"SELECT count(*), max(peak_roll_deg) FROM '{runs}'").fetchone()
trace_rows, trace_runs, trace_roll_sum = con.execute(
    f"SELECT count(*), count(DISTINCT run_id), sum(roll_deg) FROM read_parquet('{out_dir}/traces/*.parquet')"
).fetchone()
joined = con.execute(
    f"""SELECT r.index, max(abs(t.roll_deg)) FROM '{runs}' r
        JOIN read_parquet('{out_dir}/traces/*.parquet') t USING (run_id)
        GROUP BY r.index ORDER BY r.index"""
).fetchall()
kv = dict(con.execute(f"SELECT decode(key), decode(value) FROM parquet_kv_metadata('{runs}')").fetchall())
result["duckdb"] = {
    "rows": rows,
    "max_peak_roll_deg": max_roll,
    "trace_rows": trace_rows,
    "trace_runs": trace_runs,
    "trace_roll_sum": trace_roll_sum,
    "trace_peak_roll_deg": [v for _, v in joined],
    "spec_hash": kv.get("rollsweep.spec_hash"),
}

# pyarrow dataset over the traces directory.
traces = ds.dataset(f"{out_dir}/traces", format="parquet").to_table()
result["dataset"] = {
    "rows": traces.num_rows,
    "columns": traces.column_names,
    "roll_deg": traces.column("roll_deg").to_pylist(),
}

print(json.dumps(result))
