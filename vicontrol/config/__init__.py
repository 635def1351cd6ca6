"""Scenario configuration: a declarative schema engine and a strict YAML loader.

See :mod:`vicontrol.config.engine` for the field types (leaf fields in
:mod:`vicontrol.config.fields`, message text in :mod:`vicontrol.config.text`),
:mod:`vicontrol.config.docs` for the Markdown reference and :mod:`vicontrol.config.loader` for
duplicate-key detection and ``extends:`` resolution.
"""

from vicontrol.config.engine import (
    MISSING,
    AnyValue,
    Bool,
    Field,
    Float,
    Int,
    ListOf,
    Mapping,
    Matrix,
    OneOf,
    Section,
    Str,
    Vector,
    show,
    validate,
)
from vicontrol.config.loader import deep_merge, load_document, load_yaml

__all__ = [
    "MISSING",
    "AnyValue",
    "Bool",
    "Field",
    "Float",
    "Int",
    "ListOf",
    "Mapping",
    "Matrix",
    "OneOf",
    "Section",
    "Str",
    "Vector",
    "deep_merge",
    "load_document",
    "load_yaml",
    "schema_markdown",
    "show",
    "validate",
]


def __getattr__(name: str):
    # schema_markdown is looked up on first use: importing vicontrol.config.docs with the package
    # would put it in sys.modules before ``python -m vicontrol.config.docs`` runs it (a warning)
    if name == "schema_markdown":
        from vicontrol.config.docs import schema_markdown

        return schema_markdown
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
