"""Run a batch of benchmark runs in parallel, appending each finished run to a CSV as it lands.

Local runs go to a process pool (one process per worker; each run is independent, so
``spawn``-safe and picklable); ``ray_address`` sends the same runs to a Ray cluster
instead (``ray`` is imported only then). Because each row is written when its run
finishes, an interrupted batch keeps what it did: started again with the same CSV,
runs whose key is already there are skipped.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path

from hidex.progress import ProgressBar
from hidex.bench.runs import FIELDS, Run, execute
from hidex.errors import HidexError


def default_workers() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def read_rows(path: Path) -> list[dict]:
    """The complete rows of a results CSV (a line cut short by an interrupted write is dropped)."""
    if not path.exists():
        return []
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames is None:
            return []
        if tuple(reader.fieldnames) != FIELDS:
            raise HidexError(f"{path}: not a hidex-bench results file (its columns differ); use another --out")
        return [row for row in reader if row.get(FIELDS[-1]) is not None and row.get("key")]


class CsvSink:
    """Appends rows to the CSV, rewriting it first with only its complete rows."""

    def __init__(self, path: Path, existing: list[dict]):
        path.parent.mkdir(parents=True, exist_ok=True)
        self.file = path.open("w", newline="")
        self.writer = csv.DictWriter(self.file, fieldnames=FIELDS)
        self.writer.writeheader()
        self.writer.writerows(existing)
        self.file.flush()

    def write(self, row: dict) -> None:
        self.writer.writerow({k: _cell(row.get(k)) for k in FIELDS})
        self.file.flush()

    def close(self) -> None:
        self.file.close()


def _cell(v):
    return "" if v is None else v


def run_batch(runs: list[Run], csv_path: Path, workers: int, ray_address: str | None = None,
              progress: bool = True) -> list[dict]:
    """Do every run not yet in ``csv_path``; all rows of the batch (as read back from the CSV)."""
    existing = read_rows(csv_path)
    done = {row["key"] for row in existing}
    todo = [r for r in runs if r.key not in done]
    sink = CsvSink(csv_path, existing)
    bar = ProgressBar("hidex-bench", len(todo), unit="runs", eta=True, enabled=progress)
    resumed = f", {len(runs) - len(todo)} resumed" if len(todo) < len(runs) else ""
    bar.update(0, resumed, force=True)
    try:
        results = _ray_results(todo, ray_address) if ray_address else _local_results(todo, workers)
        for row in results:
            sink.write(row)
            bar.update(bar.done + 1, resumed, force=bar.done + 1 == len(todo))
    finally:
        bar.close()
        sink.close()
    keys = {r.key for r in runs}
    return [row for row in read_rows(csv_path) if row["key"] in keys]


def _local_results(runs: list[Run], workers: int) -> Iterator[dict]:
    if not runs:
        return
    if workers <= 1:
        yield from map(execute, runs)
        return
    pool = ProcessPoolExecutor(max_workers=workers)
    try:
        yield from _as_completed_in_flight(runs, pool.submit, workers)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _as_completed_in_flight(runs: list[Run], submit: Callable[..., Future], workers: int) -> Iterator[dict]:
    """Keep ``2·workers`` runs in flight (not the whole batch), so an interrupt leaves little queued."""
    pending: set[Future] = set()
    queue = iter(runs)
    for run in queue:
        pending.add(submit(execute, run))
        if len(pending) >= 2 * workers:
            break
    while pending:
        finished, pending = wait(pending, return_when=FIRST_COMPLETED)
        for fut in finished:
            yield fut.result()
            nxt = next(queue, None)
            if nxt is not None:
                pending.add(submit(execute, nxt))


def _ray_results(runs: list[Run], address: str) -> Iterator[dict]:
    try:
        import ray
    except ImportError:
        raise HidexError("--ray needs the 'ray' package: pip install 'hidex[cluster]'") from None
    if not runs:
        return
    started = not ray.is_initialized()
    if started:
        ray.init(address=None if address == "local" else address, log_to_driver=False)
    try:
        remote = ray.remote(execute)
        pending = [remote.remote(r) for r in runs]
        while pending:
            finished, pending = ray.wait(pending, num_returns=1)
            yield ray.get(finished[0])
    finally:
        if started:
            ray.shutdown()
