"""Strict YAML loading and ``extends:`` resolution for scenario files.

:func:`load_yaml` reads one file with PyYAML's safe loader, except that a key repeated in a mapping
is an error (PyYAML would silently keep the last one) and every failure is a
:class:`~vicontrol.exceptions.ConfigError` naming the file (and line and column for syntax errors).

:func:`load_document` also resolves ``extends:`` (one file name or a list; relative names are
relative to the file that names them). Each base is loaded and resolved recursively, the bases are
merged in order (a later base wins), then the file itself is merged on top with
:func:`deep_merge`:

* mappings merge key by key, recursively; anything else (lists, scalars) is replaced;
* a mapping whose ``type:`` differs from the ``type:`` of the base mapping at the same place
  replaces it (switching ``generator: {type: avitg}`` drops the base's pbavitg-only keys);
* a key set to ``null`` stays ``null`` in the result; the schema then reads it as "use the
  default" for fields that have one (see :mod:`vicontrol.config.schema`).

Relative file paths under a key named in ``path_keys`` (``urdf`` by default) are made absolute
against the directory of the file they are written in, before merging, so a base in another folder
can name its own URDF. A value counts as a path when it contains a ``/``, has a file suffix
(``arm.urdf``) or names an existing file; a bare name such as ``panda`` (an example-robot-data
robot), an absolute path and a URI (``package://...``) are left as they are.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Iterable
from pathlib import Path

import yaml

from vicontrol.exceptions import ConfigError

__all__ = ["deep_merge", "load_document", "load_yaml"]

_MERGE_TAG = "tag:yaml.org,2002:merge"


class StrictLoader(yaml.SafeLoader):
    """SafeLoader that raises :class:`ConfigError` on a key repeated in a mapping."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            first: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == _MERGE_TAG:  # "<<: *anchor" may legitimately be overridden
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    line = first.get(key)
                except TypeError:  # unhashable key: the base class reports it
                    continue
                if line is not None:
                    raise ConfigError(
                        f"duplicate key {key!r} at line {key_node.start_mark.line + 1} "
                        f"(first at line {line}): PyYAML would silently keep the last one",
                        source=self.name)
                first[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep=deep)


def load_yaml(path: str | os.PathLike) -> dict:
    """Read one YAML file whose top level is a mapping, strictly (see module docs).

    Raises:
        ConfigError: Missing or unreadable file, syntax error, duplicate key, or a top level that
            is not a mapping.
    """
    p = Path(path)
    src = str(p)
    if not p.is_file():
        what = "is a directory, not a file" if p.is_dir() else "not found"
        raise ConfigError(f"scenario file {what}: {src}")
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigError(f"cannot read the file: {e}", source=src) from None
    loader = StrictLoader(text)
    loader.name = src
    try:
        data = loader.get_single_data()
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "unknown position"
        problem = e.problem or e.context or "invalid YAML"
        ctx = ""
        if e.context and e.problem and e.context_mark is not None:
            ctx = f" ({e.context} at line {e.context_mark.line + 1})"
        raise ConfigError(f"YAML error at {where}: {problem}{ctx}", source=src) from None
    except yaml.YAMLError as e:
        raise ConfigError(f"YAML error: {e}", source=src) from None
    finally:
        loader.dispose()
    if data is None:
        raise ConfigError("the file is empty; expected a mapping (key: value lines)", source=src)
    if not isinstance(data, dict):
        kind = "list" if isinstance(data, list) else type(data).__name__
        raise ConfigError(f"the top level must be a mapping (key: value lines), got a {kind}",
                          source=src)
    return data


def deep_merge(base: object, override: object, type_key: str = "type") -> object:
    """``override`` merged onto ``base`` (neither is modified; see module docs for the rules)."""
    if not (isinstance(base, dict) and isinstance(override, dict)):
        return copy.deepcopy(override)
    if type_key in base and type_key in override and base[type_key] != override[type_key]:
        return copy.deepcopy(override)
    out = copy.deepcopy(base)
    for k, v in override.items():
        out[k] = deep_merge(base[k], v, type_key) if k in base else copy.deepcopy(v)
    return out


def _looks_like_path(value: str, folder: Path) -> bool:
    return "/" in value or os.sep in value or bool(Path(value).suffix) or (
        folder / value).exists()


def _absolutize(node: object, path_keys: frozenset[str], folder: Path) -> object:
    """Copy of ``node`` with relative paths under ``path_keys`` made absolute against ``folder``."""

    def fix(v):
        if isinstance(v, str) and v and "://" not in v and _looks_like_path(v, folder):
            return v if os.path.isabs(v) else os.path.normpath(folder / Path(v).expanduser())
        if isinstance(v, list):
            return [fix(x) for x in v]
        return v

    if isinstance(node, dict):
        return {k: fix(v) if k in path_keys else _absolutize(v, path_keys, folder)
                for k, v in node.items()}
    if isinstance(node, list):
        return [_absolutize(v, path_keys, folder) for v in node]
    return node


def _resolve(path: Path, chain: tuple[Path, ...], files: list[str],
             path_keys: frozenset[str]) -> dict:
    real = path.resolve()
    if real in chain:
        names = " -> ".join(str(p) for p in (*chain[chain.index(real):], real))
        raise ConfigError(f"extends cycle: {names}", "extends", str(chain[-1]))
    doc = _absolutize(load_yaml(path), path_keys, real.parent)
    bases = doc.pop("extends", None)
    if bases is None:
        bases = []
    elif isinstance(bases, str):
        bases = [bases]
    if not isinstance(bases, list) or not all(isinstance(b, str) and b for b in bases):
        raise ConfigError(f"expected a file name or a list of file names, got {bases!r}",
                          "extends", str(path))
    merged: dict = {}
    for b in bases:
        bp = Path(b).expanduser()
        bp = bp if bp.is_absolute() else real.parent / bp
        if not bp.is_file():
            raise ConfigError(f"base file not found: {bp}", "extends", str(path))
        merged = deep_merge(merged, _resolve(bp, (*chain, real), files, path_keys))
    files.append(str(real))
    return deep_merge(merged, doc)


def load_document(path: str | os.PathLike,
                  path_keys: Iterable[str] = ("urdf",)) -> tuple[dict, list[str]]:
    """Load a scenario file and the files it ``extends`` (see module docs).

    Returns:
        The merged document (without ``extends``) and the absolute paths of the files read, in
        merge order: bases before the file that extends them, the top file last.

    Raises:
        ConfigError: Any :func:`load_yaml` error, a missing base, a bad ``extends`` value, or a
            cycle (the message lists the chain of files).
    """
    files: list[str] = []
    return _resolve(Path(path), (), files, frozenset(path_keys)), files
