"""Markdown docs of a schema, and ``docs/config.md``: ``python -m vicontrol.config.docs``.

:func:`schema_markdown` renders any schema of :mod:`vicontrol.config.engine` as Markdown tables;
:func:`config_markdown` is the scenario reference page built from
:data:`vicontrol.config.scenario.SCENARIO`, which :func:`main` writes to ``docs/config.md``.
"""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

from vicontrol.config.engine import Field, ListOf, Mapping, OneOf, Section, join_key

__all__ = ["INTRO", "config_markdown", "main", "schema_markdown", "shared_settings"]

#: Where :func:`config_markdown` writes :func:`shared_settings` into :data:`INTRO`.
SHARED = "SHARED_SETTINGS"

INTRO = """\
This page is generated from the schema (`vicontrol/config/sections.py`) by
`vicontrol config-docs -o docs/config.md`; a test fails when it is out of date.

A scenario is one YAML file. Rules that hold for every key:

- Unknown keys, wrong types, values out of range and missing required keys are errors that name
  the file, the key path, the value found and what is allowed (`vicontrol validate` checks a
  file without running it). Duplicate keys are errors (PyYAML would keep the last one).
- Write numbers with an exponent as `1.0e+3` or `1000.0`: YAML 1.1 reads `1e3` as a string.
  `yes`, `no`, `on`, `off` are booleans.
- `extends: base.yaml` (or a list) merges the named files first, then this one: mappings merge
  key by key, lists and numbers are replaced. A section whose kind differs from the base's (its
  `type:`, or `dist:` for a distribution of `sweep.monte_carlo`; when not written, the default
  kind shown below, such as `plane` for `environment.surface`) starts again from this file's
  keys, whether the base writes its kind or not: of the base's keys it keeps only the settings
  the new kind shares with the old one and keys of the new kind that the old kind does not have
  (set for the new kind ahead of its type). A base
  `controller: {k_s: 500.0, null_space: {stiffness: 10.0}}`, with or without `type: fbavic`,
  gives `controller: {type: impedance}` its `null_space` and not `k_s`; a base plane's `point`
  does not reach a `sphere`; a sinusoid's `phase` does not reach a `circle`, nor a normal
  distribution's `mean` a `lognormal` (keys of the same name, not the same setting). A base
  section with no kind, written or default (`desired.motion` and the distributions have no
  default), has none to differ from: it is merged key by key. A key set to `null` takes its
  default. The settings kinds share:
SHARED_SETTINGS
- Relative `robot.urdf` paths are relative to the file that sets them; a value without a slash
  or an extension is an example-robot-data name.
- Units are SI: m, rad, N, N m, s.

"""


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _md_table(sec: Section, path: str, heading: str, lines: list[str],
              first_rows: list[list[str]] = ()) -> None:
    lines += [f"## {heading}", ""]
    if sec.doc:
        lines += [sec.doc, ""]
    lines += ["| key | type | unit | default | allowed | description |",
              "| --- | --- | --- | --- | --- | --- |"]
    rows = list(first_rows)
    for name, f in sec.fields.items():
        default = "required" if f.required else f"`{f.default_text()}`"
        rows.append([f"`{join_key(path, name)}`", f.type_name(), f.unit, default,
                     f.allowed(), f.doc])
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    lines.append("")
    for name, f in sec.fields.items():
        _md_children(f, join_key(path, name), lines)


def _md_children(f: Field, path: str, lines: list[str]) -> None:
    if isinstance(f, Section):
        _md_table(f, path, path, lines)
    elif isinstance(f, OneOf):
        d = f.discriminator
        for name, sec in f.variants.items():
            default = f"`{name!r}`" if f.default_variant == name else "required"
            row = [f"`{join_key(path, d)}`", "string", "", default, repr(name),
                   f"selects this variant ({f.doc})" if f.doc else "selects this variant"]
            _md_table(sec, path, f"{path} ({d}: {name})", lines, [row])
    elif isinstance(f, Mapping):
        _md_children(f.value, f"{path}.<{f.key_doc}>", lines)
    elif isinstance(f, ListOf):
        _md_children(f.item, f"{path}[i]", lines)


