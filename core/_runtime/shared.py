"""Arrays in shared memory, for the worker processes of :mod:`core._runtime.workers`.

An array made by :func:`arena`'s ``new`` lives in a named shared-memory block, so that a
worker can map the same bytes; it is passed to a worker by name (:func:`spec`) and mapped
there again (:func:`attach`). Its memory goes when the array and its views do, as any
array's; the names are taken off the system when the arena ends.
"""

from __future__ import annotations

import contextlib
import weakref

import numpy as np

_ARRAYS: dict = {}  # name -> (SharedMemory, first byte's address, bytes) of the live shared arrays


@contextlib.contextmanager
def arena(active: bool):
    """``new(shape, dtype)``: an empty array in shared memory if ``active``, else ``np.empty``.

    A shared array's memory is freed when the array (and every view of it) is, as any
    array's; the block's end takes the names of those still alive off the system, so
    nothing is left behind if the caller fails, and they must not be sent to a worker then.
    """
    if not active:
        yield np.empty
        return
    from multiprocessing import shared_memory
    made = []

    def new(shape, dtype):
        dtype = np.dtype(dtype)
        shm = shared_memory.SharedMemory(create=True, size=max(1, int(np.prod(shape)) * dtype.itemsize))
        arr = np.ndarray(shape, dtype, buffer=shm.buf)
        _ARRAYS[shm.name] = (shm, arr.__array_interface__["data"][0], arr.nbytes)
        weakref.finalize(arr, _free, shm.name)
        made.append(shm.name)
        return arr

    try:
        yield new
    finally:
        for name in made:
            if name in _ARRAYS:
                with contextlib.suppress(FileNotFoundError):
                    _ARRAYS[name][0].unlink()


def _free(name: str) -> None:
    """The last view of a shared array is gone: unmap it and take its name off."""
    shm = _ARRAYS.pop(name)[0]
    with contextlib.suppress(FileNotFoundError):
        shm.unlink()
    shm.close()


def spec(a):
    """An argument as it is sent: a shared array (or a view of one) by name, else itself."""
    if not isinstance(a, np.ndarray):
        return a
    ptr = a.__array_interface__["data"][0]
    for name, (_, start, nbytes) in list(_ARRAYS.items()):  # a snapshot: another analysis may add one
        if start <= ptr < start + max(1, nbytes):
            return ("shared", name, ptr - start, a.shape, a.strides, a.dtype.str)
    raise ValueError("an array passed to a worker must be in shared memory (core._runtime.shared.arena)")


def attach(a, attached):
    """An argument as a worker gets it: a shared array mapped again (its block appended to
    ``attached``, for the worker to close), else itself."""
    if not (isinstance(a, tuple) and a and a[0] == "shared"):
        return a
    from multiprocessing import shared_memory
    _, name, offset, shape, strides, dtype = a
    shm = shared_memory.SharedMemory(name=name)
    attached.append(shm)
    return np.ndarray(shape, np.dtype(dtype), buffer=shm.buf, offset=offset, strides=strides)
