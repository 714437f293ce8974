"""The Mamdani engine of the fuzzy PID: e, de -> kp, ki, kd in both discretisation
conventions (see :mod:`jsbcub.fuzzy`).
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..resources import controllers_dir
from .rulebase import OUTPUTS, parse_rule_base, read_json
from .sets import (  # FuzzyGains, _CHUNK: there for the lookup surface too
    _CHUNK,
    MATLAB_OUTPUT_SAMPLES,
    FloatArray,
    FuzzyGains,
    FuzzyVariable,
)

if TYPE_CHECKING:
    from .lookup import LookupSurface

__all__ = ["CONVENTIONS", "Convention", "FuzzyGains", "FuzzyPIDRules"]

CONVENTIONS = ("skfuzzy", "matlab")
_TINY = float(np.nextafter(0.0, 1.0))

Convention = Literal["skfuzzy", "matlab"]


@dataclass(frozen=True)
class _Clip:
    """Prefix sums for sum_i w_i min(c, g_i) of one sampled one-peak curve g, any cut c."""

    terms: tuple[int, ...]  # g = min of these sets' sampled MFs
    sign: float             # its inclusion-exclusion sign
    peak: int               # first index of the maximum of g
    rise: FloatArray        # g[:peak+1], non-decreasing
    fall: FloatArray        # g[peak:][::-1], non-decreasing
    area: FloatArray        # (N+1,) prefix sums of w_area * g
    moment: FloatArray      # (N+1,) prefix sums of w_moment * g

    def block(self, level: FloatArray) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        """[first, stop): the samples with g >= level (empty: stop == first)."""
        first = np.searchsorted(self.rise, level)
        stop = self.peak + self.fall.size - np.searchsorted(self.fall, level)
        return first, np.maximum(stop, first)


@dataclass(frozen=True)
class _SampledOutput:
    """Precomputed skfuzzy-convention data of one output variable and its used sets."""

    u: FloatArray           # (N,) universe
    mf: FloatArray          # (T, N) sampled MFs
    slope: FloatArray       # (T, N-1) d mf / du, as np.interp computes it
    run: FloatArray         # (T, N-1) du / d mf, to place a knot where a segment meets a cut
    used: tuple[int, ...]   # sets that some rule concludes (skfuzzy skips the others)
    clips: tuple[_Clip, ...]  # the used sets, then their non-empty intersections
    w_area: FloatArray      # (N+1,) prefix sums of the area weights
    w_moment: FloatArray    # (N+1,) prefix sums of the moment weights

    @classmethod
    def build(cls, var: FuzzyVariable, used: tuple[int, ...]) -> _SampledOutput:
        u, mf = var.universe, var.sampled
        du, dmf = np.diff(u), np.diff(mf, axis=1)
        # The piecewise-linear curve through (u, y) has area y @ wa and first moment y @ wm:
        # segment i has area dx (y_i + y_i+1) / 2 and moment dx^2/3 (y_i+1 + y_i/2)
        # + x_i dx (y_i + y_i+1) / 2 (skfuzzy's centroid, its three cases in one formula).
        wa, wm = np.zeros_like(u), np.zeros_like(u)
        wa[:-1] += 0.5 * du
        wa[1:] += 0.5 * du
        wm[:-1] += du * du / 6.0 + 0.5 * u[:-1] * du
        wm[1:] += du * du / 3.0 + 0.5 * u[:-1] * du

        def prefix(v: FloatArray) -> FloatArray:
            return np.concatenate(([0.0], np.cumsum(v)))

        # max over sets = inclusion-exclusion over the mins of their subsets; the min of
        # one-peak curves has one peak, and empty intersections (and their supersets) drop.
        clips = []
        level = [tuple((t,) for t in used)]
        while level[-1]:
            nxt = []
            for terms in level[-1]:
                g = mf[list(terms)].min(axis=0)
                if g.max() <= 0.0:
                    continue
                p = int(np.argmax(g))
                clips.append(_Clip(terms, (-1.0) ** (len(terms) + 1), p, g[:p + 1],
                                   g[p:][::-1].copy(), prefix(wa * g), prefix(wm * g)))
                nxt += [(*terms, t) for t in used if t > terms[-1]]
            level.append(nxt)
        with np.errstate(divide="ignore"):
            run = np.where(dmf != 0.0, du / dmf, 0.0)   # flat segments never hold a knot
        return cls(u, mf, dmf / du, run, used, tuple(clips), prefix(wa), prefix(wm))


def _trapezoid(x1: FloatArray, x2: FloatArray, y1: FloatArray, y2: FloatArray
               ) -> tuple[FloatArray, FloatArray]:
    dx = x2 - x1
    s = y1 + y2
    return 0.5 * dx * s, dx * dx / 3.0 * (y2 + 0.5 * y1) + 0.5 * x1 * dx * s


class FuzzyPIDRules:
    """The Mamdani FIS of the fuzzy PID: e, de (normalised) -> kp, ki, kd (normalised).

    Build it with :meth:`load` (a rule base in ``controllers/`` by name), :meth:`from_json`
    or :meth:`from_dict`; all validate the document and raise ValueError naming the problem.
    """

    def __init__(self, data: Mapping[str, Any], convention: Convention = "skfuzzy") -> None:
        if convention not in CONVENTIONS:
            raise ValueError(f"convention must be one of {CONVENTIONS}, got {convention!r}")
        inputs, outputs, cons = parse_rule_base(data)
        self._data = copy.deepcopy(dict(data))
        self.convention: Convention = convention
        self.name: str = data["name"]
        self.provenance: dict[str, Any] = copy.deepcopy(dict(data["provenance"]))
        self.e: FuzzyVariable = inputs["e"]
        self.de: FuzzyVariable = inputs["de"]
        self.outputs: tuple[FuzzyVariable, ...] = tuple(outputs[k] for k in OUTPUTS)
        self.consequents = cons
        self.consequents.flags.writeable = False
        # Rule r = (i_de, i_e) in row-major order; per output, the rules grouped by
        # consequent set so that np.maximum.reduceat gives each set's cut (OR = max).
        flat = cons.reshape(-1, 3)
        self._groups: list[tuple[NDArray[np.intp], NDArray[np.intp], tuple[int, ...]]] = []
        for k in range(3):
            order = np.argsort(flat[:, k], kind="stable")
            used = tuple(int(t) for t in np.unique(flat[:, k]))
            starts = np.searchsorted(flat[order, k], used)
            self._groups.append((order, starts, used))
        self._sampled = tuple(_SampledOutput.build(v, g[2])
                              for v, g in zip(self.outputs, self._groups, strict=True))
        self._matlab_x = tuple(np.linspace(v.lo, v.hi, MATLAB_OUTPUT_SAMPLES)
                               for v in self.outputs)
        self._matlab_mf = tuple(np.stack([s(x) for s in v.sets])
                                for v, x in zip(self.outputs, self._matlab_x, strict=True))

    # ---- construction

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], convention: Convention = "skfuzzy"
                  ) -> FuzzyPIDRules:
        return cls(data, convention)

    @classmethod
    def from_json(cls, path: Path | str, convention: Convention = "skfuzzy") -> FuzzyPIDRules:
        from ..errors import InputError
        path = Path(path)
        try:         # the rule base's own validator names the key path (InputError: exit 2)
            data = read_json(path.read_text(encoding="utf-8"), str(path))
        except ValueError as exc:
            raise InputError(str(exc)) from None
        from ..schema import FuzzyRulesFile, validate
        validate(FuzzyRulesFile, data, path)    # keys and types first; the rule semantics next
        try:
            return cls(data, convention)
        except ValueError as exc:
            raise InputError(f"{path}: {exc}") from None

    @classmethod
    def load(cls, name: str = "fuzzy_pid_rules", convention: Convention = "skfuzzy",
             directory: Path | str | None = None) -> FuzzyPIDRules:
        """The rule base `directory/<name>.json` (by default the thesis's, Table 6.3, in
        :func:`jsbcub.resources.controllers_dir`)."""
        d = controllers_dir() if directory is None else Path(directory)
        return cls.from_json(d / f"{name}.json", convention)

    def with_convention(self, convention: Convention) -> FuzzyPIDRules:
        return type(self)(self._data, convention)

    def to_dict(self) -> dict[str, Any]:
        """The rule-base document (a copy), as loaded."""
        return copy.deepcopy(self._data)

    def __repr__(self) -> str:
        return (f"FuzzyPIDRules({self.name!r}, {len(self.de.sets)}x{len(self.e.sets)} rules, "
                f"convention={self.convention!r})")

    # ---- the rule table

    def rule(self, e_set: str, de_set: str) -> tuple[str, str, str]:
        """Consequent sets (kp, ki, kd) of the rule IF e is `e_set` AND de is `de_set`."""
        c = self.consequents[self.de.index(de_set), self.e.index(e_set)]
        kp, ki, kd = (v.sets[i].name for v, i in zip(self.outputs, c, strict=True))
        return kp, ki, kd

    # ---- inference

    def _firing(self, e: FloatArray, de: FloatArray) -> FloatArray:
        """(rules, B): AND (min) of the memberships, rule r = i_de * n_e + i_e."""
        analytic = self.convention == "matlab"
        mu_e = self.e.membership(e, analytic)
        mu_de = self.de.membership(de, analytic)
        return np.minimum(mu_de[:, None, :], mu_e[None, :, :]).reshape(-1, e.size)

    def _cuts(self, w: FloatArray, k: int) -> tuple[FloatArray, tuple[int, ...]]:
        order, starts, used = self._groups[k]
        return np.maximum.reduceat(w[order], starts, axis=0), used

    def cuts(self, e: ArrayLike, de: ArrayLike) -> dict[str, dict[str, FloatArray]]:
        """Activation (cut level) of every output set, {output: {set: array}}."""
        e_a, de_a = np.broadcast_arrays(np.asarray(e, np.float64), np.asarray(de, np.float64))
        w = self._firing(e_a.ravel(), de_a.ravel())
        out: dict[str, dict[str, FloatArray]] = {}
        for k, var in enumerate(self.outputs):
            c, used = self._cuts(w, k)
            levels = {s.name: np.zeros(e_a.shape) for s in var.sets}
            for row, t in zip(c, used, strict=True):
                levels[var.sets[t].name] = row.reshape(e_a.shape)
            out[OUTPUTS[k]] = levels
        return out

    def _defuzz_sampled(self, k: int, cuts: FloatArray) -> FloatArray:
        """skfuzzy's up-sampled clip / max / centroid, for B samples at once."""
        s = self._sampled[k]
        u, mf, n = s.u, s.mf, s.u.size
        cut = dict(zip(s.used, cuts, strict=True))
        # Area and moment of the curve through the samples of max_t min(c_t, mf_t), by
        # sum_i w_i min(c, g_i) = sum_(i not in block) w_i g_i + c sum_(i in block) w_i.
        area = np.zeros(cuts.shape[1])
        moment = np.zeros(cuts.shape[1])
        blocks = {}
        for clip in s.clips:
            c = cut[clip.terms[0]] if len(clip.terms) == 1 else \
                np.minimum.reduce([cut[t] for t in clip.terms])
            # mf >= cut, or mf > 0 for a zero cut: skfuzzy's test, and either is exact here
            first, stop = clip.block(np.maximum(c, _TINY))
            if len(clip.terms) == 1:
                blocks[clip.terms[0]] = first, stop
            area += clip.sign * (clip.area[-1] - clip.area[stop] + clip.area[first]
                                 + c * (s.w_area[stop] - s.w_area[first]))
            moment += clip.sign * (clip.moment[-1] - clip.moment[stop] + clip.moment[first]
                                   + c * (s.w_moment[stop] - s.w_moment[first]))
        # Knots skfuzzy adds: where each set's sampled MF crosses its cut, just before and
        # just after its block of samples above the cut. Absent knots sit at u[0] (no effect).
        knots = np.empty((cuts.shape[1], 2 * len(s.used)))
        for j, t in enumerate(s.used):
            first, stop = blocks[t]
            some = stop > first
            for col, i, exists in ((2 * j, first - 1, some & (first > 0)),
                                   (2 * j + 1, stop - 1, some & (stop < n))):
                i = np.minimum(np.maximum(i, 0), n - 2)
                knots[:, col] = np.where(exists, u[i] + (cut[t] - mf[t, i]) * s.run[t, i], u[0])
        z = np.sort(knots, axis=1)
        # Inserted in increasing order, each knot replaces the trapezoid of the segment it
        # falls in, [previous knot or u[a], u[a + 1]], by two.
        a = np.minimum(np.maximum(np.searchsorted(u, z, "right") - 1, 0), n - 2)
        ua = u[a]
        yz = ya = yb = None
        for t in s.used:
            c = cut[t][:, None]
            vz = np.minimum(c, s.slope[t, a] * (z - ua) + mf[t, a])
            va = np.minimum(c, mf[t, a])
            vb = np.minimum(c, mf[t, a + 1])
            if yz is None:
                yz, ya, yb = vz, va, vb
            else:
                np.maximum(yz, vz, out=yz)
                np.maximum(ya, va, out=ya)
                np.maximum(yb, vb, out=yb)
        z_prev = np.empty_like(z)
        z_prev[:, 0] = -np.inf
        z_prev[:, 1:] = z[:, :-1]
        y_prev = np.empty_like(z)
        y_prev[:, 0] = 0.0
        y_prev[:, 1:] = yz[:, :-1]
        after_prev = z_prev > ua
        xl = np.where(after_prev, z_prev, ua)
        yl = np.where(after_prev, y_prev, ya)
        xr = u[a + 1]
        a1, m1 = _trapezoid(xl, z, yl, yz)
        a2, m2 = _trapezoid(z, xr, yz, yb)
        a0, m0 = _trapezoid(xl, xr, yl, yb)
        area += (a1 + a2 - a0).sum(axis=1)
        moment += (m1 + m2 - m0).sum(axis=1)
        return self._centroid(k, moment, area)

    def _defuzz_matlab(self, k: int, cuts: FloatArray) -> FloatArray:
        """evalfis: clip / max on 101 analytic samples, discrete centroid."""
        x, mf, used = self._matlab_x[k], self._matlab_mf[k], self._groups[k][2]
        y = np.minimum(cuts[0][:, None], mf[used[0]])
        for row in range(1, len(used)):
            np.maximum(y, np.minimum(cuts[row][:, None], mf[used[row]]), out=y)
        return self._centroid(k, y @ x, y.sum(axis=1))

    def _defuzz(self, k: int, cuts: FloatArray) -> FloatArray:
        """Output k for cut levels (its used sets, B samples), in this rule base's convention."""
        if self.convention == "matlab":
            return self._defuzz_matlab(k, cuts)
        return self._defuzz_sampled(k, cuts)

    def _centroid(self, k: int, moment: FloatArray, area: FloatArray) -> FloatArray:
        v = self.outputs[k]
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(area > 0.0, moment / area, 0.5 * (v.lo + v.hi))

    def evaluate(self, e: ArrayLike, de: ArrayLike) -> FuzzyGains:
        """kp, ki, kd for normalised e, de (broadcast; clipped to their universes)."""
        e_a, de_a = np.broadcast_arrays(np.asarray(e, np.float64), np.asarray(de, np.float64))
        shape = e_a.shape
        ef, def_ = e_a.ravel(), de_a.ravel()
        if np.isnan(ef).any() or np.isnan(def_).any():
            raise ValueError("e and de must not be NaN")
        out = np.empty((3, ef.size))
        for start in range(0, ef.size, _CHUNK):
            sl = slice(start, start + _CHUNK)
            w = self._firing(ef[sl], def_[sl])
            for k in range(3):
                out[k, sl] = self._defuzz(k, self._cuts(w, k)[0])
        if shape == ():
            return FuzzyGains(*(float(v[0]) for v in out))
        return FuzzyGains(*(v.reshape(shape) for v in out))

    def lookup_surface(self, cut_steps: int = 64) -> LookupSurface:
        """This FIS precomputed for the control loop; see :class:`LookupSurface`."""
        from .lookup import LookupSurface
        return LookupSurface(self, cut_steps)

    # ---- the scikit-fuzzy twin

    def to_skfuzzy(self) -> Any:
        """The same FIS as a ``skfuzzy.control.ControlSystem`` (skfuzzy convention).

        The MFs are sampled with skfuzzy's own generators. For cross-checks and benchmarks
        only: with 49 rules, ``ControlSystemSimulation.compute()`` takes ~0.15-0.25 s a call
        (it re-orders the rule graph on every call).
        """
        import skfuzzy as fuzz
        from skfuzzy import control as ctrl

        def add_terms(var: Any, fv: FuzzyVariable) -> None:
            for s in fv.sets:
                if s.shape == "trimf":
                    var[s.name] = fuzz.trimf(fv.universe, list(s.params))
                else:
                    var[s.name] = getattr(fuzz, s.shape)(fv.universe, *s.params)

        ants = {}
        for fv in (self.e, self.de):
            ants[fv.name] = ctrl.Antecedent(np.array(fv.universe), fv.name)
            add_terms(ants[fv.name], fv)
        cons = []
        for fv in self.outputs:
            c = ctrl.Consequent(np.array(fv.universe), fv.name, defuzzify_method="centroid")
            add_terms(c, fv)
            cons.append(c)
        rules = []
        for i, de_set in enumerate(self.de.set_names):
            for j, e_set in enumerate(self.e.set_names):
                then = [c[fv.sets[t].name] for c, fv, t in
                        zip(cons, self.outputs, self.consequents[i, j], strict=True)]
                rules.append(ctrl.Rule(ants["e"][e_set] & ants["de"][de_set], then,
                                       label=f"de={de_set} e={e_set}"))
        return ctrl.ControlSystem(rules)
