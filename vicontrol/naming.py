"""File and folder names made from free text (scenario names, sweep samples, metric keys)."""

from __future__ import annotations

import re

__all__ = ["slug"]


def slug(text: str, limit: int = 80, default: str = "run", keep: str = "._-") -> str:
    """``text`` as a file name: every run of other characters than letters, digits and
    ``keep`` becomes one ``_``; no ``_`` at either end; at most ``limit`` characters;
    ``default`` when nothing is left.

    >>> slug("Example 2: FBAVIC")
    'Example_2_FBAVIC'
    """
    return re.sub(f"[^A-Za-z0-9{re.escape(keep)}]+", "_", text).strip("_")[:limit] or default
