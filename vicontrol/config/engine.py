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
"""

from __future__ import annotations

import copy
import math
import numbers
import re
from collections.abc import Callable, Iterable

import numpy as np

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


class _Missing:
    """Type of :data:`MISSING`; a single falsy instance that survives copying."""

    def __repr__(self) -> str:
        return "MISSING"

    def __bool__(self) -> bool:
        return False

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return self


MISSING = _Missing()
"""Default of a required field."""

_BOOL_HINT = "(YAML reads yes/no/on/off as booleans)"
# Strings Python reads as a float but YAML 1.1 (PyYAML) keeps as text: an exponent without a
# decimal point in the mantissa or without a sign ("1e3", "1.0e3", "1e-4").
_YAML11_EXP = re.compile(r"^([-+]?(?:\d[\d_]*\.?[\d_]*|\.\d[\d_]*))[eE]([-+]?\d+)$")


def join_key(path: str, key: object) -> str:
    """Dotted key path of ``key`` under ``path`` (``join_key("robot", "urdf") == "robot.urdf"``).

    A key with a control character is escaped so that a message stays on one line.
    """
    key = str(key)
    if not key.isprintable():  # a control character would break the one-line message
        key = repr(key)[1:-1]
    return f"{path}.{key}" if path else key


def _num(x: float) -> str:
    """Short text of a bound: ``0`` for 0.0, ``0.5``, ``1e-06``."""
    if isinstance(x, numbers.Integral):
        return str(int(x))
    if math.isfinite(x) and float(x).is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(float(x))


def show(value: object, limit: int = 60) -> str:
    """Value as YAML-like text (``true``, ``null``, ``nan``, ``'abc'``, ``[1.0, 2.0]``)."""
    if value is None:
        return "null"
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, numbers.Real):
        if isinstance(value, numbers.Integral):
            return str(int(value))
        v = float(value)
        if math.isnan(v):
            return "nan"
        return ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        text = "[" + ", ".join(show(v, limit) for v in value) + "]"
    elif isinstance(value, dict):
        text = "{" + ", ".join(f"{show(k, limit)}: {show(v, limit)}"
                               for k, v in value.items()) + "}"
    else:
        text = repr(value)
    if len(text) > limit:
        text = text[: limit - 5] + " ..." + (text[-1] if text[0] in "[{" else "")
    return text


def _type_of(value: object) -> str:
    if value is None:
        return "null"
    if isinstance(value, (bool, np.bool_)):
        return "boolean"
    if isinstance(value, numbers.Integral):
        return "integer"
    if isinstance(value, numbers.Real):
        return "number"
    if isinstance(value, str):
        return "string"
    if isinstance(value, (list, tuple, np.ndarray)):
        return "list"
    if isinstance(value, dict):
        return "mapping"
    return type(value).__name__


def _describe(value: object) -> str:
    """``"string 'abc'"``, ``"list [1, 2]"``, ``"null"``."""
    return "null" if value is None else f"{_type_of(value)} {show(value)}"


def _range_text(lo, hi, lo_inc: bool, hi_inc: bool) -> str:
    if lo is not None and hi is not None:
        return f"{_num(lo)} {'<=' if lo_inc else '<'} x {'<=' if hi_inc else '<'} {_num(hi)}"
    if lo is not None:
        return f"x {'>=' if lo_inc else '>'} {_num(lo)}"
    if hi is not None:
        return f"x {'<=' if hi_inc else '<'} {_num(hi)}"
    return ""


def _in_range(x, lo, hi, lo_inc: bool, hi_inc: bool) -> bool:
    if lo is not None and (x < lo if lo_inc else x <= lo):
        return False
    return not (hi is not None and (x > hi if hi_inc else x >= hi))


class Field:
    """Base of all fields.

    Args:
        doc: One-line description (used in error messages and the Markdown docs).
        unit: Physical unit shown in the docs (``"N/m"``), or ``""``.
        default: :data:`MISSING` (required), ``None`` (optional, no value) or a default value,
            which is deep-copied and validated through the field when used.
        nullable: Accept ``null`` and return ``None``.
    """

    def __init__(self, doc: str = "", *, unit: str = "", default: object = MISSING,
                 nullable: bool = False):
        self.doc = doc
        self.unit = unit
        self.default = default
        self.nullable = nullable or default is None

    @property
    def required(self) -> bool:
        return self.default is MISSING

    def validate(self, value: object, path: str = "", source: str | None = None) -> object:
        """Check ``value`` found at ``path`` and return its Python value, or raise ConfigError."""
        if value is None and self.nullable:
            return None
        return self._validate(value, path, source)

    def default_value(self, path: str = "", source: str | None = None) -> object:
        """A fresh copy of the default, validated (so nested section defaults are filled)."""
        if self.default is MISSING or self.default is None:
            return None
        return self.validate(copy.deepcopy(self.default), path, source)

    def type_name(self) -> str:
        """Type as shown in the docs (``"number"``, ``"list of 3 numbers or null"``)."""
        return self._type_name() + (" or null" if self.nullable else "")

    def allowed(self) -> str:
        """Allowed values as shown in the docs (``"0 < x <= 1"``), or ``""``."""
        return ""

    def default_text(self) -> str:
        return "required" if self.default is MISSING else show(self.default)

    def _type_name(self) -> str:
        return "value"

    def _validate(self, value, path, source):
        raise NotImplementedError


class AnyValue(Field):
    """Any YAML value, returned as a deep copy."""

    def _type_name(self) -> str:
        return "any"

    def _validate(self, value, path, source):
        return copy.deepcopy(value)


class Float(Field):
    """A finite number (an int or float, not a boolean), returned as ``float``."""

    def __init__(self, doc: str = "", *, min: float | None = None, max: float | None = None,
                 min_inclusive: bool = True, max_inclusive: bool = True, **kw):
        self.min, self.max = min, max
        self.min_inclusive, self.max_inclusive = min_inclusive, max_inclusive
        super().__init__(doc, **kw)

    def _type_name(self) -> str:
        return "number"

    def allowed(self) -> str:
        return _range_text(self.min, self.max, self.min_inclusive, self.max_inclusive)

    def _validate(self, value, path, source):
        if isinstance(value, (bool, np.bool_)):
            raise ConfigError(f"expected a number, got the boolean {show(value)} {_BOOL_HINT}",
                              path, source)
        if isinstance(value, str):
            m = _YAML11_EXP.match(value.strip())
            if m:
                mant, exp = m.groups()
                fixed = (mant if "." in mant else mant + ".0") + "e" + (
                    exp if exp[0] in "+-" else "+" + exp)
                raise ConfigError(
                    f"got the string {value!r}: YAML 1.1 reads a number with an exponent but no "
                    f"decimal point (or no sign after the e) as text; write {fixed}", path, source)
            try:
                float(value)
                hint = " (a quoted number is text; remove the quotes)"
            except ValueError:
                hint = ""
            raise ConfigError(f"expected a number, got {_describe(value)}{hint}", path, source)
        if not isinstance(value, numbers.Real):
            raise ConfigError(f"expected a number, got {_describe(value)}", path, source)
        x = float(value)
        if not math.isfinite(x):
            raise ConfigError(f"got {show(x)}: expected a finite number", path, source)
        if not _in_range(x, self.min, self.max, self.min_inclusive, self.max_inclusive):
            raise ConfigError(f"got {show(value)}, allowed: {self.allowed()}", path, source)
        return x


class Int(Float):
    """An integer (not a boolean, not a float such as ``3.0``), returned as ``int``."""

    def _type_name(self) -> str:
        return "integer"

    def _validate(self, value, path, source):
        if isinstance(value, (bool, np.bool_)):
            raise ConfigError(f"expected an integer, got the boolean {show(value)} {_BOOL_HINT}",
                              path, source)
        if isinstance(value, numbers.Integral):
            if not _in_range(value, self.min, self.max, self.min_inclusive, self.max_inclusive):
                raise ConfigError(f"got {show(value)}, allowed: {self.allowed()}", path, source)
            return int(value)
        if isinstance(value, numbers.Real):
            x = float(value)
            hint = f"; write {int(x)}" if math.isfinite(x) and x.is_integer() else ""
            raise ConfigError(f"expected an integer, got the number {show(value)}{hint}",
                              path, source)
        hint = " (a quoted number is text; remove the quotes)" if isinstance(
            value, str) and value.strip().lstrip("+-").isdigit() else ""
        raise ConfigError(f"expected an integer, got {_describe(value)}{hint}", path, source)


class Bool(Field):
    """``true`` or ``false`` (YAML 1.1 also reads yes/no/on/off as booleans)."""

    def _type_name(self) -> str:
        return "boolean"

    def allowed(self) -> str:
        return "true, false"

    def _validate(self, value, path, source):
        if not isinstance(value, (bool, np.bool_)):
            raise ConfigError(f"expected true or false, got {_describe(value)}", path, source)
        return bool(value)


class Str(Field):
    """A string, optionally one of ``choices``."""

    def __init__(self, doc: str = "", *, choices: Iterable[str] | None = None, **kw):
        self.choices = list(choices) if choices is not None else None
        super().__init__(doc, **kw)

    def _type_name(self) -> str:
        return "string"

    def allowed(self) -> str:
        return ", ".join(repr(c) for c in self.choices) if self.choices else ""

    def _validate(self, value, path, source):
        if not isinstance(value, str):
            hint = f" {_BOOL_HINT}; quote it" if isinstance(value, (bool, np.bool_)) else ""
            raise ConfigError(f"expected a string, got {_describe(value)}{hint}", path, source)
        if self.choices is not None and value not in self.choices:
            raise ConfigError(f"got {value!r}{suggest(value, self.choices)}; "
                              f"allowed: {self.allowed()}", path, source)
        return value


class Vector(Field):
    """A list of finite numbers, returned as ``list[float]``.

    Args:
        length: Required number of items, or ``None`` for any.
        min, max, min_inclusive, max_inclusive: Bounds on every item.
        scalar_ok: Also accept a single number, returned as a ``float`` (the caller broadcasts).
    """

    def __init__(self, doc: str = "", *, length: int | None = None, min: float | None = None,
                 max: float | None = None, min_inclusive: bool = True, max_inclusive: bool = True,
                 scalar_ok: bool = False, **kw):
        self.length = length
        self.scalar_ok = scalar_ok
        self.item = Float(min=min, max=max, min_inclusive=min_inclusive,
                          max_inclusive=max_inclusive)
        super().__init__(doc, **kw)

    def _type_name(self) -> str:
        n = f"{self.length} " if self.length is not None else ""
        return ("number or " if self.scalar_ok else "") + f"list of {n}numbers"

    def allowed(self) -> str:
        rng = self.item.allowed()
        return f"each {rng}" if rng else ""

    def _validate(self, value, path, source):
        if isinstance(value, np.ndarray) and value.ndim == 1:
            value = value.tolist()
        if self.scalar_ok and isinstance(value, (numbers.Real, str)):
            return self.item.validate(value, path, source)
        if not isinstance(value, (list, tuple)):
            n = f"{self.length} " if self.length is not None else ""
            raise ConfigError(f"expected a list of {n}numbers, got {_describe(value)}",
                              path, source)
        if self.length is not None and len(value) != self.length:
            raise ConfigError(f"expected {self.length} numbers, got {len(value)}: {show(value)}",
                              path, source)
        return [self.item.validate(v, f"{path}[{i}]", source) for i, v in enumerate(value)]


class Matrix(Field):
    """A matrix as a list of rows, returned as ``list[list[float]]``.

    Args:
        shape: ``(rows, cols)``, or ``None`` for any; a ``None`` entry leaves that size free.
        positive_definite: Require a symmetric positive definite matrix (implies ``symmetric``).
        symmetric: Require ``A == A.T`` (relative tolerance 1e-9).
        diagonal_ok: Also accept a flat list of numbers as the diagonal.
    """

    def __init__(self, doc: str = "", *, shape: tuple[int | None, int | None] | None = None,
                 positive_definite: bool = False, symmetric: bool = False,
                 diagonal_ok: bool = False, **kw):
        self.shape = tuple(shape) if shape is not None else None
        self.positive_definite = positive_definite
        self.symmetric = symmetric or positive_definite
        self.diagonal_ok = diagonal_ok
        self.item = Float()
        super().__init__(doc, **kw)

    def _type_name(self) -> str:
        if self.shape:
            name = f"{self.shape[0] or 'n'}x{self.shape[1] or 'm'} matrix"
        else:
            name = "matrix"
        return name + (" or list of its diagonal" if self.diagonal_ok else "")

    def allowed(self) -> str:
        if self.positive_definite:
            return "symmetric positive definite"
        return "symmetric" if self.symmetric else ""

    def _validate(self, value, path, source):
        if isinstance(value, np.ndarray):
            value = value.tolist()
        if not isinstance(value, (list, tuple)) or not value:
            raise ConfigError(f"expected a matrix (a list of rows), got {_describe(value)}",
                              path, source)
        if self.diagonal_ok and not any(isinstance(r, (list, tuple)) for r in value):
            diag = Vector(length=self.shape[0] if self.shape else None).validate(
                value, path, source)
            rows = [[d if i == j else 0.0 for j in range(len(diag))] for i, d in enumerate(diag)]
        else:
            rows = []
            for i, r in enumerate(value):
                if not isinstance(r, (list, tuple)):
                    raise ConfigError(f"expected a row (a list of numbers), got {_describe(r)}",
                                      f"{path}[{i}]", source)
                rows.append([self.item.validate(v, f"{path}[{i}][{j}]", source)
                             for j, v in enumerate(r)])
            for i, r in enumerate(rows):
                if len(r) != len(rows[0]):
                    raise ConfigError(f"rows have different lengths: row 0 has {len(rows[0])} "
                                      f"numbers, row {i} has {len(r)}", path, source)
        got = (len(rows), len(rows[0]))
        if self.shape and any(s not in (None, g) for s, g in zip(self.shape, got, strict=True)):
            want = f"{self.shape[0] or 'n'}x{self.shape[1] or 'm'}"
            raise ConfigError(f"expected a {want} matrix, got {got[0]}x{got[1]}", path, source)
        if self.symmetric:
            if got[0] != got[1]:
                raise ConfigError(f"expected a square matrix, got {got[0]}x{got[1]}", path, source)
            a = np.asarray(rows)
            err = np.abs(a - a.T)
            if err.max() > 1e-9 * max(1.0, np.abs(a).max()):
                i, j = np.unravel_index(int(np.argmax(err)), err.shape)
                raise ConfigError(f"not symmetric: [{i}][{j}] = {show(rows[i][j])} but "
                                  f"[{j}][{i}] = {show(rows[j][i])}", path, source)
            if self.positive_definite:
                low = float(np.linalg.eigvalsh(a).min())
                if low <= 0.0:
                    raise ConfigError(f"not positive definite: smallest eigenvalue {low:.6g}",
                                      path, source)
        return rows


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
        for name, f in fields.items():
            if not isinstance(name, str) or not isinstance(f, Field):
                raise TypeError(f"Section fields must map str to Field, got {name!r}: {f!r}")
            if f.default is not MISSING and f.default is not None:
                try:
                    f.validate(copy.deepcopy(f.default), name, "<schema default>")
                except ConfigError as e:
                    raise TypeError(f"invalid default for {name!r}: {e}") from None
        self.fields = dict(fields)
        self.allow_extra = allow_extra
        super().__init__(doc, **kw)

    def _type_name(self) -> str:
        return "section"

    def _validate(self, value, path, source):
        return self._validate_mapping(value, path, source)

    def _validate_mapping(self, value, path, source, reserved: tuple[str, ...] = (),
                          context: str = "", elsewhere: Callable[[str], str] | None = None):
        if value is None:
            value = {}
        if not isinstance(value, dict):
            raise ConfigError(f"expected a mapping (key: value lines), got {_describe(value)}",
                              path, source)
        for k in value:
            if not isinstance(k, str):
                hint = f" {_BOOL_HINT}; quote the key" if isinstance(k, bool) else ""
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
        if value is None:
            value = {}
        if not isinstance(value, dict):
            raise ConfigError(f"expected a mapping of {self.key_doc} to {self.value.type_name()}, "
                              f"got {_describe(value)}", path, source)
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
            raise ConfigError(f"expected a list, got {_describe(value)}", path, source)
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
        for name, sec in variants.items():
            if not isinstance(sec, Section):
                raise TypeError(f"variant {name!r} must be a Section, got {sec!r}")
            if discriminator in sec.fields:
                raise TypeError(f"variant {name!r} must not declare the key {discriminator!r}")
        if default_variant is not None and default_variant not in variants:
            raise TypeError(f"default_variant {default_variant!r} is not a variant")
        self.variants = dict(variants)
        self.discriminator = discriminator
        self.default_variant = default_variant
        super().__init__(doc, **kw)

    def _type_name(self) -> str:
        return f"section chosen by {self.discriminator}"

    def allowed(self) -> str:
        return f"{self.discriminator}: " + ", ".join(repr(v) for v in self.variants)

    def _validate(self, value, path, source):
        d = self.discriminator
        if value is None:
            value = {}
        if not isinstance(value, dict):
            raise ConfigError(f"expected a mapping with a {d!r} key, got {_describe(value)}",
                              path, source)
        kind = value.get(d)
        choices = ", ".join(repr(v) for v in self.variants)
        if kind is None:
            if self.default_variant is None:
                raise ConfigError(f"missing required key {d!r}; allowed: {choices}", path, source)
            kind = self.default_variant
        if not isinstance(kind, str):
            raise ConfigError(f"expected a string, got {_describe(kind)}; allowed: {choices}",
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

