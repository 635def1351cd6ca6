"""Sweep parameters: grid axes from ``KEY=V1,V2,...``, Monte Carlo draws, dotted overrides."""

from __future__ import annotations

import json
import zlib
from collections.abc import Iterable

import numpy as np
import yaml

from vicontrol.config.engine import show
from vicontrol.config.overrides import apply_overrides
from vicontrol.config.overrides import check_key as _check_key
from vicontrol.config.scenario import DISTRIBUTION
from vicontrol.exceptions import ConfigError

__all__ = ["apply_overrides", "draw_monte_carlo", "parse_grid"]

def _split_values(text: str) -> list[str]:
    """Split on commas outside brackets and quotes (``[1,0,0],[1.01,0,0]`` is two values)."""
    items, depth, quote, cur = [], 0, "", []
    for ch in text:
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            items.append("".join(cur))
            cur = []
            continue
        cur.append(ch)
    items.append("".join(cur))
    return [s.strip() for s in items]


def parse_grid(specs: str | Iterable[str] | dict | None) -> dict[str, list]:
    """Grid axes from ``KEY=V1,V2,...`` strings (or a mapping key -> list of values).

    Values are read as YAML scalars (``0.02`` is a number, ``[1, 0, 0]`` a list, ``pbavitg`` a
    string). A key given twice is an error.

    Raises:
        ConfigError: A spec without ``=``, an empty value, a bad key or a repeated key.
    """
    if specs is None:
        return {}
    if isinstance(specs, dict):
        out = {}
        for k, vals in specs.items():
            _check_key(k)
            vals = list(vals) if isinstance(vals, (list, tuple)) else [vals]
            if not vals:
                raise ConfigError("no values", f"grid {k}")
            out[k] = vals
        return out
    if isinstance(specs, str):
        specs = [specs]
    out: dict[str, list] = {}
    for spec in specs:
        key, eq, text = str(spec).partition("=")
        key = key.strip()
        if not eq:
            raise ConfigError(f"got {spec!r}: expected KEY=V1,V2,... (for example "
                              "generator.alpha=0.0005,0.0009)", "grid")
        _check_key(key)
        if key in out:
            raise ConfigError(f"key {key!r} given twice; give all its values in one --grid",
                              "grid")
        vals = []
        for item in _split_values(text):
            if not item:
                raise ConfigError(f"empty value in {spec!r}", key)
            try:
                vals.append(yaml.safe_load(item))
            except yaml.YAMLError as e:
                raise ConfigError(f"value {item!r} is not valid YAML: {e}", key) from None
        out[key] = vals
    return out


def _rng(seed: int, index: int, key: str) -> np.random.Generator:
    return np.random.default_rng([seed, index, zlib.crc32(key.encode("utf-8"))])


def _plain(x):
    """numpy value -> float / int / list (JSON- and YAML-friendly)."""
    a = np.asarray(x)
    return a.item() if a.ndim == 0 else a.tolist()


def _draw(key: str, dist: dict, rng: np.random.Generator, source: str | None):
    path = f"sweep.monte_carlo.{key}"
    kind = dist["dist"]
    if kind == "choice":
        vals = dist["values"]
        return json.loads(json.dumps(vals[int(rng.integers(len(vals)))]))
    if kind == "integers":
        if dist["high"] <= dist["low"]:
            raise ConfigError(f"high = {dist['high']} must be > low = {dist['low']} (the draw "
                              "is low <= x < high)", f"{path}.high", source)
        return int(rng.integers(dist["low"], dist["high"]))
    a_name, b_name = {"uniform": ("low", "high"), "normal": ("mean", "std"),
                      "lognormal": ("mean", "sigma")}[kind]
    a, b = np.asarray(dist[a_name], float), np.asarray(dist[b_name], float)
    try:
        shape = np.broadcast_shapes(a.shape, b.shape)
    except ValueError:
        raise ConfigError(f"{a_name} has {a.size} values and {b_name} {b.size}: give one "
                          "number or the same number of values", path, source) from None
    if kind == "uniform":
        if np.any(b < a):
            raise ConfigError(f"high {show(dist['high'])} is below low {show(dist['low'])}",
                              f"{path}.high", source)
        x = rng.uniform(a, b, size=shape)
    elif kind == "normal":
        x = rng.normal(a, b, size=shape)
    else:
        x = rng.lognormal(a, b, size=shape)
    return _plain(x)


def draw_monte_carlo(distributions: dict, n: int, seed: int = 0,
                     source: str | None = None) -> list[dict]:
    """The overrides of ``n`` Monte Carlo samples (one dict key path -> value per sample).

    ``distributions`` maps dotted key paths to distribution sections (validated here against the
    schema of ``sweep.monte_carlo``). Sample ``i`` is the same whatever ``n`` is.
    """
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise ConfigError(f"got {n!r}: expected a whole number of samples >= 1", "monte_carlo")
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ConfigError(f"got {seed!r}: expected a whole number >= 0", "seed")
    if not distributions:
        raise ConfigError("no distributions: add a sweep: {monte_carlo: {KEY: {dist: ...}}} "
                          "section to the scenario (see docs/sweeps.md)", "sweep.monte_carlo",
                          source)
    dists = {}
    for key, d in distributions.items():
        _check_key(key, "sweep.monte_carlo")
        dists[key] = DISTRIBUTION.validate(d, f"sweep.monte_carlo.{key}", source)
    return [{k: _draw(k, d, _rng(seed, i, k), source) for k, d in dists.items()}
            for i in range(n)]


