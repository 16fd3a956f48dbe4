"""Atomic file writes of the tools' configs, checkpoints, exports and evaluation outputs (not of videos, which
imageio streams, or TensorBoard's event files).

    with atomic_path("model_10.pt") as tmp:   # write to tmp (a hidden, uniquely named file next to the
        torch.save(state, tmp)                # target), fsync'd and renamed over it when the block succeeds

A crash mid-write (a killed process, and after the fsync also a power loss) never leaves a truncated target,
and two processes writing the same file never mix their data (the last rename wins). When the write fails
(disk full, read-only folder, no permission) the temporary file is removed and ``WriteFailed`` names the file
and the cause, so the CLIs print one line (``cfg.cli``) and the folder keeps what it had. Files get the usual
permissions (0666 less the umask). Imports nothing but the standard library.
"""

from __future__ import annotations

import contextlib
import datetime
import errno
import os
import tempfile

HINTS = {errno.ENOSPC: "the disk is full: free space or write elsewhere (--log_dir / --out)",
         errno.EROFS: "the file system is read-only: write elsewhere (--log_dir / --out)",
         errno.EACCES: "no permission to write there: write elsewhere (--log_dir / --out)",
         errno.EDQUOT: "the disk quota is exceeded: free space or write elsewhere (--log_dir / --out)"}


class WriteFailed(OSError):
    """A file could not be written; nothing partial was left behind."""


def cause(err: BaseException) -> str:
    """Why a write failed, with the fix where the error code says it."""
    code = getattr(err, "errno", None)
    if code is None and isinstance(err.__context__, OSError):  # e.g. torch wraps the OSError in a RuntimeError
        code = err.__context__.errno
    if code in HINTS:
        return HINTS[code]
    return str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__


def umask() -> int:
    """This process's umask (read without changing it)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _fsync(path: str) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_path(path: str):
    """Yield a temporary path next to ``path``; on success rename it to ``path``, on any error remove it
    (an OSError, or a library's error carrying one, becomes ``WriteFailed``)."""
    folder, name = os.path.split(os.path.abspath(path))
    tmp = None
    try:
        os.makedirs(folder, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{name}.", suffix=".tmp")  # unique: writers never share
        os.close(fd)
        os.chmod(tmp, 0o666 & ~umask())  # mkstemp makes it private; the target gets what open() would give
        yield tmp
        _fsync(tmp)  # the data is on disk before the rename makes it the file
        os.replace(tmp, path)
    except BaseException as err:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.remove(tmp)
        if isinstance(err, OSError) or isinstance(err.__context__, OSError) or "unexpected pos" in str(err):
            raise WriteFailed(f"cannot write {path}: {cause(err)}") from err
        raise


def write_text(path: str, text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp, open(tmp, "w") as f:
        f.write(text)


def replaced_name(path: str) -> str:
    """A free name ``<path>.replaced-<timestamp>[-k]`` for a folder that is set aside, not deleted."""
    base = f"{path}.replaced-{datetime.datetime.now().strftime('%Y-%m-%d_%H-%M-%S')}"
    k = 0
    while os.path.lexists(base if k == 0 else f"{base}-{k}"):
        k += 1
    return base if k == 0 else f"{base}-{k}"


def unwritable_reason(folder: str) -> str | None:
    """Why files cannot be written into ``folder`` (made if missing), or None: its nearest existing ancestor must
    be a folder this process may write into."""
    probe = os.path.abspath(folder)
    while not os.path.lexists(probe):
        probe = os.path.dirname(probe)
    if not os.path.isdir(probe):
        return f"{probe} is not a folder"
    if not os.access(probe, os.W_OK | os.X_OK):
        return f"no permission to write in {probe}"
    return None
