"""One writer per run prefix (an exclusive lock on ``RUN.lock`` for the whole run) and
per sweep folder (``OUT/.lock``).

A second process asked to write the same prefix refuses at once with a one-line error
(naming the holder's pid) instead of interleaving its checkpoints and results with the
first. The lock is an ``flock`` on an open file: the kernel releases it when the holder
exits, however it exits, so a killed run never leaves a stale lock behind. While it
holds the lock, the writer also clears what a killed predecessor left: hidden
temporary files of interrupted atomic writes.
"""
from __future__ import annotations

import fcntl
import os
from pathlib import Path

from .atomic import remove_stale_temps
from .errors import OutputLocationError
from .fields import remove_staging_dirs
from .paths import RunPaths


def acquire(path, busy: str) -> int:
    """An exclusive ``flock`` on ``path`` (created), with this process's pid written in it:
    its file descriptor. :class:`OutputLocationError` ``busy`` (``{pid}``: the holder's)
    at once when another process holds it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 32).decode(errors="replace").strip() or "?"
            os.close(fd)
            raise OutputLocationError(busy.replace("{pid}", holder)) from None
        # the holder before us may have removed the file between our open and flock
        if os.path.exists(path) and os.fstat(fd).st_ino == os.stat(path).st_ino:
            break
        os.close(fd)
    os.ftruncate(fd, 0)
    os.write(fd, str(os.getpid()).encode())
    return fd


def release(path, fd: int) -> None:
    """Give up the lock :func:`acquire` took."""
    Path(path).unlink(missing_ok=True)
    os.close(fd)


class FolderLock:
    """Context manager holding ``FOLDER/.lock``: one writer per output folder (a sweep's
    OUT), the second refused at once in one line."""

    def __init__(self, folder, what: str = "sweep"):
        self.folder, self.what, self._fd = Path(folder), what, None

    def __enter__(self) -> "FolderLock":
        self._fd = acquire(self.folder / ".lock",
                           f"another {self.what} (pid {{pid}}) is writing '{self.folder}'; "
                           "wait for it or choose another output folder")
        return self

    def __exit__(self, *exc) -> None:
        release(self.folder / ".lock", self._fd)
        self._fd = None


class RunLock:
    """Context manager holding the lock of ``paths`` (a :class:`RunPaths`)."""

    def __init__(self, paths: RunPaths):
        self.paths, self._fd = paths, None

    def __enter__(self) -> "RunLock":
        self._fd = acquire(self.paths.lock, f"another run (pid {{pid}}) is writing "
                                            f"'{self.paths.stem}'; wait for it or choose "
                                            "another output prefix")
        for target in self.paths.outputs() + [self.paths.checkpoint]:
            remove_stale_temps(target)
        remove_staging_dirs(self.paths.fields)
        return self

    def __exit__(self, *exc) -> None:
        release(self.paths.lock, self._fd)
        self._fd = None
