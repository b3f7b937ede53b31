"""Shared fixtures of the Python validation suite."""

import pytest


_KEEP_ALIVE = []


@pytest.fixture(autouse=True)
def fmpy_default_logger():
    """fmpy 0.3.32's native logger proxy (fmpy.logging.addLoggerProxy) forwards every FMU
    message to one process-global Python logger: the last one registered. A
    `simulate_fmu(..., logger=f)` anywhere earlier in the process (test_fmu_validate.py has
    one) leaves it pointing at that call's callback, which is freed when the call ends, so
    the next message through fmpy's default logger is a segmentation fault. Register a
    printing logger that lives as long as the process (docs/using-the-fmus.md, common
    errors). Autouse for the whole suite. This does not cure every case (an FMU container
    from fmu-manipulation-toolbox still crashed after such a call), so the one test that
    passes its own logger runs in a child process (test_fmu_validate.py)."""
    from ctypes import byref

    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, printLogMessage
    from fmpy.logging import addLoggerProxy

    if not _KEEP_ALIVE:
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(printLogMessage)
        _KEEP_ALIVE.append(callbacks)
    addLoggerProxy(byref(_KEEP_ALIVE[0]))
