"""Old home of the schema engine, kept so that ``from vicontrol.config.schema import ...`` works.

The field types and :func:`validate` are re-exported by :mod:`vicontrol.config.engine` (the
containers live there, the leaf fields in :mod:`vicontrol.config.fields`, :func:`show` in
:mod:`vicontrol.config.text`); the Markdown renderer :func:`schema_markdown` lives in
:mod:`vicontrol.config.docs`. New code imports from :mod:`vicontrol.config.engine`.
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
    "schema_markdown",  # noqa: F822 (provided lazily by __getattr__)
    "show",
    "validate",
]


def __getattr__(name: str):
    """``schema_markdown``, taken from :mod:`vicontrol.config` on first use (see there why)."""
    import vicontrol.config

    if name == "schema_markdown":
        return vicontrol.config.schema_markdown
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
