"""Atomic writes: a file appears complete under its name or not at all.

The writer fills a hidden temporary file beside the target (``.NAME.XXXX.tmpSUFFIX``,
same folder, so the final rename is atomic) which is then renamed onto the target; on
any error the temporary file is removed. A process killed mid-write leaves only such a
hidden file, which :func:`remove_stale_temps` clears the next time the same target is
written under its lock.
"""
from __future__ import annotations

import os
import signal
import tempfile
from pathlib import Path


def _temp_pattern(path: Path) -> str:
    return f".{path.name}.*.tmp{path.suffix}"


def temp_file(path: Path) -> Path:
    """A new, empty temporary file beside ``path`` (the caller renames or removes it)."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=f".tmp{path.suffix}")
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600 files
    return Path(tmp)


def _fault_point(path: Path) -> None:
    """Fault injection for the crash tests: ``CHIRAL_PLATES_FAULT=kill-before-rename:SUFFIX:N``
    kills this process (SIGKILL) at its N-th write of a file ending in SUFFIX, after the
    temporary file is written and before it is renamed."""
    spec = os.environ.get("CHIRAL_PLATES_FAULT", "")
    if not spec.startswith("kill-before-rename:"):
        return
    _, suffix, count = spec.split(":")
    if path.name.endswith(suffix):
        _FAULT_COUNT[suffix] = _FAULT_COUNT.get(suffix, 0) + 1
        if _FAULT_COUNT[suffix] == int(count):
            os.kill(os.getpid(), signal.SIGKILL)


_FAULT_COUNT: dict = {}


def atomic_write(path, writer) -> Path:
    """Call ``writer(tmp_path)`` and rename the result onto ``path`` (no half-written files)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_file(path)
    try:
        writer(str(tmp))
        _fault_point(path)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def remove_stale_temps(path) -> list[Path]:
    """Delete temporary files a killed writer of ``path`` left behind; returns them."""
    path = Path(path)
    if not path.parent.is_dir():
        return []
    stale = sorted(path.parent.glob(_temp_pattern(path)))
    for p in stale:
        p.unlink(missing_ok=True)
    return stale
