"""Atomic file writes: a file or folder appears complete or not at all.

Every writer fills a temporary name next to its target and renames it into place
(:func:`os.replace`, atomic on one file system); on any error, also ``KeyboardInterrupt``, the
temporary is removed and the old target, if any, is left as it was.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

__all__ = ["copy_atomic", "files_atomic", "folder_atomic", "write_npz_atomic",
           "write_text_atomic"]


def _through_temporary(path, fill: Callable[[int, str], None]) -> None:
    """Create a hidden temporary file next to ``path``, let ``fill(fd, name)`` write it (and
    close ``fd``), then rename it over ``path``."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        fill(fd, tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_text_atomic(path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` through a temporary file and a rename."""

    def fill(fd: int, _tmp: str) -> None:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)

    _through_temporary(path, fill)


def copy_atomic(src, dst) -> None:
    """Copy the file ``src`` (contents and times, as :func:`shutil.copy2`) to ``dst``."""

    def fill(fd: int, tmp: str) -> None:
        os.close(fd)
        shutil.copy2(src, tmp)

    _through_temporary(dst, fill)


def write_npz_atomic(path, arrays: dict[str, np.ndarray]) -> None:
    """Write ``arrays`` to ``path`` as a compressed ``.npz`` (:func:`numpy.savez_compressed`)."""

    def fill(fd: int, _tmp: str) -> None:
        with os.fdopen(fd, "wb") as fh:
            np.savez_compressed(fh, **arrays)

    _through_temporary(path, fill)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextmanager
def folder_atomic(path) -> Iterator[Path]:
    """Yield a hidden temporary folder next to ``path``; rename it to ``path`` when the block
    ends without error, remove it otherwise. ``path`` must not exist yet.

    The folder gets the usual permissions (``0o777`` less the umask), not the private ones of
    :func:`tempfile.mkdtemp`.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.partial-"))
    try:
        os.chmod(tmp, 0o777 & ~_umask())
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


@contextmanager
def files_atomic(folder) -> Iterator[Path]:
    """Yield a hidden temporary folder next to ``folder``; when the block ends without error,
    move each file written there into ``folder`` (created if missing), replacing its namesake.
    The temporary folder is removed in any case.

    Each file is replaced atomically, the set of files is not: a file not written this time
    keeps its old version.
    """
    folder = Path(folder)
    tmp = Path(tempfile.mkdtemp(dir=folder.parent, prefix=f".{folder.name}."))
    try:
        yield tmp
        folder.mkdir(exist_ok=True)
        for f in sorted(tmp.iterdir()):
            os.replace(f, folder / f.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
