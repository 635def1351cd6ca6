"""Dotted-key overrides of a scenario document (``controller.k_s=40``), one home for the sweep
and :meth:`vicontrol.Scenario.with_overrides`."""

from __future__ import annotations

import re

from vicontrol.config.loader import deep_merge
from vicontrol.exceptions import ConfigError

_KEY = re.compile(r"[A-Za-z_][\w-]*(\.[\w-]+)*")


def check_key(key: object, where: str = "grid") -> str:
    """``key`` if it is a dotted scenario key path (``generator.alpha``).

    Raises:
        ConfigError: Another string or not a string, at ``where``.
    """
    if not isinstance(key, str) or not _KEY.fullmatch(key):
        raise ConfigError(f"bad key path {key!r}: expected a dotted scenario key such as "
                          "generator.alpha", where)
    return key


def nest(key: str, value) -> dict:
    """``{"a": {"b": value}}`` for the key ``a.b``."""
    out = value
    for part in reversed(key.split(".")):
        out = {part: out}
    return out


def apply_overrides(doc: dict, overrides: dict, schema: object = None) -> dict:
    """``doc`` with each dotted key of ``overrides`` set (deep-merged, ``doc`` is not changed;
    ``schema`` gives the default ``type:`` of sections, see
    :func:`~vicontrol.config.loader.deep_merge`)."""
    for key, value in overrides.items():
        doc = deep_merge(doc, nest(key, value), schema=schema)
    return doc
