"""Old home of the schema engine, kept so that ``from vicontrol.config.engine import ...`` works.

The field types and :func:`validate` live in :mod:`vicontrol.config.engine`, the Markdown
renderer :func:`schema_markdown` in :mod:`vicontrol.config.docs`. New code imports from there.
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
