"""Worker processes for the core's sweeps, on arrays in shared memory.

NumPy releases the GIL inside each call, but a sweep makes many short calls (one plane
each), and handing the GIL between two threads at every call costs as much as the call:
on the benchmark machine two threads are no faster than one below about a million
elements a call (bench/bench_gil.py). Processes share no GIL. Each worker sweeps its own
slab of lines of arrays that live in shared memory, the calling process sweeps one slab
itself, and every slab only reads and writes its own lines, so the result is the same,
bit for bit, as on one thread.

The workers are started on first use by the Python that runs the caller
(``sys.executable``: Blender's own Python inside Blender, the venv's outside), import
this very ``core`` package from its folder, and stay for later analyses. They end when
the caller ends (their standard input closes). Where they cannot start (no Python
executable, no shared memory, too little room in it) :func:`pool` returns None and the
sweeps run on threads as before.
"""

from __future__ import annotations

import atexit
import contextlib
import importlib
import os
import pickle
import queue
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np

from ..budget import PROCESS_MIN_VOXELS
from . import shared
from .memory import release_free_memory
from .threads import cpu_count

# Grids smaller than this (about 203³) run on threads: there one process is faster than two
# (core.budget.PROCESS_MIN_VOXELS says why). The tests lower it.
MIN_VOXELS = PROCESS_MIN_VOXELS
MAX_WORKERS = None  # at most this many processes in all (None: one per core); the tests raise it
STARTUP_SECONDS = 60.0  # a worker that has not imported NumPy and the core by then is given up
_PACKAGE = __name__.rsplit(".", 2)[0]  # "core", or the name Blender gives it ("bl_ext....core")
_ROOT = str(Path(__file__).resolve().parents[2])  # the folder that holds core/
_BOOT = ("import pickle, sys; sys.path[:0] = pickle.load(sys.stdin.buffer); "
         "from core._runtime.workers import serve; serve()")


class WorkerError(RuntimeError):
    """A worker process failed or ended during a task."""


class Pool:
    """Worker processes, each running :func:`serve`; see :func:`pool`."""

    def __init__(self, count: int):
        self._procs, self._replies, self.broken, self.tasks, self._greeted = [], [], False, 0, False
        self._lock = threading.Lock()  # one task at a time: two analyses on threads take turns
        for _ in range(count):
            self._start()

    @property
    def size(self) -> int:
        return len(self._procs)

    def _start(self) -> None:
        flags = getattr(subprocess, "CREATE_NO_WINDOW", 0)  # no console window from Blender on Windows
        proc = subprocess.Popen([sys.executable, "-c", _BOOT], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                stderr=subprocess.DEVNULL, creationflags=flags,
                                start_new_session=os.name == "posix")  # Ctrl+C goes to the caller only
        with contextlib.suppress(OSError, ValueError):  # one that ended at once: its reader says so
            pickle.dump([_ROOT] + [p for p in sys.path if p], proc.stdin)
            proc.stdin.flush()
        replies = queue.SimpleQueue()
        threading.Thread(target=_read_replies, args=(proc.stdout, replies), daemon=True,
                         name="openportals-worker-reader").start()
        self._procs.append(proc)
        self._replies.append(replies)

    def ready(self, timeout: float = STARTUP_SECONDS) -> bool:
        """Wait for every worker's greeting (once); False (and the pool closed) if one fails."""
        if self._greeted:
            return True
        try:
            for replies in self._replies:
                if replies.get(timeout=timeout)[0] != "ready":
                    raise WorkerError("no greeting")
        except (queue.Empty, WorkerError):
            self.close()
            return False
        self._greeted = True
        return True

    def run(self, func, calls, local=None) -> list:
        """Run ``func(*args)`` in the workers, one ``args`` of ``calls`` each (at most
        :attr:`size`), while ``local()`` runs here; their results once all are done.

        Array arguments must be arrays of :func:`core._runtime.shared.arena` or views of them; they are passed by
        name. ``func`` must be a function of the core, at module level. A worker's exception
        is raised here as a :class:`WorkerError` with its traceback text.
        """
        with self._lock:
            return self._run(func, calls, local)

    def _run(self, func, calls, local) -> list:
        if len(calls) > len(self._procs):
            raise ValueError(f"{len(calls)} calls for {len(self._procs)} workers")
        name = getattr(func, "__module__", None) or ""
        if not name.startswith(_PACKAGE + "."):
            raise ValueError(f"{func!r} is not a function of the core")
        task = ("core" + name[len(_PACKAGE):], func.__name__)
        messages = [pickle.dumps((task, tuple(shared.spec(a) for a in args)), protocol=pickle.HIGHEST_PROTOCOL)
                    for args in calls]
        self.tasks += len(calls)
        sent, lost = 0, None
        for proc, message in zip(self._procs, messages):
            try:
                proc.stdin.write(message)
                proc.stdin.flush()
            except (OSError, ValueError) as exc:  # a broken pipe, a closed one
                lost = str(exc) or type(exc).__name__  # not the exception: its frames hold the arrays
                break
            sent += 1
        try:
            if local is not None and lost is None:
                local()
        finally:
            failures = [self._replies[i].get() for i in range(sent)]
        if lost is not None:
            self.broken = True
            raise WorkerError(f"a worker process could not be reached ({lost})")
        bad = [f for f in failures if f[0] != "done"]
        if bad:
            self.broken = True
            raise WorkerError("a worker process failed during the analysis: " + str(bad[0][1]))
        return [f[1] for f in failures]

    def alive(self) -> bool:
        return all(p.poll() is None for p in self._procs)

    def pids(self) -> list:
        return [p.pid for p in self._procs]

    def close(self) -> None:
        self.broken = True
        for proc in self._procs:
            with contextlib.suppress(OSError):
                proc.stdin.close()
        for proc in self._procs:
            try:
                proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                proc.kill()
        self._procs, self._replies = [], []


