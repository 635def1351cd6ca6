"""Content digests of a run folder: which files belong to one run.

``run.json`` records the sha256 of every file of the folder (:func:`content_digests`);
:func:`check_digests` refuses a folder whose files do not belong together (a file changed,
missing, or left by another run).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from vicontrol.io import RunFolderError

__all__ = ["RECORD_FILES", "UNDIGESTED", "check_digests", "content_digests"]

#: Files of a run folder that are not in its digest list: the record itself, and the report
#: pages written after it.
UNDIGESTED = ("run.json", "index.html", "replay.html")
#: Files that belong to one run: present but not in the digest list means another run's.
RECORD_FILES = ("signals.npz", "signals.csv", "metrics.json", "scenario.yaml")


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def content_digests(folder: Path) -> dict[str, str]:
    """``{relative path: sha256}`` of every file of a run folder but :data:`UNDIGESTED` and
    hidden ones (recorded in ``run.json``, checked by :func:`check_digests`)."""
    folder = Path(folder)
    out = {}
    for path in sorted(folder.rglob("*")):
        rel = path.relative_to(folder).as_posix()
        if path.is_file() and rel not in UNDIGESTED and not any(
                part.startswith(".") for part in path.relative_to(folder).parts):
            out[rel] = _sha256(path)
    return out


def check_digests(folder: Path, digests: dict | None) -> None:
    """Refuse a folder whose files do not belong together: a listed file missing or changed,
    or a record file of another run beside them. Folders written before digests pass."""
    if digests is None:
        return
    folder = Path(folder)
    for rel, digest in digests.items():
        path = folder / rel
        if not path.is_file():
            raise RunFolderError(path, "missing: the folder is not the run its run.json records")
        if _sha256(path) != digest:
            raise RunFolderError(path, "changed since the run wrote it (its content digest "
                                 "differs from run.json's): the folder mixes two runs; rerun "
                                 "the scenario into a new folder")
    for name in RECORD_FILES:
        if (folder / name).is_file() and name not in digests:
            raise RunFolderError(folder / name, "not of the run that run.json records (a file "
                                 "left by another run): rerun the scenario into a new folder")
