"""Atomic file writes: a file or folder appears complete or not at all; one writer per folder.

Every writer fills a temporary name next to its target and renames it into place
(:func:`os.replace`, atomic on one file system); on any error, also ``KeyboardInterrupt``, the
temporary is removed and the old target, if any, is left as it was.

A whole folder (a run folder) is written under the hidden name ``.<name>.partial-<pid>-<tag>``
next to it and swapped in at the end (:func:`folder_atomic`): the old folder, if any, goes to
``.<name>.trash-<pid>-<tag>`` and is removed. Hidden folders of this pattern whose process
``<pid>`` is gone (a killed write) are removed by the next write into the same parent.
:func:`folder_lock` keeps a second process from writing the same folder at once.
"""

from __future__ import annotations

import ctypes
import errno
import json
import os
import re
import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from vicontrol.exceptions import VicontrolError

__all__ = ["FolderBusy", "HIDDEN_FOLDER", "RunFolderError", "clean_stale", "copy_atomic",
           "files_atomic", "folder_atomic", "folder_lock", "pid_alive", "probe_writable",
           "read_json", "remove_folder", "write_npz_atomic", "write_text_atomic"]

#: The hidden folders this module makes next to a folder it writes (``partial``: the new
#: contents; ``trash``: the old folder on its way out), with the id of the writing process.
HIDDEN_FOLDER = re.compile(r"^\.(?P<name>.+)\.(?P<kind>partial|trash)-(?P<pid>\d+)-[\w]+$")


class FolderBusy(VicontrolError):
    """Another living process holds the lock of a folder (it is writing it).

    Attributes:
        folder: The folder.
        pid: The process holding it.
    """

    def __init__(self, folder: Path, pid: int, what: str, lock: Path):
        self.folder, self.pid = folder, pid
        super().__init__(f"{what} {folder} is being written by process {pid} (lock file {lock}): "
                         "wait for it to finish or choose another folder")


class RunFolderError(VicontrolError):
    """A run folder that cannot be read: a file missing, truncated or not of this run.

    Attributes:
        path: The file (or folder) at fault.
    """

    def __init__(self, path: Path, reason: str):
        self.path = path
        super().__init__(f"cannot read the run folder: {path}: {reason}")


def _through_temporary(path, fill: Callable[[int, str], None]) -> None:
    """Create a hidden temporary file next to ``path``, let ``fill(fd, name)`` write it (and
    close ``fd``), then rename it over ``path``. The file gets the usual permissions
    (``0o666`` less the umask), not the private ones of :func:`tempfile.mkstemp`: a run folder
    on a shared machine is readable by the others as any file written there."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_umask())
        fill(fd, tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def read_json(path: Path):
    """The JSON in ``path``, or None when it is missing or not JSON."""
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def write_text_atomic(path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` through a temporary file and a rename."""

    def fill(fd: int, _tmp: str) -> None:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)

    _through_temporary(path, fill)


class OutputFileError(VicontrolError):
    """A file the user asked for (``--html``, ``--output``) that cannot be written."""

    def __init__(self, path: Path, exc: OSError):
        self.path = path
        if isinstance(exc, IsADirectoryError):
            reason = "it is a folder"
        elif isinstance(exc, NotADirectoryError):
            reason = "a part of its path is a file, not a folder"
        elif isinstance(exc, FileNotFoundError):
            reason = f"its folder {path.parent} does not exist"
        else:
            reason = exc.strerror or str(exc)
        super().__init__(f"{path} cannot be written: {reason}; choose another file")


def write_output_file(path, text: str) -> Path:
    """Write ``text`` (UTF-8) to a file the user named (``--output``, ``--html``), through it:
    a symbolic link's target, ``/dev/stdout`` or a pipe are written, not replaced. An
    :class:`OutputFileError` (bad input, exit code 2) names the file and why it cannot be
    written."""
    path = Path(path)
    try:
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(text)
    except OSError as exc:
        raise OutputFileError(path, exc) from None
    return path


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
    """The process's umask, read without changing it where Linux tells it (``os.umask`` can
    only set it: setting and restoring it races with other threads writing files)."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def pid_alive(pid: int) -> bool:
    """True when a process ``pid`` exists (it may belong to another user)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def clean_stale(parent) -> list[Path]:
    """Remove the hidden folders of :data:`HIDDEN_FOLDER` in ``parent`` whose writing process
    is gone (a write that was killed); return them. Nothing else is touched."""
    removed = []
    try:
        entries = list(Path(parent).iterdir())
    except OSError:
        return removed
    for entry in entries:
        m = HIDDEN_FOLDER.match(entry.name)
        if m and entry.is_dir() and not entry.is_symlink() and not pid_alive(int(m["pid"])):
            shutil.rmtree(entry, ignore_errors=True)
            removed.append(entry)
    return removed


