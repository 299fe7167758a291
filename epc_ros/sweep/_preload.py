"""Imported once by the forkserver the embedded cluster's workers fork from (see
:func:`epc_ros.sweep.engine.local_client`): epc_ros, Dask and the compiled kernels of every
model are loaded there, so that each worker starts as a copy with everything in place."""

from __future__ import annotations

import signal

import distributed  # noqa: F401 - the worker's own imports, done once here

from .scenario import warm_kernels

# The server starts with SIGINT blocked (engine._start_preloaded_forkserver): from here on
# Ctrl-C is ignored instead, by the server and by every worker forked from it (the process
# that started them handles it and shuts them down).
signal.signal(signal.SIGINT, signal.SIG_IGN)
signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})

for _model in ("M0", "M1", "M2"):
    try:
        warm_kernels(_model)
    except Exception:
        pass
