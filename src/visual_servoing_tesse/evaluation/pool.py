"""Independent offline runs on a process pool, with a progress bar.

``scripts/evaluate.py`` hands every run (a parking start, a line speed, ...) to
``run_jobs``: each is a pure function of its job (the simulator is seeded and runs on
simulated time), so the pool's order of completion changes nothing but the order of the
progress lines; the caller sorts the results. ``Progress`` draws a bar with the elapsed
time and an estimate of what is left: redrawn in place on a terminal, a line every tenth
of the runs otherwise (a log file).
"""
from __future__ import annotations

import multiprocessing
import os
import sys
import time
from typing import Callable, Iterator, Optional, Sequence, TextIO, Tuple


def available_cores() -> int:
    """The cores this process may run on (its CPU affinity; os.cpu_count() without one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def _indexed(task_and_job):
    task, index, job = task_and_job
    return index, task(job)


def run_jobs(task: Callable, jobs: Sequence, n_jobs: int) -> Iterator[Tuple[int, object]]:
    """``(index, task(jobs[index]))`` in the order the runs finish, on ``n_jobs``
    processes (1: in this process, in order). ``task`` must be a module-level function."""
    n_jobs = max(1, min(n_jobs, len(jobs)))
    if n_jobs == 1:
        for i, job in enumerate(jobs):
            yield i, task(job)
        return
    # one run per dispatch: runs differ in length by 10x, chunks would idle a worker
    with multiprocessing.Pool(n_jobs) as pool:
        yield from pool.imap_unordered(_indexed, [(task, i, j) for i, j in enumerate(jobs)],
                                       chunksize=1)


def _duration(seconds: float) -> str:
    if seconds < 60.0:
        return f"{seconds:.0f} s"
    return f"{seconds // 60:.0f} min {seconds % 60:02.0f} s"


def bar_text(done: int, total: int, elapsed: float, width: int = 24) -> str:
    """``[#########...............]  12/32  38%  45 s, ~1 min 15 s left``."""
    frac = done / total if total else 1.0
    filled = int(round(frac * width))
    left = elapsed * (total - done) / done if done else float("nan")
    eta = f", ~{_duration(left)} left" if 0 < done < total else ""
    return (f"[{'#' * filled}{'.' * (width - filled)}] {done:>{len(str(total))}}/{total} "
            f"{100 * frac:3.0f}%  {_duration(elapsed)}{eta}")


class Progress:
    """A progress bar on ``stream`` (stderr) beside result lines on ``out`` (stdout)."""

    def __init__(self, total: int, stream: Optional[TextIO] = None,
                 out: Optional[TextIO] = None):
        self.total, self.done = total, 0
        self.stream = stream or sys.stderr
        self.out = out or sys.stdout
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.t0 = time.perf_counter()
        self._logged = -1      # the tenth of the runs last logged (not a terminal)

    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    def step(self, line: str) -> None:
        """One more run finished: print its result line, then the bar."""
        self.done += 1
        if self.tty:
            self.stream.write("\r\033[K")
            self.stream.flush()
        print(line, file=self.out, flush=True)
        text = bar_text(self.done, self.total, self.elapsed())
        if self.tty:
            self.stream.write(text)
            self.stream.flush()
        elif 10 * self.done // max(1, self.total) > self._logged:
            self._logged = 10 * self.done // max(1, self.total)
            print(text, file=self.stream, flush=True)

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()