def _hidden(path: Path, kind: str) -> Path:
    """A new, empty hidden folder ``.<name>.<kind>-<pid>-<tag>`` next to ``path``."""
    return Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.{kind}-{os.getpid()}-"))


def _exchange(a: Path, b: Path) -> bool:
    """Swap the two paths in one step (Linux ``renameat2(RENAME_EXCHANGE)``); False where the
    system cannot."""
    func = getattr(_LIBC, "renameat2", None) if _LIBC is not None else None
    if func is None:
        return False
    at_fdcwd, rename_exchange = -100, 2
    rc = func(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange)
    if rc == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(a))


try:
    _LIBC = ctypes.CDLL(None, use_errno=True)
except OSError:  # pragma: no cover - no C library to call
    _LIBC = None


def remove_folder(path) -> None:
    """Remove the folder ``path`` whole: renamed first to a hidden ``trash`` folder next to it
    (as :func:`folder_atomic` does with an old folder), so that a killed removal never leaves
    part of the old folder at ``path``."""
    path = Path(path)
    trash = _hidden(path, "trash")
    os.replace(path, trash / path.name)
    shutil.rmtree(trash, ignore_errors=True)


def _swap_in(tmp: Path, path: Path) -> None:
    """Put the complete folder ``tmp`` at ``path``; the old ``path`` (if any) is removed."""
    if not path.is_dir():
        os.replace(tmp, path)
        return
    if _exchange(tmp, path):  # tmp now holds the old folder, under its hidden name
        shutil.rmtree(tmp, ignore_errors=True)
        return
    trash = _hidden(path, "trash")
    os.replace(path, trash / path.name)
    try:
        os.replace(tmp, path)
    except BaseException:
        os.replace(trash / path.name, path)  # put the old folder back
        raise
    finally:
        shutil.rmtree(trash, ignore_errors=True)


@contextmanager
def folder_atomic(path) -> Iterator[Path]:
    """Yield a hidden temporary folder next to ``path``; when the block ends without error,
    swap it in as ``path`` whole (an old ``path`` is replaced, none of its files is kept);
    remove it otherwise, leaving any old ``path`` as it was.

    Hidden folders of killed writes next to ``path`` are removed first (:func:`clean_stale`).
    The folder gets the usual permissions (``0o777`` less the umask), not the private ones of
    :func:`tempfile.mkdtemp`.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    clean_stale(path.parent)
    tmp = _hidden(path, "partial")
    try:
        os.chmod(tmp, 0o777 & ~_umask())
        yield tmp
        _swap_in(tmp, path)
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


def probe_writable(folder) -> None:
    """Create ``folder`` (and its parents) if missing, then create, fill (one page) and remove a
    hidden probe file in it.

    Raises:
        OSError: The folder cannot be created or written (no permission, a read-only or full
            file system, a file in the way).
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    fd, probe = tempfile.mkstemp(dir=folder, prefix=f".probe-{os.getpid()}-", suffix=".tmp")
    try:
        os.write(fd, b"\0" * 4096)
        os.fsync(fd)
    finally:
        os.close(fd)
        os.unlink(probe)


#: Locks this process holds (resolved lock file paths): a nested lock of the same folder is a
#: no-op.
_HELD: set[str] = set()


def _lock_path(folder: Path) -> Path:
    return folder.parent / f".{folder.name}.lock"


def _lock_owner(lock: Path) -> int:
    try:
        return int(lock.read_text(encoding="ascii").strip() or 0)
    except (OSError, ValueError):
        return 0


@contextmanager
def folder_lock(folder, what: str = "run folder") -> Iterator[None]:
    """Hold the lock file ``.<name>.lock`` next to ``folder`` (created with ``O_EXCL``, holding
    this process's id) for the block; a lock left by a process that is gone is taken over.
    Nested locks of one folder in one process are allowed.

    Raises:
        FolderBusy: A living process holds the lock.
    """
    folder = Path(folder)
    lock = _lock_path(folder)
    key = str(lock.resolve())
    if key in _HELD:
        yield
        return
    lock.parent.mkdir(parents=True, exist_ok=True)
    for _attempt in range(3):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            break
        except FileExistsError:
            owner = _lock_owner(lock)
            if owner and owner != os.getpid() and pid_alive(owner):
                raise FolderBusy(folder, owner, what, lock) from None
            if owner == 0 and _attempt == 0:  # being written this instant: look again
                continue
            try:
                lock.unlink()  # its holder is gone
            except FileNotFoundError:
                pass
    else:
        raise FolderBusy(folder, _lock_owner(lock), what, lock)
    try:
        os.write(fd, f"{os.getpid()}\n".encode("ascii"))
    finally:
        os.close(fd)
    _HELD.add(key)
    try:
        yield
    finally:
        _HELD.discard(key)
        try:
            if _lock_owner(lock) == os.getpid():
                lock.unlink()
        except FileNotFoundError:
            pass