def schema_markdown(schema: Section, title: str) -> str:
    """Markdown docs of ``schema``: one table (key | type | unit | default | allowed |
    description) per section, depth first in declaration order, one per variant of a
    :class:`OneOf` (headed ``path (type: name)``). Keys are shown as full dotted paths;
    ``<name>`` stands for a free key of a :class:`Mapping`, ``[i]`` for a list item.
    The output is deterministic.
    """
    lines = [f"# {title}", ""]
    if isinstance(schema, OneOf):
        _md_children(schema, "", lines)
    else:
        _md_table(schema, "", "top level", lines)
    return "\n".join(lines).rstrip("\n") + "\n"


def config_markdown() -> str:
    """The whole reference page."""
    # imported here, not at the top: vicontrol.config.schema re-exports schema_markdown from
    # this module and scenario.py imports vicontrol.config.schema (a cycle at import time)
    from vicontrol.config.scenario import SCENARIO

    body = schema_markdown(SCENARIO, "Scenario file reference")
    first, _, rest = body.partition("\n")
    intro = INTRO.replace(SHARED, shared_settings(SCENARIO))
    return first + "\n\n" + intro + rest.lstrip("\n")


def _one_ofs(f: Field, path: str):
    """``(path, OneOf)`` of every one-of section under ``f``, depth first."""
    if isinstance(f, OneOf):
        yield path, f
        for sec in f.variants.values():
            yield from _one_ofs(sec, path)
    elif isinstance(f, Section):
        for name, child in f.fields.items():
            yield from _one_ofs(child, join_key(path, name))
    elif isinstance(f, Mapping):
        yield from _one_ofs(f.value, f"{path}.<{f.key_doc}>")
    elif isinstance(f, ListOf):
        yield from _one_ofs(f.item, f"{path}[i]")


def shared_settings(schema: Field) -> str:
    """The keys that a change of kind keeps (see :func:`vicontrol.config.loader.deep_merge`),
    as a nested Markdown list: per one-of section, the keys declared with one field for several
    of its kinds, each group followed by its kinds (``controller``: ``null_space``, ...
    (fbavic, fbic, impedance) and ``k_s``, ... (fbavic, fbic)); ``none`` when there are none."""
    items, seen = [], set()
    for path, one_of in _one_ofs(schema, ""):
        if id(one_of) in seen:
            continue
        seen.add(id(one_of))
        groups: dict[tuple[str, ...], list[str]] = {}
        done: set[tuple[str, int]] = set()  # a key per field: one field may serve two keys
        for sec in one_of.variants.values():
            for key, field in sec.fields.items():
                kinds = tuple(n for n, s in one_of.variants.items() if s.fields.get(key) is field)
                if len(kinds) > 1 and (key, id(field)) not in done:
                    done.add((key, id(field)))
                    groups.setdefault(kinds, []).append(key)
        if groups:
            text = " and ".join(f"{', '.join(f'`{k}`' for k in keys)} ({', '.join(kinds)})"
                                for kinds, keys in sorted(groups.items(),
                                                          key=lambda g: -len(g[0])))
            items.append(f"`{path}`: {text}")
    return "\n".join(textwrap.fill(item, 99, initial_indent="  - ", subsequent_indent="    ",
                                   break_long_words=False, break_on_hyphens=False)
                     for item in items or ["none"])


def main(argv=None) -> int:
    """Write :func:`config_markdown` to ``OUT`` (default ``docs/config.md``).

    Returns:
        The exit code, 0.
    """
    import argparse

    ap = argparse.ArgumentParser(prog="python -m vicontrol.config.docs",
                                 description="Write the scenario reference (Markdown).")
    ap.add_argument("out", nargs="?", default="docs/config.md", help="output file")
    out = Path(ap.parse_args(argv).out)
    out.write_text(config_markdown(), encoding="utf-8")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
