"""Scenario configuration: a declarative schema engine and a strict YAML loader.

See :mod:`vicontrol.config.schema` for the field types and :mod:`vicontrol.config.loader` for
duplicate-key detection and ``extends:`` resolution.
"""

from vicontrol.config.loader import deep_merge, load_document, load_yaml
from vicontrol.config.schema import (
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
    schema_markdown,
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
    "deep_merge",
    "load_document",
    "load_yaml",
    "schema_markdown",
    "show",
    "validate",
]
