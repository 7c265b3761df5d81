"""Checks, with DuckDB, pyarrow and Polars as a user would, that a dataset can be filtered
with `=` on the values its spec wrote, that run_id is a unique key that traces join 1:1,
and that the rollsweep metadata is in the Arrow schema. Prints one JSON object.

argv: results directory, then JSON: [[column, literal as written, expected rows], ...]."""
import json
import sys

import duckdb
import polars as pl
import pyarrow.parquet as pq

out_dir, checks = sys.argv[1], json.loads(sys.argv[2])
runs = f"{out_dir}/runs.parquet"
traces = f"read_parquet('{out_dir}/traces/*.parquet')"
con = duckdb.connect()
result = {"filters": []}
for column, literal, _ in checks:
    (n,) = con.execute(f"SELECT count(*) FROM '{runs}' WHERE {column} = {literal}").fetchone()
    m = pl.read_parquet(runs).filter(pl.col(column) == float(literal)).height
    result["filters"].append([column, literal, n, m])

q = lambda sql: con.execute(sql).fetchone()
result["rows"], result["distinct_run_id"] = q(f"SELECT count(*), count(DISTINCT run_id) FROM '{runs}'")
result["repeats"], result["repeats_resolved"] = q(
    f"SELECT count(r.same_as), count(f.run_id) FROM '{runs}' r LEFT JOIN '{runs}' f ON r.same_as = f.run_id"
)
result["trace_samples"], result["distinct_samples"] = q(
    f"SELECT count(*), count(DISTINCT (run_id, t_s)) FROM {traces}"
)
result["traced_runs"], result["untraced_first_runs"] = q(
    f"""SELECT count(DISTINCT t.run_id),
               (SELECT count(*) FROM '{runs}' WHERE same_as IS NULL
                  AND run_id NOT IN (SELECT run_id FROM {traces}))
        FROM {traces} t JOIN '{runs}' r USING (run_id)"""
)
(result["orphan_samples"],) = q(f"SELECT count(*) FROM {traces} WHERE run_id NOT IN (SELECT run_id FROM '{runs}')")

schema_meta = pq.read_table(runs).schema.metadata or {}
result["schema_metadata"] = {k.decode(): v.decode() for k, v in schema_meta.items() if k.startswith(b"rollsweep.")}
trace_file = pq.ParquetDataset(f"{out_dir}/traces").files[0]
trace_meta = pq.read_table(trace_file).schema.metadata or {}
result["trace_schema_metadata"] = sorted(k.decode() for k in trace_meta if k.startswith(b"rollsweep."))
print(json.dumps(result))
