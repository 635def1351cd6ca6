"""A small declarative schema engine for scenario files.

A schema is a tree of :class:`Field` objects. Leaves check one value (:class:`Float`, :class:`Int`,
:class:`Bool`, :class:`Str`, :class:`Vector`, :class:`Matrix`, :class:`AnyValue`); containers hold
other fields (:class:`Section` with fixed keys, :class:`Mapping` with free keys, :class:`ListOf`,
:class:`OneOf` with a ``type:`` key choosing one of several sections).

Every field has ``doc``, ``unit`` and ``default`` (:data:`MISSING` means required; ``None`` means
optional with no value and implies ``nullable=True``). :func:`validate` checks a whole document and
returns plain Python values (floats, ints, lists, dicts) with the defaults filled in; the first
problem raises a :class:`~vicontrol.exceptions.ConfigError` whose ``key_path`` is dotted with list
indices in brackets (``controller.k_s[1]``) and whose message says what was found and what is
allowed. :func:`vicontrol.config.docs.schema_markdown` renders a schema as Markdown tables.

Null handling inside a :class:`Section`: a key whose value is ``null`` is treated as absent when
the field has a default and is not nullable, so a file that ``extends`` another can reset a value
to its default by writing ``key: null``. A section (or a one-of) given as ``null`` is read as
``{}``.

The leaf fields live in :mod:`vicontrol.config.fields`, the text of values and ranges in
:mod:`vicontrol.config.text`; this module holds the containers and :func:`validate` and
re-exports both, so ``from vicontrol.config.engine import Float, show`` keeps working.
"""

from __future__ import annotations

import copy
from collections.abc import Callable

from vicontrol.config.fields import (
    MISSING,
    AnyValue,
    Bool,
    Field,
    Float,
    Int,
    Matrix,
    Str,
    Vector,
)
from vicontrol.config.text import BOOL_HINT, describe, join_key, show
from vicontrol.exceptions import ConfigError, suggest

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
    "join_key",
    "show",
    "validate",
]


def _mapping_or_empty(value: object, expected: str, path: str, source: str | None) -> dict:
    """``value`` if it is a mapping, ``{}`` if it is ``null``.

    Raises:
        ConfigError: ``expected <expected>, got <type> <value>`` for anything else.
    """
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ConfigError(f"expected {expected}, got {describe(value)}", path, source)
    return value


def _checked_fields(fields: dict[str, Field]) -> dict[str, Field]:
    """A copy of the fields of a :class:`Section`, each key a string and each default valid.

    Raises:
        TypeError: A key is not a string, a value not a Field, or a default fails its field
            (a mistake in the schema, not in a scenario file).
    """
    for name, f in fields.items():
        if not isinstance(name, str) or not isinstance(f, Field):
            raise TypeError(f"Section fields must map str to Field, got {name!r}: {f!r}")
        if f.default is not MISSING and f.default is not None:
            try:
                f.validate(copy.deepcopy(f.default), name, "<schema default>")
            except ConfigError as e:
                raise TypeError(f"invalid default for {name!r}: {e}") from None
    return dict(fields)


def _checked_variants(variants: dict[str, Section], discriminator: str,
                      default_variant: str | None) -> dict[str, Section]:
    """A copy of the variants of a :class:`OneOf`, each a Section without the discriminator key.

    Raises:
        TypeError: A variant is not a Section or declares the discriminator, or
            ``default_variant`` is not a variant (mistakes in the schema).
    """
    for name, sec in variants.items():
        if not isinstance(sec, Section):
            raise TypeError(f"variant {name!r} must be a Section, got {sec!r}")
        if discriminator in sec.fields:
            raise TypeError(f"variant {name!r} must not declare the key {discriminator!r}")
    if default_variant is not None and default_variant not in variants:
        raise TypeError(f"default_variant {default_variant!r} is not a variant")
    return dict(variants)


class Section(Field):
    """A mapping with fixed keys.

    Args:
        fields: Key -> field, in the order shown in the docs and in "allowed keys".
        doc: Description of the section.
        allow_extra: Keep unknown keys (deep-copied) instead of rejecting them.

    A section given as ``null`` is read as ``{}``; give ``default={}`` to make a whole section
    optional (its own defaults are then filled in).
    """

    def __init__(self, fields: dict[str, Field], doc: str = "", *, allow_extra: bool = False,
                 **kw):
        self.fields = _checked_fields(fields)
        self.allow_extra = allow_extra
        super().__init__(doc, **kw)

    def _type_name(self) -> str:
        return "section"

    def _validate(self, value, path, source):
        return self._validate_mapping(value, path, source)

    def _validate_mapping(self, value, path, source, reserved: tuple[str, ...] = (),
                          context: str = "", elsewhere: Callable[[str], str] | None = None):
        value = _mapping_or_empty(value, "a mapping (key: value lines)", path, source)
        for k in value:
            if not isinstance(k, str):
                hint = f" {BOOL_HINT}; quote the key" if isinstance(k, bool) else ""
                raise ConfigError(f"key {show(k)} is not a string{hint}", path, source)
            if k not in self.fields and not self.allow_extra:
                keys = [*reserved, *self.fields]
                raise ConfigError(
                    f"unknown key {k!r}{suggest(k, keys)}; allowed keys{context}: "
                    f"{', '.join(keys) or '(none)'}" + (elsewhere(k) if elsewhere else ""),
                    join_key(path, k), source)
        out = {}
        for name, f in self.fields.items():
            v = value.get(name, MISSING)
            if v is None and not f.nullable and not f.required:
                v = MISSING  # null means "use the default"
            if v is not MISSING:
                out[name] = f.validate(v, join_key(path, name), source)
            elif f.required:
                doc = f" ({f.doc})" if f.doc else ""
                raise ConfigError(f"missing required key {name!r}{doc}", path, source)
            else:
                out[name] = f.default_value(join_key(path, name), source)
        for k in value:
            if k not in self.fields:
                out[k] = copy.deepcopy(value[k])
        return out


