"""The resumable JSONL log and the worker pool that ``symnav evaluate`` and the soak run share (docs/design.md,
"Evaluation").

A log is one JSON record a line, each appended and flushed as its job finishes, so a killed run loses only the
jobs in flight; :func:`read_log` gives back what finished and cuts a torn last line off the file. :func:`run_jobs`
runs jobs in this process or in spawned worker processes, at most one job a worker in flight, and yields each
result as it finishes or in the jobs' order; no job starts after a deadline, so a slice of a long run ends with
whole jobs.
"""

from __future__ import annotations

import json
import math
import multiprocessing as mp
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import TextIO

from symnav.io import atomic_write


def read_log(path: Path) -> list[dict]:
    """The records of a log of an earlier (possibly killed) run, in file order; a torn last line is cut off."""
    if not path.exists():
        return []
    text = path.read_text()
    complete = text[: text.rfind("\n") + 1]
    if complete != text:
        atomic_write(path, lambda p: p.write_text(complete))
    return [json.loads(line) for line in complete.splitlines()]


def append_record(log: TextIO, record: dict) -> None:
    """One finished job's record at the end of an open log, on disk at once."""
    log.write(json.dumps(record) + "\n")
    log.flush()


def rewrite_log(path: Path, records: Iterable[dict]) -> None:
    """The whole log replaced atomically by ``records`` (a job run again replaces its record)."""
    text = "".join(json.dumps(r) + "\n" for r in records)
    atomic_write(path, lambda p: p.write_text(text))


def run_jobs(work: Callable, jobs: Iterable, workers: int, *, ordered: bool = False,
             deadline: float = math.inf) -> Iterator:
    """``work(job)`` for each job, on ``workers`` spawned processes (``1``: in this process), yielded as each
    finishes or, with ``ordered``, in the order of ``jobs``; no job starts after ``deadline`` (a
    ``time.perf_counter`` time). ``work`` and the jobs must pickle (a module-level function)."""
    if workers == 1:
        for job in jobs:
            if time.perf_counter() >= deadline:
                return
            yield work(job)
        return
    with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as pool:
        running: dict[Future, int] = {}  # a job in flight -> its place among the jobs
        finished: dict[int, object] = {}
        todo, first = iter(enumerate(jobs)), 0
        while True:
            while len(running) < workers and time.perf_counter() < deadline and (item := next(todo, None)):
                running[pool.submit(work, item[1])] = item[0]
            if not running:
                return
            for future in wait(running, return_when=FIRST_COMPLETED).done:
                place, result = running.pop(future), future.result()
                if not ordered:
                    yield result
                    continue
                finished[place] = result
            while first in finished:
                yield finished.pop(first)
                first += 1
