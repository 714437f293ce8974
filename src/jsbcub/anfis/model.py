"""First-order (or zero-order) Takagi-Sugeno ANFIS with grid partition and hybrid learning.

Written from Jang, "ANFIS: adaptive-network-based fuzzy inference system", IEEE SMC 23(3),
1993 (thesis chapter 7).

Conventions (stated once, used everywhere in this package):

- Data: ``X`` has shape ``(n_samples, n_inputs)``; ``y`` has shape ``(n_samples,)`` or
  ``(n_samples, 1)`` (single output). ``predict`` returns shape ``(n_samples,)``. Units are
  whatever the data's are; premise parameters are in the units of their input.
- Premise MFs: ``m = n_mfs`` per input, parameter arrays of shape ``(n_inputs, n_mfs)``.
  ``"gauss"``: ``mu = exp(-((x - c) / sigma)**2 / 2)``, keys ``c``, ``sigma``.
  ``"gbell"``: ``mu = 1 / (1 + |(x - c) / a|**(2 b))``, keys ``a``, ``b``, ``c``.
- Rules: grid partition, ``m**n`` rules. Rule ``r`` takes MF ``i_j`` on input ``j`` with
  ``r = sum_j i_j * m**(n - 1 - j)`` (C order: input 0 varies slowest). Firing strength is
  the product of the MF grades (T-norm = product).
- Consequents: shape ``(n_rules, n_inputs + 1)`` for ``order=1``, row ``[p_1..p_n, r]`` so
  that ``f_r = p . x + r``; shape ``(n_rules, 1)`` for ``order=0`` (``f_r = r``).
  Output ``y = sum_r wbar_r f_r`` with normalised firing strengths ``wbar``.
- Training error ``E = sum_k (y_k - yhat_k)**2`` (Jang's batch error measure); reported
  figures are RMSE.

Hybrid learning (one epoch = one forward pass + one backward pass, batch mode):

- Forward pass: premises fixed, the consequents are the linear least-squares solution
  (``np.linalg.lstsq``, SVD based, on the normalised-firing-strength design matrix with the
  inputs scaled to [0, 1] over the training range for conditioning).
- Backward pass: consequents fixed, premise parameters take one gradient step of Jang's
  normalised form ``delta = -kappa * g / ||g||``. The gradient is taken with respect to the
  premise parameters expressed in units of each input's training range (``c``, ``sigma``,
  ``a`` divided by the range, ``b`` as is), so ``kappa`` is a dimensionless step length and
  the same default works whatever the data's units. After each step the widths (``sigma``,
  ``a``) are kept >= 1e-3 of the input range and ``b >= 0.5``, so no width changes sign and
  the bell's derivative stays bounded.
- Step size (Jang's heuristic): ``kappa`` grows 10 % when the last four changes of the training
  error are all decreases and shrinks 10 % when they are increase, decrease, increase,
  decrease. The rule is evaluated on this sliding window after every epoch.
- Initialisation: the MFs of each input are spread evenly over its training range, centres
  at ``linspace(min, max, m)``, widths such that neighbours cross at grade 0.5 (gauss:
  ``sigma = d / (2 sqrt(2 ln 2))``; gbell: ``a = d / 2``, ``b = 2``; ``d`` = centre spacing).
- Model selection: the history holds epochs ``0..E``; epoch ``t`` is the model after ``t``
  premise updates with its consequents re-solved by least squares, so the last entry is the
  final least-squares pass after the last backward pass. The returned model is the epoch of
  lowest checking RMSE when a checking set is given, else of lowest training RMSE.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..io import write_json
from ..schema import unique_keys

__all__ = [
    "ANFIS",
    "FORMAT_VERSION",
    "MF_PARAMS",
    "NotFittedError",
    "StepSizeRule",
    "TrainingHistory",
    "ape",
    "rmse",
]

FORMAT_VERSION = 1
_FORMAT_NAME = "jsbcub.anfis"
#: Premise parameter names of each MF type, in file order.
MF_PARAMS: dict[str, tuple[str, ...]] = {"gauss": ("c", "sigma"), "gbell": ("a", "b", "c")}
_MAX_RULES = 100_000
# Widths stay above this fraction of the input range, gbell exponents above _B_MIN, so a
# gradient step can never flip a width's sign or make the bell's derivative unbounded.
_WIDTH_MIN = 1e-3
_B_MIN = 0.5

Array = NDArray[np.float64]


class NotFittedError(RuntimeError):
    """An ANFIS model was used (predict, save, gradient) before it had parameters."""


def rmse(y: ArrayLike, yhat: ArrayLike) -> float:
    """Root-mean-square error."""
    d = np.ravel(y) - np.ravel(yhat)
    return float(np.sqrt(np.mean(d * d)))


def ape(y: ArrayLike, yhat: ArrayLike) -> float:
    """Average percentage error as Jang (1993) defines it: ``mean(|y - yhat| / |y|) * 100``."""
    y = np.ravel(np.asarray(y, dtype=float))
    return float(np.mean(np.abs(y - np.ravel(yhat)) / np.abs(y)) * 100.0)


@dataclass
class StepSizeRule:
    """Jang's heuristic for the step length ``kappa`` of the normalised gradient step.

    Call :meth:`update` with the training error of each epoch in turn; it returns the step
    length for the next backward pass.
    """

    kappa: float
    increase: float = 1.1
    decrease: float = 0.9
    _errors: list[float] = field(default_factory=list, repr=False)

    def update(self, error: float) -> float:
        self._errors.append(float(error))
        last = self._errors[-5:]
        if len(last) == 5:
            signs = [np.sign(b - a) for a, b in zip(last[:-1], last[1:], strict=True)]
            if signs == [-1, -1, -1, -1]:
                self.kappa *= self.increase
            elif signs == [1, -1, 1, -1]:
                self.kappa *= self.decrease
        return self.kappa


@dataclass
class TrainingHistory:
    """What :meth:`ANFIS.fit` did. Arrays are indexed by epoch ``0..epochs``.

    ``train_rmse[t]``, ``check_rmse[t]``: RMSE after ``t`` premise updates and a
    least-squares pass (``check_rmse`` is ``None`` without a checking set).
    ``step_size[t - 1]``: the step length ``kappa`` of the backward pass that led to epoch
    ``t`` (length ``epochs``). ``best_epoch``: the epoch returned, chosen by ``selected_by``
    (``"check"`` or ``"train"``). ``initial_premise``: the premises before training.
    """

    epochs: int
    train_rmse: Array
    check_rmse: Array | None
    step_size: Array
    best_epoch: int
    selected_by: str
    n_train: int
    n_check: int
    initial_premise: dict[str, Array]

    @property
    def best_train_rmse(self) -> float:
        return float(self.train_rmse[self.best_epoch])

    @property
    def best_check_rmse(self) -> float | None:
        return None if self.check_rmse is None else float(self.check_rmse[self.best_epoch])

    def to_dict(self) -> dict[str, Any]:
        return {
            "epochs": self.epochs,
            "best_epoch": self.best_epoch,
            "selected_by": self.selected_by,
            "n_train": self.n_train,
            "n_check": self.n_check,
            "train_rmse": self.train_rmse.tolist(),
            "check_rmse": None if self.check_rmse is None else self.check_rmse.tolist(),
            "step_size": self.step_size.tolist(),
            "initial_premise": {k: v.tolist() for k, v in self.initial_premise.items()},
        }

    def plot(self, path: Path | str, title: str = "") -> Path:
        """Training curves (see :func:`jsbcub.anfis.plots.plot_training`)."""
        from .plots import plot_training

        return plot_training(self, path, title=title)


class ANFIS:
    """Takagi-Sugeno ANFIS, grid partition, hybrid learning (see the module docstring).

    Parameters
    ----------
    n_inputs: number of input columns (>= 1).
    n_mfs: membership functions per input (>= 1); the model has ``n_mfs**n_inputs`` rules.
    mf: ``"gauss"`` or ``"gbell"``.
    order: 1 (linear consequents, first-order Sugeno) or 0 (constant consequents).
    """

    def __init__(self, n_inputs: int, n_mfs: int = 3, mf: str = "gauss", order: int = 1):
        for name, v, lo in (("n_inputs", n_inputs, 1), ("n_mfs", n_mfs, 1)):
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < lo:
                raise ValueError(f"{name} must be an integer >= {lo}, got {v!r}")
        if mf not in MF_PARAMS:
            raise ValueError(f"mf must be one of {sorted(MF_PARAMS)}, got {mf!r}")
        if isinstance(order, bool) or order not in (0, 1):
            raise ValueError(f"order must be 0 or 1, got {order!r}")
        if n_mfs**n_inputs > _MAX_RULES:
            raise ValueError(f"{n_mfs}**{n_inputs} rules exceed the limit of {_MAX_RULES}")
        self.n_inputs = int(n_inputs)
        self.n_mfs = int(n_mfs)
        self.mf = mf
        self.order = int(order)
        self._premise: dict[str, Array] | None = None
        self._theta: Array | None = None
        self._lo: Array | None = None
        self._hi: Array | None = None
        self.history: TrainingHistory | None = None

    # ----------------------------------------------------------------- properties
    @property
    def n_rules(self) -> int:
        return self.n_mfs**self.n_inputs

    @property
    def n_consequent_params(self) -> int:
        return self.n_rules * (self.n_inputs + 1 if self.order == 1 else 1)

    @property
    def is_fitted(self) -> bool:
        return self._theta is not None

    @property
    def premise(self) -> dict[str, Array]:
        """Copies of the premise parameter arrays, each ``(n_inputs, n_mfs)``."""
        self._require_fitted("premise")
        return {k: v.copy() for k, v in self._premise.items()}

    @property
    def consequent(self) -> Array:
        """Copy of the consequent array (see the module docstring for its layout)."""
        self._require_fitted("consequent")
        return self._theta.copy()

    @property
    def input_min(self) -> Array:
        self._require_fitted("input_min")
        return self._lo.copy()

    @property
    def input_max(self) -> Array:
        self._require_fitted("input_max")
        return self._hi.copy()

    def __repr__(self) -> str:
        state = "fitted" if self.is_fitted else "not fitted"
        return (f"ANFIS(n_inputs={self.n_inputs}, n_mfs={self.n_mfs}, mf={self.mf!r}, "
                f"order={self.order}; {self.n_rules} rules, {state})")

    # ------------------------------------------------------------- construction
    @classmethod
    def from_params(cls, premise: Mapping[str, ArrayLike], consequent: ArrayLike,
                    input_min: ArrayLike, input_max: ArrayLike, mf: str = "gauss",
                    order: int = 1) -> ANFIS:
        """A model with given parameters (shapes as in the module docstring)."""
        if mf not in MF_PARAMS:
            raise ValueError(f"mf must be one of {sorted(MF_PARAMS)}, got {mf!r}")
        if set(premise) != set(MF_PARAMS[mf]):
            raise ValueError(f"premise keys must be {MF_PARAMS[mf]}, got {sorted(premise)}")
        first = np.asarray(premise[MF_PARAMS[mf][0]], dtype=float)
        if first.ndim != 2:
            raise ValueError(f"premise.{MF_PARAMS[mf][0]} must be 2-D (n_inputs, n_mfs)")
        model = cls(first.shape[0], first.shape[1], mf, order)
        shape = (model.n_inputs, model.n_mfs)
        prem = {k: _finite_array(premise[k], f"premise.{k}", shape) for k in MF_PARAMS[mf]}
        for k in ("sigma", "a", "b"):
            if k in prem and np.any(prem[k] <= 0):
                raise ValueError(f"premise.{k} must be > 0")
        ncol = model.n_inputs + 1 if order == 1 else 1
        theta = _finite_array(consequent, "consequent", (model.n_rules, ncol))
        lo = _finite_array(input_min, "input_min", (model.n_inputs,))
        hi = _finite_array(input_max, "input_max", (model.n_inputs,))
        if np.any(hi <= lo):
            raise ValueError("input_max must exceed input_min for every input")
        model._premise, model._theta, model._lo, model._hi = prem, theta, lo, hi
        return model

    def _init_premise(self) -> dict[str, Array]:
        m, lo, hi = self.n_mfs, self._lo, self._hi
        if m == 1:
            c = ((lo + hi) / 2)[:, None]
            d = (hi - lo)[:, None]
        else:
            c = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, m)[None, :]
            d = ((hi - lo) / (m - 1))[:, None] * np.ones((1, m))
        if self.mf == "gauss":
            return {"c": c, "sigma": d / (2.0 * math.sqrt(2.0 * math.log(2.0)))}
        return {"a": d / 2.0, "b": np.full_like(c, 2.0), "c": c}

    # ------------------------------------------------------------------ forward
    def _log_mf(self, X: Array, prem: Mapping[str, Array]) -> tuple[Array, dict[str, Array]]:
        """log MF grades ``(N, n, m)`` and their derivatives w.r.t. each premise parameter."""
        Xe = X[:, :, None]
        if self.mf == "gauss":
            c, s = prem["c"], prem["sigma"]
            u = (Xe - c) / s
            return -0.5 * u * u, {"c": u / s, "sigma": u * u / s}
        a, b, c = prem["a"], prem["b"], prem["c"]
        u = (Xe - c) / a
        with np.errstate(divide="ignore"):
            log_abs_u = np.log(np.abs(u))
        log_t = 2.0 * b * log_abs_u                 # t = |u|**(2b), kept in logs
        log_mu = -np.logaddexp(0.0, log_t)         # -log(1 + t), no overflow
        s = np.exp(log_t + log_mu)                  # t / (1 + t) = 1 - mu
        nz = u != 0.0
        s_over_u = np.where(nz, s / np.where(nz, u, 1.0), 0.0)
        return log_mu, {
            "a": 2.0 * b * s / a,
            "b": np.where(nz, -2.0 * s * np.where(nz, log_abs_u, 0.0), 0.0),
            "c": 2.0 * b * s_over_u / a,
        }

    def _forward(self, X: Array, prem: Mapping[str, Array]
                 ) -> tuple[Array, Array, dict[str, Array]]:
        """Normalised firing strengths ``wbar (N, R)``, log grades, their derivatives."""
        log_mu, dlog = self._log_mf(X, prem)
        n = X.shape[0]
        log_w = log_mu[:, 0, :]
        for j in range(1, self.n_inputs):
            log_w = (log_w[:, :, None] + log_mu[:, j, None, :]).reshape(n, -1)
        log_w = log_w - log_w.max(axis=1, keepdims=True)   # softmax = w / sum(w), no underflow
        w = np.exp(log_w)
        return w / w.sum(axis=1, keepdims=True), log_mu, dlog

    def _rule_outputs(self, X: Array, theta: Array) -> Array:
        if self.order == 1:
            return X @ theta[:, :-1].T + theta[:, -1]
        return np.broadcast_to(theta[:, 0], (X.shape[0], self.n_rules))

    def _solve_consequents(self, X: Array, y: Array, wbar: Array) -> Array:
        """Least-squares consequents (forward pass), returned in raw input units."""
        if self.order == 0:
            return np.linalg.lstsq(wbar, y, rcond=None)[0][:, None]
        rng = self._hi - self._lo
        z = np.empty((X.shape[0], self.n_inputs + 1))
        z[:, :-1] = (X - self._lo) / rng
        z[:, -1] = 1.0
        A = (wbar[:, :, None] * z[:, None, :]).reshape(X.shape[0], -1)
        q = np.linalg.lstsq(A, y, rcond=None)[0].reshape(self.n_rules, self.n_inputs + 1)
        theta = np.empty_like(q)
        theta[:, :-1] = q[:, :-1] / rng
        theta[:, -1] = q[:, -1] - q[:, :-1] @ (self._lo / rng)
        return theta

    def _predict(self, X: Array, prem: Mapping[str, Array], theta: Array) -> Array:
        wbar = self._forward(X, prem)[0]
        return np.einsum("kr,kr->k", wbar, self._rule_outputs(X, theta))

    def _gradient(self, X: Array, y: Array, prem: Mapping[str, Array], theta: Array,
                  wbar: Array | None = None, dlog: Mapping[str, Array] | None = None
                  ) -> dict[str, Array]:
        """dE/d(premise), consequents held fixed; E = sum of squared errors."""
        if wbar is None or dlog is None:
            wbar, _, dlog = self._forward(X, prem)
        F = self._rule_outputs(X, theta)
        f = np.einsum("kr,kr->k", wbar, F)
        # dyhat/dlog(w_r) = wbar_r (f_r - yhat); dE/dyhat = -2 e
        Q = (-2.0 * (y - f))[:, None] * wbar * (F - f[:, None])
        Qg = Q.reshape((X.shape[0],) + (self.n_mfs,) * self.n_inputs)
        # dE/dlog(mu_ji) per sample: sum over the rules that use MF i of input j
        D = np.stack([Qg.sum(axis=tuple(a for a in range(1, self.n_inputs + 1) if a != j + 1))
                      for j in range(self.n_inputs)], axis=1)
        return {k: np.einsum("knm,knm->nm", D, dlog[k]) for k in MF_PARAMS[self.mf]}

    # ------------------------------------------------------------------- public
    def predict(self, X: ArrayLike) -> Array:
        """Model output for ``X (n_samples, n_inputs)``, shape ``(n_samples,)``."""
        self._require_fitted("predict")
        X = self._check_X(X, "X")
        return self._predict(X, self._premise, self._theta)

    def memberships(self, X: ArrayLike, premise: Mapping[str, ArrayLike] | None = None
                    ) -> Array:
        """MF grades ``(n_samples, n_inputs, n_mfs)`` of ``X`` under the model's premises or
        the given ``premise`` dict (e.g. ``history.initial_premise``)."""
        X = self._check_X(X, "X")
        if premise is None:
            self._require_fitted("memberships")
            premise = self._premise
        shape = (self.n_inputs, self.n_mfs)
        prem = {k: _finite_array(premise[k], f"premise.{k}", shape) for k in MF_PARAMS[self.mf]}
        return np.exp(self._log_mf(X, prem)[0])

    def error_gradient(self, X: ArrayLike, y: ArrayLike) -> dict[str, Array]:
        """Analytic gradient of ``E = sum (y - yhat)**2`` w.r.t. each premise array (raw
        units), consequents held fixed: the backward pass of the hybrid rule."""
        self._require_fitted("error_gradient")
        X, y = self._check_Xy(X, y, "X", "y")
        return self._gradient(X, y, self._premise, self._theta)

    def fit(self, X: ArrayLike, y: ArrayLike, epochs: int = 30, X_check: ArrayLike | None = None,
            y_check: ArrayLike | None = None, step_size: float = 0.01, *,
            step_increase: float = 1.1, step_decrease: float = 0.9,
            warm_start: bool = False) -> TrainingHistory:
        """Hybrid learning (module docstring). ``epochs`` backward passes (0 = least squares
        only); ``step_size`` is the initial ``kappa`` in units of the input ranges.
        ``warm_start`` keeps the current premises instead of re-initialising them.
        Returns the :class:`TrainingHistory` (also kept as ``self.history``)."""
        X, y = self._check_Xy(X, y, "X", "y")
        Xc: Array | None = None
        yc: Array | None = None
        if X_check is not None or y_check is not None:
            if X_check is None or y_check is None:
                raise ValueError("give both X_check and y_check, or neither")
            Xc, yc = self._check_Xy(X_check, y_check, "X_check", "y_check")
        if isinstance(epochs, bool) or not isinstance(epochs, int | np.integer) or epochs < 0:
            raise ValueError(f"epochs must be an integer >= 0, got {epochs!r}")
        for name, v in (("step_size", step_size), ("step_increase", step_increase),
                        ("step_decrease", step_decrease)):
            if (isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v)
                    or v <= 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        if X.shape[0] < self.n_consequent_params:
            raise ValueError(f"{X.shape[0]} training samples for {self.n_consequent_params} "
                             "consequent parameters: least squares is underdetermined")
        lo, hi = X.min(axis=0), X.max(axis=0)
        if np.any(hi <= lo):
            j = int(np.flatnonzero(hi <= lo)[0])
            raise ValueError(f"input column {j} is constant in the training data")
        if warm_start and not self.is_fitted:
            raise NotFittedError("warm_start needs a model that already has premises")
        saved = self._lo, self._hi
        self._lo, self._hi = lo, hi
        try:
            return self._train(X, y, Xc, yc, int(epochs), float(step_size),
                               float(step_increase), float(step_decrease), warm_start)
        except BaseException:
            self._lo, self._hi = saved      # a failed fit leaves the model as it was
            raise

    def _train(self, X: Array, y: Array, Xc: Array | None, yc: Array | None, epochs: int,
               step_size: float, step_increase: float, step_decrease: float,
               warm_start: bool) -> TrainingHistory:
        lo, hi = self._lo, self._hi
        check = Xc is not None
        prem = ({k: v.copy() for k, v in self._premise.items()} if warm_start
                else self._init_premise())
        initial = {k: v.copy() for k, v in prem.items()}
        scale = {k: (np.ones_like(v) if k == "b" else (hi - lo)[:, None] * np.ones_like(v))
                 for k, v in prem.items()}
        rule = StepSizeRule(step_size, step_increase, step_decrease)
        train, checks, steps = [], [], []
        best: tuple[float, int, dict[str, Array], Array] | None = None
        for t in range(epochs + 1):
            wbar, _, dlog = self._forward(X, prem)
            theta = self._solve_consequents(X, y, wbar)
            e_train = rmse(y, np.einsum("kr,kr->k", wbar, self._rule_outputs(X, theta)))
            train.append(e_train)
            score = e_train
            if check:
                score = rmse(yc, self._predict(Xc, prem, theta))
                checks.append(score)
            if best is None or score < best[0]:
                best = (score, t, {k: v.copy() for k, v in prem.items()}, theta)
            if t == epochs:
                break
            kappa = rule.update(e_train)
            g = self._gradient(X, y, prem, theta, wbar, dlog)
            gs = {k: g[k] * scale[k] for k in g}           # gradient in range units
            norm = math.sqrt(sum(float(np.sum(v * v)) for v in gs.values()))
            if norm > 0.0 and math.isfinite(norm):
                for k in prem:
                    prem[k] = prem[k] - kappa * gs[k] / norm * scale[k]
                self._clip(prem)
            steps.append(kappa)
        assert best is not None
        _, best_epoch, self._premise, self._theta = best
        self.history = TrainingHistory(
            epochs=epochs, train_rmse=np.array(train),
            check_rmse=np.array(checks) if check else None, step_size=np.array(steps),
            best_epoch=best_epoch, selected_by="check" if check else "train",
            n_train=X.shape[0], n_check=Xc.shape[0] if check else 0, initial_premise=initial)
        return self.history

    def _clip(self, prem: dict[str, Array]) -> None:
        wmin = (_WIDTH_MIN * (self._hi - self._lo))[:, None]
        for k in ("sigma", "a"):
            if k in prem:
                prem[k] = np.maximum(prem[k], wmin)
        if "b" in prem:
            prem["b"] = np.maximum(prem["b"], _B_MIN)

    # ------------------------------------------------------------------ storage
    def to_dict(self, provenance: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """The JSON document written by :meth:`save`."""
        self._require_fitted("save")
        return {
            "format": _FORMAT_NAME,
            "format_version": FORMAT_VERSION,
            "n_inputs": self.n_inputs,
            "n_mfs": self.n_mfs,
            "mf": self.mf,
            "order": self.order,
            "input_min": self._lo.tolist(),
            "input_max": self._hi.tolist(),
            "premise": {k: self._premise[k].tolist() for k in MF_PARAMS[self.mf]},
            "consequent": self._theta.tolist(),
            "history": None if self.history is None else self.history.to_dict(),
            "provenance": dict(provenance or {}),
        }

    def save(self, path: Path | str, provenance: Mapping[str, Any] | None = None) -> Path:
        """Write the model as JSON atomically (temp file + ``os.replace``). ``provenance``
        is a free JSON-serialisable dict (how made, when, from what)."""
        doc = self.to_dict(provenance)
        try:
            json.dumps(doc["provenance"], allow_nan=False)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"provenance is not JSON-serialisable: {exc}") from exc
        return write_json(path, doc)

    @classmethod
    def load(cls, path: Path | str) -> ANFIS:
        """Read a file written by :meth:`save`, validating it strictly (ValueError naming
        the offending field)."""
        text = Path(os.fspath(path)).read_text()
        try:
            doc = json.loads(text, parse_constant=_reject_constant,
                             object_pairs_hook=unique_keys)
        except json.JSONDecodeError as exc:
            raise ValueError(f"{path}: not valid JSON: {exc}") from exc
        return cls.from_dict(doc)

    @classmethod
    def from_dict(cls, doc: Any) -> ANFIS:
        """Validate a document of :meth:`to_dict` and build the model from it."""
        _expect_keys(doc, {"format", "format_version", "n_inputs", "n_mfs", "mf", "order",
                           "input_min", "input_max", "premise", "consequent", "history",
                           "provenance"}, "")
        if doc["format"] != _FORMAT_NAME:
            raise ValueError(f"field 'format' must be {_FORMAT_NAME!r}, got {doc['format']!r}")
        if doc["format_version"] != FORMAT_VERSION or isinstance(doc["format_version"], bool):
            raise ValueError(f"field 'format_version': unsupported {doc['format_version']!r}")
        for k in ("n_inputs", "n_mfs", "order"):
            if isinstance(doc[k], bool) or not isinstance(doc[k], int):
                raise ValueError(f"field '{k}' must be an integer, got {doc[k]!r}")
        if doc["mf"] not in MF_PARAMS:
            raise ValueError(f"field 'mf': unknown MF type {doc['mf']!r}")
        try:
            cls(doc["n_inputs"], doc["n_mfs"], doc["mf"], doc["order"])
        except ValueError as exc:
            raise ValueError(f"fields 'n_inputs'/'n_mfs'/'order': {exc}") from exc
        n, m, mf = doc["n_inputs"], doc["n_mfs"], doc["mf"]
        _expect_keys(doc["premise"], set(MF_PARAMS[mf]), "premise")
        prem = {k: _field_array(doc["premise"][k], f"premise.{k}", (n, m))
                for k in MF_PARAMS[mf]}
        for k in ("sigma", "a", "b"):
            if k in prem and np.any(prem[k] <= 0):
                raise ValueError(f"field 'premise.{k}' must be > 0")
        ncol = n + 1 if doc["order"] == 1 else 1
        theta = _field_array(doc["consequent"], "consequent", (m**n, ncol))
        lo = _field_array(doc["input_min"], "input_min", (n,))
        hi = _field_array(doc["input_max"], "input_max", (n,))
        if np.any(hi <= lo):
            raise ValueError("field 'input_max' must exceed 'input_min' for every input")
        if not isinstance(doc["provenance"], dict):
            raise ValueError("field 'provenance' must be an object")
        model = cls.from_params(prem, theta, lo, hi, mf=mf, order=doc["order"])
        if doc["history"] is not None:
            model.history = _history_from_dict(doc["history"], n, m, mf)
        return model

    # --------------------------------------------------------------- validation
    def _require_fitted(self, what: str) -> None:
        if self._theta is None:
            raise NotFittedError(f"{what}: this ANFIS model is not trained yet; call fit() "
                                 "first, or build it with ANFIS.load / ANFIS.from_params")

    def _check_X(self, X: ArrayLike, name: str) -> Array:
        try:
            X = np.asarray(X, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{name} is not numeric: {exc}") from exc
        if X.ndim != 2:
            raise ValueError(f"{name} must be 2-D (n_samples, n_inputs), got shape {X.shape}")
        if X.shape[1] != self.n_inputs:
            raise ValueError(f"{name} has {X.shape[1]} columns, the model has "
                             f"{self.n_inputs} inputs")
        if X.shape[0] == 0:
            raise ValueError(f"{name} has no samples")
        if not np.all(np.isfinite(X)):
            bad = np.argwhere(~np.isfinite(X))[0]
            raise ValueError(f"{name} has a non-finite value (NaN/inf) at row {bad[0]}, "
                             f"column {bad[1]}")
        return X

    def _check_Xy(self, X: ArrayLike, y: ArrayLike, xname: str, yname: str
                  ) -> tuple[Array, Array]:
        X = self._check_X(X, xname)
        try:
            y = np.asarray(y, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{yname} is not numeric: {exc}") from exc
        if y.ndim == 2 and y.shape[1] == 1:
            y = y[:, 0]
        if y.ndim != 1:
            raise ValueError(f"{yname} must have shape (n_samples,) or (n_samples, 1) "
                             f"(single output), got {y.shape}")
        if y.shape[0] != X.shape[0]:
            raise ValueError(f"{xname} has {X.shape[0]} samples but {yname} has {y.shape[0]}")
        if not np.all(np.isfinite(y)):
            raise ValueError(f"{yname} has a non-finite value (NaN/inf) at index "
                             f"{int(np.flatnonzero(~np.isfinite(y))[0])}")
        return X, y


# ----------------------------------------------------------------------- helpers
def _reject_constant(name: str) -> None:
    raise ValueError(f"non-finite number {name} in an ANFIS file")


def _finite_array(v: ArrayLike, name: str, shape: tuple[int, ...]) -> Array:
    a = np.array(v, dtype=float)
    if a.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} has non-finite values")
    return a


def _field_array(v: Any, name: str, shape: tuple[int, ...]) -> Array:
    """An array from a JSON field: numbers only (no bools, strings or nulls)."""
    def ok(x: Any) -> bool:
        if isinstance(x, list):
            return all(ok(i) for i in x)
        return isinstance(x, int | float) and not isinstance(x, bool)

    if not ok(v):
        raise ValueError(f"field '{name}' must be a (nested) list of numbers")
    try:
        return _finite_array(v, f"field '{name}'", shape)
    except ValueError as exc:  # ragged lists land here too
        raise ValueError(str(exc) if str(exc).startswith("field") else
                         f"field '{name}': {exc}") from exc


def _expect_keys(obj: Any, keys: set[str], where: str) -> None:
    if not isinstance(obj, dict):
        raise ValueError(f"field '{where}' must be a JSON object" if where else
                         "an ANFIS file must hold a JSON object")
    missing = sorted(keys - set(obj))
    if missing:
        raise ValueError(f"missing field '{_join(where, missing[0])}'")
    extra = sorted(set(obj) - keys)
    if extra:
        raise ValueError(f"unexpected field '{_join(where, extra[0])}'")


def _join(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


def _history_from_dict(h: Any, n: int, m: int, mf: str) -> TrainingHistory:
    _expect_keys(h, {"epochs", "best_epoch", "selected_by", "n_train", "n_check",
                     "train_rmse", "check_rmse", "step_size", "initial_premise"}, "history")
    for k in ("epochs", "best_epoch", "n_train", "n_check"):
        if isinstance(h[k], bool) or not isinstance(h[k], int) or h[k] < 0:
            raise ValueError(f"field 'history.{k}' must be an integer >= 0")
    e = h["epochs"]
    if h["best_epoch"] > e:
        raise ValueError("field 'history.best_epoch' exceeds 'history.epochs'")
    if h["selected_by"] not in ("check", "train"):
        raise ValueError("field 'history.selected_by' must be 'check' or 'train'")
    check = None
    if h["check_rmse"] is not None:
        check = _field_array(h["check_rmse"], "history.check_rmse", (e + 1,))
    _expect_keys(h["initial_premise"], set(MF_PARAMS[mf]), "history.initial_premise")
    return TrainingHistory(
        epochs=e,
        train_rmse=_field_array(h["train_rmse"], "history.train_rmse", (e + 1,)),
        check_rmse=check,
        step_size=_field_array(h["step_size"], "history.step_size", (e,)),
        best_epoch=h["best_epoch"], selected_by=h["selected_by"],
        n_train=h["n_train"], n_check=h["n_check"],
        initial_premise={k: _field_array(v, f"history.initial_premise.{k}", (n, m))
                         for k, v in h["initial_premise"].items()})
