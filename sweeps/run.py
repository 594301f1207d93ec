"""Run a sweep's cases on Dask: a LocalCluster sized to this machine by default, an
existing cluster by its scheduler address otherwise (the same spec runs unchanged).

Each case's result lives in ``OUT/cases/case-<key>/`` (:class:`runfiles.keyed.KeyedResult`:
the key hashes the kind, the case's inputs and the code version; ``RESULT.json`` is
written last). A re-run skips committed cases; a case that raises records its error in
its row (not committed: a re-run tries it again) and loses nothing else; a task whose
worker dies is rerun by Dask on another worker (``distributed.scheduler.allowed-failures``);
the table is rewritten as each task finishes, so Ctrl-C leaves a table a re-run completes.
"""
from __future__ import annotations

import hashlib
import logging
import os
import time
import traceback
import warnings
from dataclasses import dataclass
from pathlib import Path

from runfiles.keyed import KeyedResult

from .spec import SweepSpec
from .table import write_table

WORKER_ENV = {"MKL_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
              "NUMBA_NUM_THREADS": "1"}
"""One BLAS/PARDISO/numba thread per worker: the workers are the parallelism."""


@dataclass
class SweepResult:
    """What a sweep did: the rows (in case order), the table files and the counts."""

    rows: list
    files: list
    computed: int
    reused: int
    failed: int
    wall_s: float


def case_store(out, kind: str, case: dict) -> KeyedResult:
    """Where one case's result and files live. A field naming a file (a device file, a
    mesh) is keyed by the file's contents too: an edited file is a new case."""
    inputs = {"kind": kind, "case": case}
    files = _file_digests(case)
    return KeyedResult(Path(out) / "cases", "case", {**inputs, "files": files} if files else inputs)


def _file_digests(case: dict) -> dict:
    """SHA-256 of each file a string field of ``case`` names (relative to the working
    directory, as the commands take paths)."""
    out = {}
    for name, value in case.items():
        if isinstance(value, str) and len(value) < 4096 and os.path.isfile(value):
            out[name] = hashlib.sha256(Path(value).read_bytes()).hexdigest()
    return out


def run_batch(runner, kind: str, out: str, batch: list) -> list:
    """Run the cases ``batch`` = [(index, case), …] (one Dask task): (index, status,
    result) for each, each result committed as soon as it is computed."""
    done = []
    for index, case in batch:
        store = case_store(out, kind, case)
        result = store.load()
        if result is not None:
            done.append((index, "reused", result))
            continue
        store.folder.mkdir(parents=True, exist_ok=True)
        try:
            result = runner(case, store.folder)
        except Exception as exc:  # noqa: BLE001 — a failing case is data, not a crash
            line = (str(exc).strip().splitlines() or [""])[0]
            done.append((index, "error", {"error": f"{type(exc).__name__}: {line}",
                                          "traceback": traceback.format_exc(limit=3)}))
            continue
        done.append((index, "done", store.commit(result)))
    return done


def open_client(scheduler: str | None = None, n_workers: int | None = None):
    """(Client, LocalCluster or None): the scheduler at ``scheduler``, else a LocalCluster
    of ``n_workers`` single-threaded worker processes (default: the cores) with
    :data:`WORKER_ENV`. Close the client, then the cluster."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler, timeout="5s"), None
    with warnings.catch_warnings():   # "port 8787 in use": another cluster's HTTP server
        warnings.simplefilter("ignore", UserWarning)
        cluster = LocalCluster(n_workers=n_workers or os.cpu_count() or 1, threads_per_worker=1,
                               processes=True, env=WORKER_ENV, dashboard_address=None,
                               silence_logs=logging.CRITICAL)
    return Client(cluster), cluster


def _completed(futures, stop):
    """The futures as they finish; None once ``stop`` is set (polled every 0.1 s)."""
    from dask.distributed import as_completed

    done = as_completed(futures)
    while not done.is_empty():
        if stop is not None and stop.is_set():
            yield None
            return
        if stop is None or done.has_ready():
            yield next(done)
        else:
            time.sleep(0.1)


def _row(index, case, store, status, result) -> dict:
    row = {"case": index, "key": store.key, "status": status, "folder": str(store.folder), **case}
    row.update({k: v for k, v in result.items() if k != "traceback"})
    return row


def run_sweep(spec: SweepSpec, runner, out, scheduler: str | None = None,
              n_workers: int | None = None, progress: bool = True, retries: int = 1,
              stop=None) -> SweepResult:
    """Every case of ``spec`` through ``runner(case, folder) -> dict`` on Dask.

    Parameters
    ----------
    spec
        The sweep (its ``batch`` cases go in one task).
    runner
        A module-level function (workers import it by name).
    out
        OUT folder: ``table.csv`` (+ ``.parquet``) and ``cases/``.
    scheduler
        ``tcp://HOST:PORT`` of a running scheduler; default: a LocalCluster.
    n_workers
        LocalCluster workers (default: the cores).
    retries
        Extra tries of a task that raised outside the runner (Dask's own retry; a worker
        that died is handled by the scheduler's allowed-failures).
    stop
        A :class:`threading.Event` (for a sweep run in a thread beside other work): once it
        is set, the tasks not finished are cancelled, the cluster is closed (a case being
        computed is dropped) and the rows so far are returned.
    """
    from tqdm import tqdm

    t0 = time.perf_counter()
    out = Path(out).resolve()     # workers started elsewhere write to the same folder
    out.mkdir(parents=True, exist_ok=True)
    cases = spec.expand()
    stores = [case_store(out, spec.kind, c) for c in cases]
    rows: dict = {}
    pending = []
    for i, c in enumerate(cases):      # committed cases are read here, not sent to Dask
        result = stores[i].load()
        if result is None:
            pending.append((i, c))
        else:
            rows[i] = _row(i, c, stores[i], "reused", result)
    files = write_table(out, [rows[i] for i in sorted(rows)]) if rows else []
    if pending and not (stop is not None and stop.is_set()):
        client, cluster = open_client(scheduler, n_workers)
        bar = tqdm(total=len(cases), initial=len(rows), desc="cases", unit="case",
                   disable=not progress)
        try:
            batches = [pending[i:i + spec.batch] for i in range(0, len(pending), spec.batch)]
            futures = {client.submit(run_batch, runner, spec.kind, str(out), b, retries=retries,
                                     pure=False): b for b in batches}
            for fut in _completed(futures, stop):
                if fut is None:                               # stopped from outside
                    client.cancel(list(futures))
                    break
                try:
                    results = fut.result()
                except Exception as exc:  # noqa: BLE001 — e.g. KilledWorker after its retries
                    results = [(i, "error", {"error": f"{type(exc).__name__}: {exc}"})
                               for i, _ in futures[fut]]
                for i, status, result in results:
                    rows[i] = _row(i, cases[i], stores[i], status, result)
                bar.update(len(results))
                files = write_table(out, [rows[i] for i in sorted(rows)])
        finally:
            bar.close()
            client.close()
            if cluster is not None:
                cluster.close()
    ordered = [rows[i] for i in sorted(rows)]
    counts = {s: sum(r["status"] == s for r in ordered) for s in ("done", "reused", "error")}
    return SweepResult(ordered, [str(f) for f in files], counts["done"], counts["reused"],
                       counts["error"], time.perf_counter() - t0)
