"""The fields of a schema: the :class:`Field` base and the fields that check one value.

:class:`Float`, :class:`Int`, :class:`Bool` and :class:`Str` check a scalar, :class:`Vector` a
list of numbers, :class:`Matrix` a list of rows, :class:`AnyValue` takes anything. Every field
has ``doc``, ``unit`` and ``default`` (:data:`MISSING` means required). The fields that hold
other fields (sections, variants, mappings, lists) and :func:`validate` are in
:mod:`vicontrol.config.engine`, which re-exports everything here.
"""

from __future__ import annotations

import copy
import math
import numbers
import re
from collections.abc import Iterable

import numpy as np

from vicontrol.config.text import BOOL_HINT, describe, range_text, show
from vicontrol.exceptions import ConfigError, suggest

__all__ = [
    "MISSING",
    "AnyValue",
    "Bool",
    "Field",
    "Float",
    "Int",
    "Matrix",
    "Str",
    "Vector",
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

# Strings Python reads as a float but YAML 1.1 (PyYAML) keeps as text: an exponent without a
# decimal point in the mantissa or without a sign ("1e3", "1.0e3", "1e-4").
_YAML11_EXP = re.compile(r"^([-+]?(?:\d[\d_]*\.?[\d_]*|\.\d[\d_]*))[eE]([-+]?\d+)$")


def _in_range(x, lo, hi, lo_inc: bool, hi_inc: bool) -> bool:
    """Whether ``x`` is within the bounds (``None`` is no bound; ``*_inc``: bound allowed)."""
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
        return range_text(self.min, self.max, self.min_inclusive, self.max_inclusive)

    def _validate(self, value, path, source):
        if isinstance(value, (bool, np.bool_)):
            raise ConfigError(f"expected a number, got the boolean {show(value)} {BOOL_HINT}",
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
            raise ConfigError(f"expected a number, got {describe(value)}{hint}", path, source)
        if not isinstance(value, numbers.Real):
            raise ConfigError(f"expected a number, got {describe(value)}", path, source)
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
            raise ConfigError(f"expected an integer, got the boolean {show(value)} {BOOL_HINT}",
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
        raise ConfigError(f"expected an integer, got {describe(value)}{hint}", path, source)


class Bool(Field):
    """``true`` or ``false`` (YAML 1.1 also reads yes/no/on/off as booleans)."""

    def _type_name(self) -> str:
        return "boolean"

    def allowed(self) -> str:
        return "true, false"

    def _validate(self, value, path, source):
        if not isinstance(value, (bool, np.bool_)):
            raise ConfigError(f"expected true or false, got {describe(value)}", path, source)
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
            hint = f" {BOOL_HINT}; quote it" if isinstance(value, (bool, np.bool_)) else ""
            raise ConfigError(f"expected a string, got {describe(value)}{hint}", path, source)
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
            raise ConfigError(f"expected a list of {n}numbers, got {describe(value)}",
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
            raise ConfigError(f"expected a matrix (a list of rows), got {describe(value)}",
                              path, source)
        if self.diagonal_ok and not any(isinstance(r, (list, tuple)) for r in value):
            diag = Vector(length=self.shape[0] if self.shape else None).validate(
                value, path, source)
            rows = [[d if i == j else 0.0 for j in range(len(diag))] for i, d in enumerate(diag)]
        else:
            rows = []
            for i, r in enumerate(value):
                if not isinstance(r, (list, tuple)):
                    raise ConfigError(f"expected a row (a list of numbers), got {describe(r)}",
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
