"""SIGINT and SIGTERM as :class:`~pyanalysis.errors.Interrupted`, so that a run stops cleanly.

The solver runs in a session of its own (:class:`~pyanalysis.foam.executors.LocalExecutor`),
out of reach of the terminal's Ctrl-C; a driver that is stopped must stop it
itself.  Within :func:`interrupt_on_signals` either signal raises
:class:`Interrupted` in the main thread, wherever it is: the runner
(:func:`pyanalysis.foam.runner.run_case`) then stops the run that it follows,
a campaign (:func:`pyanalysis.campaign.run.run_campaign`) its running cases,
and the command line exits with status 130, without a traceback.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from typing import Any

from pyanalysis.errors import Interrupted

__all__ = ["SIGNALS", "interrupt_on_signals"]

#: The signals that stop a driver cleanly.
SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _raise(signum: int, frame: Any) -> None:
    raise Interrupted(f"signal {signum}")


@contextlib.contextmanager
def interrupt_on_signals() -> Iterator[None]:
    """Within the block SIGINT and SIGTERM raise :class:`Interrupted` (main thread only).

    In another thread the handlers cannot be set and the block runs as it
    is; the previous handlers come back at its end.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, _raise) for s in SIGNALS}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