def _read_replies(stream, replies) -> None:
    while True:
        try:
            replies.put(pickle.load(stream))
        except Exception as exc:  # noqa: BLE001 (EOF, a broken pipe: the worker is gone)
            replies.put(("gone", f"the worker process ended ({type(exc).__name__})"))
            return


_POOL = {"pool": None, "failed": False}
_POOL_LOCK = threading.Lock()


def pool(workers: int, nbytes: int = 0):
    """Processes for ``workers`` slabs, the caller sweeping one of them: an object with
    ``size`` (``workers - 1``, or fewer: at most one process a core in all) and ``run`` (see
    :meth:`Pool.run`). None where processes cannot help or cannot start: one worker or one
    core, a platform whose Python cannot be found, or less free shared memory than
    ``nbytes``. Started once and kept; a pool that failed to start is not tried again."""
    if not _shared_room(nbytes):
        return None
    return _get(workers, wait=True)


def warm(workers: int) -> None:
    """Start the processes that :func:`pool` will hand out for ``workers``, and return at
    once: they import NumPy and the core while the caller goes on (voxelizing, say)."""
    _get(workers, wait=False)


def _get(workers: int, wait: bool):
    cap = MAX_WORKERS if MAX_WORKERS is not None else cpu_count()
    count = min(workers, cap) - 1
    if count < 1 or not _python_found():
        return None
    with _POOL_LOCK:
        current = _POOL["pool"]
        if current is not None and (current.broken or not current.alive()):
            current.close()
            current = _POOL["pool"] = None
        if current is None or current.size < count:
            if _POOL["failed"]:
                return None
            if current is not None:
                current.close()
            current = _POOL["pool"] = Pool(count)
        if not wait:
            return None
        if not current.ready():
            _POOL["failed"], _POOL["pool"] = True, None
            return None
    return current if current.size == count else _Part(current, count)


