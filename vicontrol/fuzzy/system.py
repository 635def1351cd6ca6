"""Fuzzy logic system of the paper's Eqs. (1)-(2) with a numerically safe basis.

With product inference, a singleton fuzzifier and a centre-average defuzzifier, the output of
the FLS is ``y(x) = Theta^T xi(x)`` (Eq. 2) where the fuzzy basis (Eq. 1) is

    ``xi_j(x) = prod_i mu_{i, l_i(j)}(x_i) / sum_r prod_i mu_{i, l_i(r)}(x_i)``.

Far outside the centres every membership underflows and Eq. (1) becomes ``0/0``. Here the
basis is computed in log space: ``a_j = sum_i log mu_{i, l_i(j)}(x_i)`` and
``xi = exp(a - max a) / sum exp(a - max a)`` (log-sum-exp), which equals Eq. (1) wherever that
is defined and is always finite, non-negative and sums to one (far away the rule nearest to the
input in the weighted distance takes the whole weight).

Two rule bases are offered (the paper does not say which it uses):

* ``"grid"``: every combination of one set per input, ``prod_i q_i`` rules, numbered in numpy
  C order (the last input varies fastest);
* ``"diagonal"``: rule ``l`` uses the ``l``-th set of every input, ``q`` rules (all inputs need
  the same ``q``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from vicontrol.config.engine import Float, Section, Str, Vector
from vicontrol.exceptions import ParameterError
from vicontrol.fuzzy.membership import GaussianMembership

#: Accepted values of ``rule_base``.
RULE_BASES = ("grid", "diagonal")

_SCHEMA = Section({
    "rule_base": Str("grid (all combinations) or diagonal", default="grid", choices=RULE_BASES),
    "centers": Vector("membership centres for every input; null: the paper's "
                      "-pi/6 + (l-1) pi/12, l = 1..5", default=None),
    "width": Float("membership width; null: the paper's pi/24", default=None, min=0.0,
                   min_inclusive=False),
}, "fuzzy logic system, one per task axis with inputs (X, X', Lambda e*)", default={})


class FuzzySystem:
    """A multi-input fuzzy logic system with Gaussian sets and a log-space basis.

    Args:
        memberships: One :class:`GaussianMembership` per input (``n_inputs >= 1``).
        rule_base: ``"grid"`` (all combinations) or ``"diagonal"`` (``l``-th set of each input).

    Attributes:
        memberships: The membership functions, one per input.
        rule_base: The rule base name.
        rule_indices: Integer array ``(n_inputs, n_rules)``: the set used by each rule for each
            input.

    Raises:
        ParameterError: No memberships, an entry that is not a ``GaussianMembership``, an
            unknown rule base, or a diagonal rule base with different set counts.
    """

    #: The ``fls`` section of a fuzzy controller.
    SCHEMA = _SCHEMA

    def __init__(
        self, memberships: Sequence[GaussianMembership], rule_base: str = "grid"
    ) -> None:
        if isinstance(memberships, GaussianMembership):
            memberships = [memberships]
        mfs = list(memberships)
        if not mfs:
            raise ParameterError("memberships", memberships, "at least one GaussianMembership")
        for i, mf in enumerate(mfs):
            if not isinstance(mf, GaussianMembership):
                raise ParameterError(f"memberships[{i}]", mf, "a GaussianMembership")
        if rule_base not in RULE_BASES:
            raise ParameterError("rule_base", rule_base, " or ".join(repr(r) for r in RULE_BASES))
        counts = [mf.count for mf in mfs]
        if rule_base == "grid":
            idx = np.indices(counts).reshape(len(counts), -1)
        else:
            if len(set(counts)) != 1:
                raise ParameterError(
                    "memberships", counts,
                    "the same number of membership functions for every input with "
                    "rule_base='diagonal'",
                )
            idx = np.tile(np.arange(counts[0]), (len(counts), 1))
        self.memberships = mfs
        self.rule_base = rule_base
        self.rule_indices = idx.astype(np.intp)
        self.rule_indices.setflags(write=False)

        # Flat parameters of all sets, so that all log memberships are one vectorised operation.
        offsets = np.concatenate(([0], np.cumsum(counts)[:-1]))
        self._input_of_set = np.repeat(np.arange(len(mfs)), counts)
        self._centers = np.concatenate([mf.centers for mf in mfs])
        self._inv_widths = 1.0 / np.concatenate([mf.widths for mf in mfs])
        self._flat_idx = self.rule_indices + offsets[:, None]  # (n_inputs, n_rules)
        # the grid basis is separable (see basis_batch): slices of the flat sets per input
        self._counts = counts
        self._uniform_q = len(set(counts)) == 1
        self._grid_uniform = rule_base == "grid" and self._uniform_q
        #: ``(centres, inverse widths)`` tiled to ``k`` rows, by ``k`` (see basis_batch)
        self._tiled: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._bounds = [(int(o), int(o + c)) for o, c in zip(offsets, counts, strict=True)]

    @classmethod
    def from_config(cls, cfg: dict, n_inputs: int = 3) -> FuzzySystem:
        """From a validated ``fls`` section: ``n_inputs`` inputs sharing one membership (the
        paper's Step 2 unless ``centers`` or ``width`` is given)."""
        paper = GaussianMembership.paper()
        if cfg["centers"] is None and cfg["width"] is None:
            mf = paper
        else:
            centers = paper.centers if cfg["centers"] is None else cfg["centers"]
            width = math.pi / 24 if cfg["width"] is None else cfg["width"]
            mf = GaussianMembership(centers, width)
        return cls([mf] * n_inputs, rule_base=cfg["rule_base"])

    @property
    def n_inputs(self) -> int:
        """Number of inputs."""
        return len(self.memberships)

    @property
    def n_rules(self) -> int:
        """Number of rules ``p`` (length of the basis ``xi``)."""
        return int(self._flat_idx.shape[1])

    def __repr__(self) -> str:
        counts = [mf.count for mf in self.memberships]
        return (
            f"FuzzySystem(n_inputs={self.n_inputs}, counts={counts}, "
            f"rule_base={self.rule_base!r}, n_rules={self.n_rules})"
        )

    def log_firing(self, X) -> np.ndarray:
        """Return ``a_j = sum_i log mu_{i, l_i(j)}(x_i)``, the log rule firing strengths.

        Args:
            X: Inputs, shape ``(k, n_inputs)`` [units of the inputs].

        Returns:
            Array of shape ``(k, n_rules)`` (dimensionless, ``<= 0``).
        """
        X = self._check_batch(X)
        z = (X[:, self._input_of_set] - self._centers) * self._inv_widths  # (k, sum q_i)
        logmu = -(z * z)
        return logmu[:, self._flat_idx].sum(axis=1)

    def basis_batch(self, X) -> np.ndarray:
        """Fuzzy basis ``xi(x)`` of Eq. (1) for ``k`` inputs at once (log-sum-exp normalised).

        Args:
            X: Inputs, shape ``(k, n_inputs)`` [units of the inputs], finite.

        Returns:
            Array of shape ``(k, n_rules)``, finite, ``>= 0``, every row summing to one.
        """
        return self.basis_batch_unchecked(self._check_batch(X))

    def basis_batch_unchecked(self, X: np.ndarray) -> np.ndarray:
        """:meth:`basis_batch` without the input checks, for control loops (``X`` float, finite).

        For the grid rule base the sum over rules of the products is the product over inputs
        of the sums, so ``xi`` is the outer product of one normalised membership vector per
        input (each normalised in log space): the same numbers, far fewer operations.
        """
        k = X.shape[0]
        if self._grid_uniform:
            # every array the same shape and contiguous: numpy's fast loops, no broadcasting
            n, q = len(self._counts), self._counts[0]
            tiled = self._tiled.get(k)
            if tiled is None:  # kept for the last batch size only (a loop asks for one)
                tiled = (np.tile(self._centers, (k, 1)), np.tile(self._inv_widths, (k, 1)))
                self._tiled = {k: tiled}
            z = (X.repeat(q, axis=1) - tiled[0]) * tiled[1]  # (k, n q): set l of input i
            zz = (z * z).reshape(k * n, q)  # -log mu, one row per input of each batch entry
            # a - max(a) with a = -zz is min(zz) - zz to the bit (one negation fewer)
            e = np.exp(np.minimum.reduce(zz, axis=1, keepdims=True) - zz)
            e /= np.add.reduce(e, axis=1, keepdims=True)
            # rule j multiplies set l_i(j) of every input i, in the order of the inputs (a
            # product over a middle axis runs one input after the other)
            memberships = e.reshape(k, n * q).take(self._flat_idx, axis=1)  # (k, n, rules)
            return np.multiply.reduce(memberships, axis=1)
        z = (X[:, self._input_of_set] - self._centers) * self._inv_widths
        logmu = -(z * z)
        if self.rule_base == "grid":
            out = None
            for lo, hi in self._bounds:
                a = logmu[:, lo:hi]
                e = np.exp(a - a.max(axis=1, keepdims=True))
                e /= e.sum(axis=1, keepdims=True)
                out = e if out is None else (out[:, :, None] * e[:, None, :]).reshape(k, -1)
            return out
        a = logmu[:, self._flat_idx].sum(axis=1)
        a -= a.max(axis=1, keepdims=True)
        e = np.exp(a)
        e /= e.sum(axis=1, keepdims=True)
        return e

    def basis(self, x) -> np.ndarray:
        """Fuzzy basis ``xi(x)`` of Eq. (1) for one input vector.

        Args:
            x: Input, shape ``(n_inputs,)`` [units of the inputs] (a scalar for one input).

        Returns:
            Array of shape ``(n_rules,)``, finite, ``>= 0``, summing to one.
        """
        x = np.atleast_1d(np.asarray(x, dtype=float))
        if x.shape != (self.n_inputs,):
            raise ParameterError("x", x.tolist(), f"shape ({self.n_inputs},)")
        return self.basis_batch(x[None, :])[0]

    def output(self, theta, x) -> np.ndarray | float:
        """Output ``y = Theta^T xi(x)`` of Eq. (2).

        Args:
            theta: Parameters, shape ``(n_rules,)`` (one output) or ``(n_rules, m)``
                [unit of the output].
            x: Input, shape ``(n_inputs,)``.

        Returns:
            A float for a 1-D ``theta``, else an array of shape ``(m,)`` [unit of the output].
        """
        theta = np.asarray(theta, dtype=float)
        if theta.ndim not in (1, 2) or theta.shape[0] != self.n_rules:
            raise ParameterError(
                "theta", theta.shape, f"shape ({self.n_rules},) or ({self.n_rules}, m)"
            )
        y = theta.T @ self.basis(x)
        return float(y) if theta.ndim == 1 else y

    def _check_batch(self, X) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        if X.ndim != 2 or X.shape[1] != self.n_inputs:
            raise ParameterError("X", X.shape, f"an array of shape (k, {self.n_inputs})")
        if not np.isfinite(X).all():
            raise ParameterError("X", X.tolist(), "finite inputs")
        return X

