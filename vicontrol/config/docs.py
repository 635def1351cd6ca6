"""Generate ``docs/config.md`` from the scenario schema: ``python -m vicontrol.config.docs``."""

from __future__ import annotations

import sys
from pathlib import Path

from vicontrol.config.scenario import SCENARIO
from vicontrol.config.schema import schema_markdown

INTRO = """\
This page is generated from the schema (`vicontrol/config/scenario.py`) by
`vicontrol config-docs -o docs/config.md`; a test fails when it is out of date.

A scenario is one YAML file. Rules that hold for every key:

- Unknown keys, wrong types, values out of range and missing required keys are errors that name
  the file, the key path, the value found and what is allowed (`vicontrol validate` checks a
  file without running it). Duplicate keys are errors (PyYAML would keep the last one).
- Write numbers with an exponent as `1.0e+3` or `1000.0`: YAML 1.1 reads `1e3` as a string.
  `yes`, `no`, `on`, `off` are booleans.
- `extends: base.yaml` (or a list) merges the named files first, then this one: mappings merge
  key by key, lists and numbers are replaced, and a mapping whose `type:` differs from the base's
  replaces it whole. A key set to `null` takes its default.
- Relative `robot.urdf` paths are relative to the file that sets them; a value without a slash
  or an extension is an example-robot-data name.
- Units are SI: m, rad, N, N m, s.

"""


def config_markdown() -> str:
    """The whole reference page."""
    body = schema_markdown(SCENARIO, "Scenario file reference")
    first, _, rest = body.partition("\n")
    return first + "\n\n" + INTRO + rest.lstrip("\n")


def main() -> int:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/config.md")
    out.write_text(config_markdown(), encoding="utf-8")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