class Mapping(Field):
    """A mapping with free string keys, each value checked by ``value`` (``null`` reads as ``{}``).

    Args:
        value: Field of every value.
        key_doc: What a key names (``"link name"``), for the docs.
    """

    def __init__(self, value: Field, doc: str = "", *, key_doc: str = "name", **kw):
        self.value = value
        self.key_doc = key_doc
        super().__init__(doc, **kw)

    def _type_name(self) -> str:
        return f"mapping of {self.key_doc} to {self.value.type_name()}"

    def allowed(self) -> str:
        return self.value.allowed()

    def _validate(self, value, path, source):
        value = _mapping_or_empty(
            value, f"a mapping of {self.key_doc} to {self.value.type_name()}", path, source)
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise ConfigError(f"{self.key_doc} {show(k)} is not a string", path, source)
            out[k] = self.value.validate(v, join_key(path, k), source)
        return out


class ListOf(Field):
    """A list whose items are all checked by ``item``."""

    def __init__(self, item: Field, doc: str = "", *, min_length: int = 0,
                 max_length: int | None = None, **kw):
        self.item = item
        self.min_length, self.max_length = min_length, max_length
        super().__init__(doc, **kw)

    def _type_name(self) -> str:
        return f"list of {self.item.type_name()}"

    def allowed(self) -> str:
        parts = []
        if self.min_length:
            parts.append(f"at least {self.min_length} items")
        if self.max_length is not None:
            parts.append(f"at most {self.max_length} items")
        if self.item.allowed():
            parts.append(f"each {self.item.allowed()}")
        return "; ".join(parts)

    def _validate(self, value, path, source):
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"expected a list, got {describe(value)}", path, source)
        if len(value) < self.min_length:
            raise ConfigError(f"expected at least {self.min_length} items, got {len(value)}",
                              path, source)
        if self.max_length is not None and len(value) > self.max_length:
            raise ConfigError(f"expected at most {self.max_length} items, got {len(value)}",
                              path, source)
        return [self.item.validate(v, f"{path}[{i}]", source) for i, v in enumerate(value)]


class OneOf(Field):
    """A mapping whose ``discriminator`` key (``type:``) selects one of several sections.

    The variant sections do not declare the discriminator; it is kept as the first key of the
    returned dict. Without the key, ``default_variant`` is used (or an error is raised).
    """

    def __init__(self, variants: dict[str, Section], doc: str = "", *,
                 discriminator: str = "type", default_variant: str | None = None, **kw):
        self.discriminator = discriminator
        self.default_variant = default_variant
        self.variants = _checked_variants(variants, discriminator, default_variant)
        super().__init__(doc, **kw)

    def _type_name(self) -> str:
        return f"section chosen by {self.discriminator}"

    def allowed(self) -> str:
        return f"{self.discriminator}: " + ", ".join(repr(v) for v in self.variants)

    def _validate(self, value, path, source):
        d = self.discriminator
        value = _mapping_or_empty(value, f"a mapping with a {d!r} key", path, source)
        kind = value.get(d)
        choices = ", ".join(repr(v) for v in self.variants)
        if kind is None:
            if self.default_variant is None:
                raise ConfigError(f"missing required key {d!r}; allowed: {choices}", path, source)
            kind = self.default_variant
        if not isinstance(kind, str):
            raise ConfigError(f"expected a string, got {describe(kind)}; allowed: {choices}",
                              join_key(path, d), source)
        if kind not in self.variants:
            raise ConfigError(f"unknown {d} {kind!r}{suggest(kind, self.variants)}; "
                              f"allowed: {choices}", join_key(path, d), source)

        def elsewhere(k: str) -> str:
            owners = [repr(n) for n, s in self.variants.items() if k in s.fields]
            return f"; {k!r} is a key of {d} {', '.join(owners)}" if owners else ""

        body = {k: v for k, v in value.items() if k != d}
        out = self.variants[kind]._validate_mapping(body, path, source, reserved=(d,),
                                                    context=f" for {d} {kind!r}",
                                                    elsewhere=elsewhere)
        return {d: kind, **out}


def validate(data: object, schema: Field, source: str | None = None) -> object:
    """Check a whole document against ``schema``; return it with defaults filled in.

    Raises:
        ConfigError: On the first problem, with ``key_path`` and ``source`` set.
    """
    return schema.validate(data, "", None if source is None else str(source))

