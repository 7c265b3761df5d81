"""A sweep mapped over a Dask cluster: one task per shard, merged at the end.

Install with the extra: ``pip install rollsweep[dask]``. Workers need only the wheel,
and the output directory on a filesystem they all share.
"""

from __future__ import annotations

import os
import time
from typing import Any, Mapping

import pyarrow

from . import rollsweep as _engine


def _shard(spec: Any, out: str, shard: tuple[int, int], threads: int | None) -> tuple[int, int]:
    """Runs one shard on a worker; resumes from its parts if a previous try was killed."""
    _engine.sweep(spec, out=out, shard=shard, threads=threads, progress=False)
    return shard


def sweep(
    spec: str | os.PathLike[str] | Mapping[str, Any],
    out: str | os.PathLike[str],
    client: Any,
    shards: int | None = None,
    threads: int | None = None,
    progress: bool = True,
) -> pyarrow.Table:
    """Runs `spec` into `out` on the workers of a `dask.distributed.Client`.

    The plan is split into `shards` (default: one per worker), each shard a task that
    writes its part of `out` exactly as `rollsweep sweep --shard i/n` does, with
    `threads` threads (default: the worker's cores). Dask retries a task whose worker
    fails or is killed, and the retry resumes from the parts already written. When every
    shard is done the directory is merged (`merge(out)`) and its main table returned:
    byte for byte what one process writes. `progress` shows Dask's progress bar and a
    summary line.
    """
    from dask.distributed import progress as dask_progress, wait

    spec = os.fspath(spec) if isinstance(spec, os.PathLike) else spec
    out = os.fspath(out)
    plan = _engine.plan(spec)
    n = shards or max(1, len(client.scheduler_info().get("workers", {})))
    started = time.perf_counter()
    futures = client.map(
        _shard,
        [spec] * n,
        [out] * n,
        plan.shards(n),
        [threads] * n,
        pure=False,
        retries=3,
        key=[f"rollsweep-{plan.spec_hash[:12]}-shard-{i}-of-{n}" for i in range(n)],
    )
    if progress:
        dask_progress(futures)
    wait(futures)
    client.gather(futures)
    table = _engine.merge(out)
    if progress:
        elapsed = time.perf_counter() - started
        print(f"\n{plan.name}: {plan.runs} {plan.items} in {n} shards on Dask, {elapsed:.1f} s, merged into {out}")
    return table
