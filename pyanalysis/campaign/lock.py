"""One campaign at a time in a folder: an advisory lock on the folder itself.

Two drivers in one folder would stop each other's solvers and record each
other's cases as failed.  The lock is the kernel's (``flock``) on the
folder, so it goes with the process that holds it however that ends, kill
-9 included, and deleting a file by hand does not undo it (a lock on
``.campaign.lock`` did: a second sweep then stopped the first's solvers);
``.campaign.lock`` records the holder's process id, for the message.  Within
one process it may be taken again (an onset search runs its rounds in the
folder that it holds).
"""

from __future__ import annotations

import contextlib
import fcntl
import logging
import os
import threading
from collections.abc import Iterator
from pathlib import Path

from pyanalysis import jsonout
from pyanalysis.errors import FolderBusy, WriteFailed

__all__ = ["LOCK_FILE", "campaign_lock"]

logger = logging.getLogger(__name__)

LOCK_FILE = ".campaign.lock"

_held: dict[Path, list[int]] = {}  # folder -> [file descriptor, depth]
_guard = threading.Lock()


@contextlib.contextmanager
def campaign_lock(out: Path, name: str = "out", what: str = "a campaign") -> Iterator[None]:
    """Hold the lock of campaign folder ``out`` (an existing folder) while in the block.

    ``name`` and ``what`` word the refusal: the parameter that names the
    folder, and what its holder runs there (a scene run holds its scene's
    folder the same way).

    Raises
    ------
    FolderBusy
        If another process holds it: nothing is written then.
    """
    key = Path(out).resolve()
    with _guard:
        if key in _held:
            _held[key][1] += 1
        else:
            fd = os.open(key, os.O_RDONLY | os.O_DIRECTORY)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                try:
                    holder = (key / LOCK_FILE).read_text(errors="replace").strip()
                except OSError:
                    holder = ""
                raise FolderBusy(str(out), holder or "another process", name, what) from None
            try:
                jsonout.write_text(key / LOCK_FILE, f"{os.getpid()}\n")
            except WriteFailed as exc:
                # Only the message of a refusal needs it; what fails next names the disk
                logger.debug("no holder record: %s", exc)
            _held[key] = [fd, 1]
    try:
        yield
    finally:
        with _guard:
            _held[key][1] -= 1
            if _held[key][1] == 0:
                fcntl.flock(_held[key][0], fcntl.LOCK_UN)
                os.close(_held.pop(key)[0])
