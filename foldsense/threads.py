"""Single-threaded BLAS while :func:`foldsense.analyze` runs.

Every matrix product of the pipeline is small (a few thousand rows by three to six columns), and
OpenBLAS's worker threads cost more than they bring there: on the 2-core machine of 2026-12-18,
with a second process busy, one 1500 × 3 by 3 × 256 product took 1.96 ms with numpy's default two
threads and 0.21 ms with one; ``analyze`` (dfs), the limit alternated within one process over
3 × 30 held-out frames, 74.4 ms median with two threads against 70.4 ms with one. OpenCV's own
threads were no slower than one (left alone).
"""

from __future__ import annotations

import contextlib
import functools
import threading

_lock = threading.Lock()
_users = 0
_limiter = None
_controller = None


@contextlib.contextmanager
def single_threaded_blas():
    """Limit the process's BLAS libraries to one thread inside the block.

    The limit is process-wide (BLAS has no per-thread setting): other threads' BLAS calls run
    single-threaded meanwhile too. Nested and concurrent blocks share one limit, set by the first
    to enter and restored by the last to leave.
    """
    global _users, _limiter, _controller
    with _lock:
        if _users == 0:
            if _controller is None:
                from threadpoolctl import ThreadpoolController

                _controller = ThreadpoolController()
            _limiter = _controller.limit(limits=1, user_api="blas")
        _users += 1
    try:
        yield
    finally:
        with _lock:
            _users -= 1
            if _users == 0:
                _limiter.restore_original_limits()
                _limiter = None


def with_single_threaded_blas(func):
    """Decorate ``func`` to run inside :func:`single_threaded_blas`."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with single_threaded_blas():
            return func(*args, **kwargs)

    return wrapper
