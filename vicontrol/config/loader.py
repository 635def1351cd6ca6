"""Strict YAML loading and ``extends:`` resolution for scenario files.

:func:`load_yaml` reads one file with PyYAML's safe loader, except that a key repeated in a mapping
is an error (PyYAML would silently keep the last one) and every failure is a
:class:`~vicontrol.exceptions.ConfigError` naming the file (and line and column for syntax errors).

:func:`load_document` also resolves ``extends:`` (one file name or a list; relative names are
relative to the file that names them). Each base is loaded and resolved recursively, the bases are
merged in order (a later base wins), then the file itself is merged on top with
:func:`deep_merge`:

* mappings merge key by key, recursively; anything else (lists, scalars) is replaced;
* a one-of section (a mapping whose kind is chosen by one key: ``type:`` in most sections,
  ``dist:`` in the distributions of ``sweep.monte_carlo``; the schema's
  :class:`~vicontrol.config.engine.OneOf` names it, its ``discriminator``) whose kind in the
  file differs from its kind in the base starts again from the file's keys: of the base's keys
  it keeps only those that are the same setting in the new kind (one field object the schema
  declares for both kinds: a controller's ``null_space``, ``singularity``, ``effort_limit``,
  ``rate_limit``; every key between ``fbavic`` and ``fbic``; a curved surface's
  ``reference_point``) and keys of the new kind that the old kind does not have (set ahead of
  the kind, as dotted overrides may be in any order). A key both kinds have as different
  settings is dropped: a sinusoid's ``phase`` (one per axis) under a ``circle`` (one angle), a
  ``normal`` distribution's ``mean`` under a ``lognormal`` (the mean of log x); so is a key the
  new kind does not have (a base plane's ``point`` under a ``sphere``). The kind is the
  selecting key when written, else the section's default kind (``environment.surface`` without
  ``type:`` is a plane, ``controller`` without it ``fbavic``), and the rule is the same either
  way. Without a schema only a written ``type:`` counts, and a change of it keeps no base key;
* a key set to ``null`` stays ``null`` in the result; the schema then reads it as "use the
  default" for fields that have one (see :mod:`vicontrol.config.schema`).

Relative file paths under a key named in ``path_keys`` (``urdf`` by default) are made absolute
against the directory of the file they are written in, before merging, so a base in another folder
can name its own URDF. A value counts as a path when it contains a ``/``, has a file suffix
(``arm.urdf``) or names an existing file; a bare name such as ``panda`` (an example-robot-data
robot), an absolute path and a URI (``package://...``) are left as they are.

Hostile or broken input never hangs and never escapes as a traceback; each of these is a
:class:`ConfigError` naming the file and the limit:

* a file over :data:`MAX_FILE_BYTES` is refused before it is read (and never read whole);
* bytes that are not UTF-8 and control characters YAML does not allow are reported with their
  line and column;
* nesting deeper than :data:`MAX_NESTING` is refused while composing, before Python's recursion
  limit is reached;
* a document may have at most :data:`MAX_NODES` nodes (lists, mappings and values), counted
  while composing with every alias (``*name``) expanded: a few hundred bytes of nested aliases
  ("billion laughs") are refused before anything is expanded, and so is an alias inside its own
  anchor (a recursive document). PyYAML composes about 20 000 nodes a second, so the limit also
  bounds the time a file can take;
* a value PyYAML's constructors cannot build (``2001-02-30``, ``!!int ""``) names its position.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Iterable
from pathlib import Path

import yaml

from vicontrol.config.engine import Mapping, OneOf, Section
from vicontrol.exceptions import ConfigError, VicontrolError

__all__ = ["MAX_FILE_BYTES", "MAX_NESTING", "MAX_NODES", "deep_merge", "load_document",
           "load_yaml"]

_MERGE_TAG = "tag:yaml.org,2002:merge"

#: Largest scenario file read [bytes] (1 MiB; the shipped scenarios are under 5 KiB).
MAX_FILE_BYTES = 1 << 20
#: Deepest nesting of lists and mappings in one file (a scenario needs about 6).
MAX_NESTING = 100
#: Most nodes (lists, mappings, values) in one document, aliases expanded; the shipped scenarios
#: have under 300.
MAX_NODES = 50_000


def _clip(text: str, n: int = 60) -> str:
    return text if len(text) <= n else text[:n] + "..."


def _where(mark) -> str:
    """``"line 3, column 7"`` of a PyYAML mark (both 1-based), or ``"unknown position"``."""
    return f"line {mark.line + 1}, column {mark.column + 1}" if mark else "unknown position"


class StrictLoader(yaml.SafeLoader):
    """SafeLoader with the limits of the module docs and no silently repeated keys.

    Raises :class:`ConfigError` on a key repeated in a mapping, nesting deeper than
    :data:`MAX_NESTING`, more than :data:`MAX_NODES` nodes (aliases expanded), an alias of the
    node it is in; a constructor's own failure becomes a ``ConstructorError`` at the
    value's position.
    """

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0
        self._n_nodes = 0  # nodes composed so far, aliases expanded
        self._alias_nodes = 0  # of which added by aliases
        self._sizes: dict[int, int] = {}  # id of a finished node -> its size, aliases expanded

    def _refuse(self, message: str, mark) -> ConfigError:
        return ConfigError(f"YAML error at {_where(mark)}: {message}", source=self.name)

    def fetch_flow_collection_start(self, TokenClass):
        # The scanner keeps one possible key per open flow level and checks them all for each
        # token: refuse deep flow nesting here, before that becomes quadratic.
        if self.flow_level >= MAX_NESTING:
            raise self._refuse(self._too_deep, self.get_mark())
        super().fetch_flow_collection_start(TokenClass)

    _too_deep = (f"lists and mappings nested more than {MAX_NESTING} deep; allowed: at most "
                 f"{MAX_NESTING} levels")

    def compose_node(self, parent, index):
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            node = super().compose_node(parent, index)
            size = self._sizes.get(id(node))
            if size is None:
                raise self._refuse(f"alias *{event.anchor} refers to the node it is in (a "
                                   "recursive document); allowed: aliases of finished nodes",
                                   event.start_mark)
            self._alias_nodes += size
            self._count(size, event.start_mark)
            return node
        if self._depth >= MAX_NESTING:
            raise self._refuse(self._too_deep, event.start_mark)
        self._depth += 1
        start = self._n_nodes
        try:
            node = super().compose_node(parent, index)
        finally:
            self._depth -= 1
        self._count(1, event.start_mark)
        self._sizes[id(node)] = self._n_nodes - start
        return node

    def _count(self, n: int, mark) -> None:
        self._n_nodes += n
        if self._n_nodes > MAX_NODES:
            aliases = (f", {self._alias_nodes} of them through aliases: nested aliases (a "
                       "\"billion laughs\" document) are refused before they are expanded"
                       if self._alias_nodes else "")
            raise self._refuse(f"the document has more than {MAX_NODES} nodes{aliases}; "
                               f"allowed: at most {MAX_NODES} lists, mappings and values, "
                               "aliases counted expanded", mark)

    def construct_object(self, node, deep=False):
        try:
            return super().construct_object(node, deep=deep)
        except (yaml.YAMLError, VicontrolError):
            raise
        except Exception as exc:  # noqa: BLE001 - bad input, whatever the constructor raised
            # PyYAML's constructors fail with bare errors: 2001-02-30 (ValueError), !!int ""
            # (IndexError), !!timestamp "" (AttributeError)
            what = (f"value {_clip(repr(node.value))}" if isinstance(node, yaml.ScalarNode)
                    else "node")
            raise yaml.constructor.ConstructorError(
                None, None, f"cannot read the {node.tag} {what}: {exc}", node.start_mark
            ) from None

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


def _read_text(p: Path, src: str) -> str:
    """The file's text, refused when over :data:`MAX_FILE_BYTES` or not UTF-8."""
    limit = f"allowed: at most {MAX_FILE_BYTES} bytes ({MAX_FILE_BYTES / 2**20:g} MiB)"
    try:
        size = p.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ConfigError(f"the file has {size} bytes; {limit}", source=src)
        with p.open("rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)  # never more, even if the file grew meanwhile
    except OSError as e:
        raise ConfigError(f"cannot read the file: {e.strerror or e}", source=src) from None
    if len(data) > MAX_FILE_BYTES:
        raise ConfigError(f"the file has more than {MAX_FILE_BYTES} bytes; {limit}", source=src)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        line_start = data.rfind(b"\n", 0, e.start) + 1
        column = len(data[line_start:e.start].decode("utf-8", "replace")) + 1
        raise ConfigError(f"byte 0x{data[e.start]:02x} at line {line}, column {column} is not "
                          f"UTF-8 ({e.reason}); allowed: UTF-8 text", source=src) from None


def _reader_error(e: yaml.reader.ReaderError, text: str, src: str) -> ConfigError:
    """A character PyYAML's reader refuses (a control character), at its line and column."""
    pos = e.position if isinstance(e.position, int) and 0 <= e.position <= len(text) else 0
    line = text.count("\n", 0, pos) + 1
    column = pos - (text.rfind("\n", 0, pos) + 1) + 1
    char = e.character if isinstance(e.character, int) else ord(text[pos]) if pos < len(text) \
        else 0
    return ConfigError(
        f"control character U+{char:04X} at line {line}, column {column} is not allowed in "
        "YAML; allowed: printable characters, tab and line breaks (write a control character "
        'as an escape in double quotes, such as "\\t")', source=src)


def load_yaml(path: str | os.PathLike) -> dict:
    """Read one YAML file whose top level is a mapping, strictly (see module docs).

    Raises:
        ConfigError: Missing, unreadable, too large or non-UTF-8 file, a control character,
            syntax error, duplicate key, nesting or aliases beyond the limits, or a top level
            that is not a mapping.
    """
    p = Path(path)
    src = str(p)
    if not p.is_file():
        what = "is a directory, not a file" if p.is_dir() else "not found"
        raise ConfigError(f"scenario file {what}: {src}")
    text = _read_text(p, src)
    try:
        loader = StrictLoader(text)
    except yaml.reader.ReaderError as e:  # the reader checks the whole text first
        raise _reader_error(e, text, src) from None
    loader.name = src
    try:
        data = loader.get_single_data()
    except yaml.reader.ReaderError as e:
        raise _reader_error(e, text, src) from None
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        problem = e.problem or e.context or "invalid YAML"
        ctx = ""
        if e.context and e.problem and e.context_mark is not None:
            ctx = f" ({e.context} at line {e.context_mark.line + 1})"
        raise ConfigError(f"YAML error at {_where(mark)}: {problem}{ctx}", source=src) from None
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


def _kind(schema: OneOf, written: object) -> object:
    """The kind of a mapping at the one-of section ``schema`` whose discriminator is
    ``written`` (``None``: absent or ``null``, the default variant)."""
    return schema.default_variant if written is None else written


def _variant(schema: OneOf, kind: object) -> Section | None:
    """The variant ``kind`` of ``schema``, ``None`` for a kind it does not have (any value a
    file can hold: a list or a mapping is no kind, not an error here)."""
    return schema.variants.get(kind) if isinstance(kind, str) else None


def _child(schema: object, kind: object, key: object) -> object:
    """The field of ``key`` inside the mapping that ``schema`` (of variant ``kind`` for a
    one-of section) describes, ``None`` where the schema does not say."""
    if isinstance(schema, OneOf):
        schema = _variant(schema, kind)
    if isinstance(schema, Section):
        return schema.fields.get(key)
    if isinstance(schema, Mapping):
        return schema.value
    return None


def _carried(base: dict, schema: OneOf, old: object, new: object) -> dict:
    """The keys of ``base`` (of kind ``old``) that a change to kind ``new`` keeps: the keys of
    ``new`` that are the same field in both kinds (one field object declared for both) or that
    ``old`` does not have (set ahead for the new kind). Nothing when the schema does not know
    a kind."""
    old_section, new_section = _variant(schema, old), _variant(schema, new)
    if old_section is None or new_section is None:
        return {}
    before, after = old_section.fields, new_section.fields
    return {k: v for k, v in base.items()
            if k in after and (k not in before or before[k] is after[k])}


def deep_merge(base: object, override: object, type_key: str = "type",
               schema: object = None) -> object:
    """``override`` merged onto ``base`` (neither is modified; see module docs for the rules).

    ``schema`` (a :mod:`vicontrol.config.engine` field, optional) says, at every depth, which
    mappings are one-of sections, the key that selects their kind (a :class:`OneOf`'s
    ``discriminator``: ``type`` or ``dist``), their default kind and the keys of each kind.
    Where it does not say (no schema, or inside a value it does not describe) a mapping's kind
    is its ``type_key`` when written, and a change of kind keeps none of the base's keys.
    """
    if not (isinstance(base, dict) and isinstance(override, dict)):
        return copy.deepcopy(override)
    if isinstance(schema, OneOf):
        d = schema.discriminator
        base_kind = _kind(schema, base.get(d))
        kind = _kind(schema, override[d]) if d in override else base_kind
    elif isinstance(schema, (Section, Mapping)):  # no kind
        d = base_kind = kind = None
    else:  # the schema does not say (no schema, or a value it does not describe)
        schema, d = None, type_key
        base_kind = base.get(d)
        kind = override.get(d, base_kind)
    if d is not None and d in override and base_kind is not None and kind != base_kind:
        # a change of kind: only the base keys that are the same setting in the new kind
        base = _carried(base, schema, base_kind, kind) if isinstance(schema, OneOf) else {}
    out = copy.deepcopy(base)
    for k, v in override.items():
        child = None if schema is None else _child(schema, kind, k)
        out[k] = deep_merge(base[k], v, type_key, child) if k in base else copy.deepcopy(v)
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
             path_keys: frozenset[str], schema: object = None) -> dict:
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
        merged = deep_merge(merged, _resolve(bp, (*chain, real), files, path_keys, schema),
                            schema=schema)
    files.append(str(real))
    return deep_merge(merged, doc, schema=schema)


def load_document(path: str | os.PathLike, path_keys: Iterable[str] = ("urdf",),
                  schema: object = None) -> tuple[dict, list[str]]:
    """Load a scenario file and the files it ``extends`` (see module docs; ``schema`` as in
    :func:`deep_merge`).

    Returns:
        The merged document (without ``extends``) and the absolute paths of the files read, in
        merge order: bases before the file that extends them, the top file last.

    Raises:
        ConfigError: Any :func:`load_yaml` error, a missing base, a bad ``extends`` value, or a
            cycle (the message lists the chain of files).
    """
    files: list[str] = []
    return _resolve(Path(path), (), files, frozenset(path_keys), schema), files
