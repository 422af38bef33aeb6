"""Atomic file writes: a temporary file in the target's folder, then a rename.

An interrupted job leaves either the old file or the new one, never half of it.
The result gets the permissions an ordinary ``open`` would give (0666 minus umask).

A folder that cannot take the file (missing, under a regular file, read-only, full, no
permission) is raised as :class:`railslosh.errors.OutputError`, one line naming the folder
and the reason (``results/x: cannot write runs.nc there (No space left on device)``); the
temporary file is removed.
"""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
from pathlib import Path

from railslosh.errors import OutputError

#: errors of a write that are the folder's or the disk's, not the program's
OUTPUT_ERRNOS = frozenset(
    {
        errno.ENOSPC,
        errno.EDQUOT,
        errno.EROFS,
        errno.EACCES,
        errno.EPERM,
        errno.ENOENT,
        errno.ENOTDIR,
        errno.EEXIST,
        errno.EFBIG,
        errno.EISDIR,
    }
)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def output_error(path, exc: OSError) -> OutputError:
    """The one-line error of a file that cannot be written to its folder."""
    path = Path(path)
    reason = exc.strerror or str(exc)
    if exc.errno in (errno.EEXIST, errno.ENOTDIR):
        reason = f"{reason}: a part of the folder's path is a file"
    return OutputError(f"{path.parent}: cannot write {path.name} there ({reason})")


def check_folder(path) -> None:
    """OutputError unless the folder of the file ``path`` exists (checked before the work
    of a command that does not make folders)."""
    folder = Path(path).parent
    if folder.is_dir():
        return
    code = (
        errno.ENOTDIR
        if any(p.is_file() for p in folder.parents) or folder.is_file()
        else errno.ENOENT
    )
    raise output_error(path, OSError(code, os.strerror(code), str(folder)))


def make_folder(path) -> None:
    """Make the folder of the file ``path`` (and its parents); OutputError if it cannot be."""
    try:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise output_error(path, exc) from None


@contextlib.contextmanager
def atomic_path(path, *, suffix: str | None = None, make_parents: bool = True):
    """Yield a temporary path beside ``path``; on success it replaces ``path``.

    An :class:`OSError` of the folder or the disk (:data:`OUTPUT_ERRNOS`), while making the
    folder, writing the temporary file or renaming it, becomes an OutputError."""
    path = Path(path)
    if make_parents:
        make_folder(path)
    try:
        fd, tmp = tempfile.mkstemp(
            prefix=f".{path.name}.",
            suffix=path.suffix if suffix is None else suffix,
            dir=path.parent,
        )
    except OSError as exc:
        raise output_error(path, exc) from None
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        if exc.errno in OUTPUT_ERRNOS:
            raise output_error(path, exc) from None
        raise
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path, text: str, *, make_parents: bool = True) -> Path:
    with atomic_path(path, suffix=".tmp", make_parents=make_parents) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
    return Path(path)
