"""The analysis' worker processes (core._runtime.workers) as the benchmarks see them: started
before the timing (once per process; core.extract starts them while it voxelizes), their peak
private memory and their CPU seconds, to add to the measuring process's own.

    procs, seconds = start(threads, voxels)   # None where the analysis would start none
    ...; peak_bytes(procs); cpu_seconds(procs)
"""

from __future__ import annotations

import contextlib
import os
import time


def machinery():
    """The thread and worker-process modules of the core on the path: ``core._runtime``'s, or
    ``core.analysis``'s in a checkout from before they moved (to compare the two)."""
    try:
        from core._runtime import threads, workers
    except ImportError:
        from core.analysis import parallel as threads
        from core.analysis import workers
    return threads, workers


def start(threads, voxels: int):
    """The pool the analysis will use, and the seconds it took to start (0.0, None if none)."""
    parallel, workers = machinery()
    t = time.perf_counter()
    procs = workers.pool(parallel.resolve_threads(threads)) if voxels >= workers.MIN_VOXELS else None
    seconds = time.perf_counter() - t
    if procs is not None:
        peak_bytes(procs)  # their peaks from here on
    return procs, seconds


def peak_bytes(procs) -> int:
    """The workers' peak private memory since the last call (summed: an upper bound of what
    they held at once, as each peaks at its own moment)."""
    _, workers = machinery()
    return sum(procs.run(workers.peak_memory, [()] * procs.size)) if procs is not None else 0


def cpu_seconds(procs) -> float:
    """CPU seconds of the workers so far (Linux /proc; 0 without workers)."""
    if procs is None:
        return 0.0
    tick = os.sysconf("SC_CLK_TCK")
    total = 0.0
    for pid in procs.pids():
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        total += (int(fields[11]) + int(fields[12])) / tick  # utime, stime
    return total


class MemoryGroup:
    """This process and the workers it starts afterwards in a memory cgroup of their own
    (Linux cgroup v1, where this process may make one), so that the peak of all of them at
    once is measured, not the sum of their peaks. ``peak()`` after ``reset()``: bytes, or None
    where there is no such group (then use the sum).

    Counted: every page the group touches, its shared arrays once and any file pages it
    reads first, from :meth:`reset` on.
    """

    def __init__(self):
        self.path = None
        try:
            with open("/proc/self/cgroup") as f:
                mine = next(line.split(":", 2)[2].strip() for line in f if line.split(":")[1] == "memory")
            parent = os.path.join("/sys/fs/cgroup/memory", mine.lstrip("/"))
            path = os.path.join(parent, f"openportals-bench-{os.getpid()}")
            os.mkdir(path)
            with open(os.path.join(path, "cgroup.procs"), "w") as f:
                f.write(str(os.getpid()))
            self.path, self.parent = path, parent
        except (OSError, StopIteration, IndexError):
            self.path = None

    def _read(self, name: str) -> int:
        with open(os.path.join(self.path, name)) as f:
            return int(f.read())

    def reset(self) -> None:
        if self.path is not None:
            with open(os.path.join(self.path, "memory.max_usage_in_bytes"), "w") as f:
                f.write("0")
            self.base = self._read("memory.usage_in_bytes")

    def peak(self):
        return None if self.path is None else self._read("memory.max_usage_in_bytes") - self.base

    def close(self) -> None:
        """Back into the parent group (the workers end first: a group with members stays)."""
        if self.path is None:
            return
        machinery()[1].shutdown()
        with open(os.path.join(self.parent, "cgroup.procs"), "w") as f:
            f.write(str(os.getpid()))
        with contextlib.suppress(OSError):
            os.rmdir(self.path)
