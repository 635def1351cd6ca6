"""How values, types and ranges are written in the messages and docs of the schema engine.

:func:`show` writes a value as YAML-like text (``true``, ``null``, ``nan``, ``'abc'``,
``[1.0, 2.0]``); :func:`describe` adds its type (``"string 'abc'"``); :func:`range_text` writes
the bounds of a number (``"0 < x <= 1"``); :func:`join_key` builds the dotted key path of a
message (``controller.k_s``). :data:`BOOL_HINT` is the note added where YAML read a boolean.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = ["BOOL_HINT", "describe", "join_key", "number_text", "range_text", "show", "type_text"]

#: Note added to a message where a boolean was found (YAML 1.1 reads yes/no/on/off as booleans).
BOOL_HINT = "(YAML reads yes/no/on/off as booleans)"


def join_key(path: str, key: object) -> str:
    """Dotted key path of ``key`` under ``path`` (``join_key("robot", "urdf") == "robot.urdf"``).

    A key with a control character is escaped so that a message stays on one line.
    """
    key = str(key)
    if not key.isprintable():  # a control character would break the one-line message
        key = repr(key)[1:-1]
    return f"{path}.{key}" if path else key


def number_text(x: float) -> str:
    """Short text of a bound: ``0`` for 0.0, ``0.5``, ``1e-06``."""
    if isinstance(x, numbers.Integral):
        return str(int(x))
    if math.isfinite(x) and float(x).is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(float(x))


def show(value: object, limit: int = 60) -> str:
    """Value as YAML-like text (``true``, ``null``, ``nan``, ``'abc'``, ``[1.0, 2.0]``).

    Args:
        value: Any value read from YAML or built in code (numpy arrays are shown as lists).
        limit: Longest text [characters]; a longer one is cut and ends in ``" ..."``.
    """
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


def type_text(value: object) -> str:
    """YAML type of ``value`` as named in messages (``"null"``, ``"boolean"``, ``"list"``, ...)."""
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


def describe(value: object) -> str:
    """Type and value, as a message says what it found: ``"string 'abc'"``, ``"list [1, 2]"``,
    ``"null"``."""
    return "null" if value is None else f"{type_text(value)} {show(value)}"


def range_text(lo: float | None, hi: float | None, lo_inc: bool, hi_inc: bool) -> str:
    """Bounds as shown in messages and docs (``"0 < x <= 1"``, ``"x >= 0"``), or ``""``.

    Args:
        lo, hi: Lower and upper bound, ``None`` where there is none.
        lo_inc, hi_inc: Whether the bound itself is allowed.
    """
    if lo is not None and hi is not None:
        return (f"{number_text(lo)} {'<=' if lo_inc else '<'} x {'<=' if hi_inc else '<'} "
                f"{number_text(hi)}")
    if lo is not None:
        return f"x {'>=' if lo_inc else '>'} {number_text(lo)}"
    if hi is not None:
        return f"x {'<=' if hi_inc else '<'} {number_text(hi)}"
    return ""