class _Part:
    """The first ``size`` workers of a larger pool."""

    def __init__(self, whole: Pool, size: int):
        self.whole, self.size = whole, size

    @property
    def tasks(self) -> int:
        return self.whole.tasks

    def pids(self) -> list:
        return self.whole.pids()[:self.size]

    def run(self, func, calls, local=None) -> list:
        return self.whole.run(func, calls, local)


def shutdown() -> None:
    """End the worker processes (they are started again when next needed)."""
    with _POOL_LOCK:
        if _POOL["pool"] is not None:
            _POOL["pool"].close()
        _POOL["pool"] = None


atexit.register(shutdown)


def _python_found() -> bool:
    """``sys.executable`` is a Python (inside Blender it is Blender's bundled Python; a build
    whose sys.executable is the blender program itself gets no workers)."""
    exe = Path(sys.executable or "")
    return exe.is_file() and exe.name.lower().startswith("python")


def _shared_room(nbytes: int) -> bool:
    if not nbytes or not os.path.isdir("/dev/shm"):
        return True
    return shutil.disk_usage("/dev/shm").free > 2 * nbytes


# ---- the worker's side ------------------------------------------------------------------

def serve() -> None:
    """The worker's loop: read a task from standard input, run it, answer on standard output."""
    out = sys.stdout.buffer
    sys.stdout = sys.stderr  # nothing but answers on the pipe
    inp = sys.stdin.buffer
    _untracked()
    pickle.dump(("ready", os.getpid()), out)
    out.flush()
    while True:
        try:
            (module, func), args = pickle.load(inp)
        except EOFError:
            return
        attached = []
        _reset_peak()
        try:
            values = [shared.attach(a, attached) for a in args]
            result = getattr(importlib.import_module(module), func)(*values)
            del values
            reply = ("done", result)
        except Exception:  # noqa: BLE001 (sent back to the caller, which raises it)
            import traceback
            reply = ("failed", traceback.format_exc(limit=8))
        status = _status()  # before the shared pages are unmapped
        if status:
            _PEAK[0] = max(_PEAK[0], status["VmHWM"] - status["RssShmem"])
        for shm in attached:
            with contextlib.suppress(BufferError):
                shm.close()
        pickle.dump(reply, out)
        out.flush()


def _untracked() -> None:
    """Python before 3.13 registers attached shared memory with a resource tracker of the
    worker's own, which would unlink the caller's arrays when the worker ends: a worker only
    attaches, so it registers nothing."""
    with contextlib.suppress(ImportError):
        from multiprocessing import resource_tracker
        resource_tracker.register = lambda *args, **kwargs: None
        resource_tracker.unregister = lambda *args, **kwargs: None


_SCRATCH: list = []


def scratch(nbytes: int, count: int) -> list:
    """``count`` byte buffers of at least ``nbytes`` each, kept in the worker between the
    tasks of an analysis (their pages cost time to fault in anew) until :func:`drop_scratch`."""
    if len(_SCRATCH) < count or _SCRATCH[0].size < nbytes:
        _SCRATCH[:] = []
        _SCRATCH.extend(np.empty(nbytes, np.uint8) for _ in range(count))
    return _SCRATCH[:count]


def drop_scratch() -> None:
    """Free a worker's scratch (at the end of the opening's passes)."""
    _SCRATCH[:] = []
    release_free_memory()


def peak_memory() -> int:
    """A worker's peak private memory in bytes over its tasks since the last call: per task,
    the peak resident set less the shared arrays' pages mapped at its end (Linux; 0
    elsewhere). The interpreter and NumPy count in it. For the benchmarks."""
    peak, _PEAK[0] = _PEAK[0], 0
    return peak


_PEAK = [0]


def _status() -> dict:
    """The byte counts of /proc/self/status (empty where there is none)."""
    try:
        with open("/proc/self/status") as f:
            return {k: int(v.split()[0]) * 1024 for k, v in (line.split(":", 1) for line in f)
                    if v.strip().endswith("kB")}
    except (OSError, ValueError):
        return {}


def _reset_peak() -> None:
    with contextlib.suppress(OSError), open("/proc/self/clear_refs", "w") as f:
        f.write("5")
