"""Defaults read from the classes themselves, so a schema never writes a default twice."""

from __future__ import annotations

import inspect


def constructor_defaults(cls) -> dict[str, object]:
    """The keyword defaults of ``cls.__init__`` (or of a function or classmethod)."""
    fn = cls.__init__ if isinstance(cls, type) else getattr(cls, "__func__", cls)
    return {name: p.default for name, p in inspect.signature(fn).parameters.items()
            if p.default is not inspect.Parameter.empty}


def constructor_default(cls, name: str):
    """The default of one keyword of ``cls.__init__``."""
    return constructor_defaults(cls)[name]
