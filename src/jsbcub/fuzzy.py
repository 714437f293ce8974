"""Mamdani fuzzy inference for the fuzzy PID of the thesis (ch. 6: Fig. 6.6, Tables 6.2, 6.3).

The FIS maps the error e(k) = r(k) - y(k) and its change de(k) = e(k) - e(k-1) (thesis
eqs. 6.1, 6.2), already scaled into their normalised universes by the gains K1, K2, to three
normalised PID-gain adjustments kp, ki, kd. How those adjust the PID gains (Fig. 6.11) is the
controller's business, not this module's. The rule base is data,
``controllers/fuzzy_pid_rules.json``; its reading of Table 6.3 is in
``controllers/README_fuzzy.md``.

Operators (thesis Table 6.2, MATLAB's defaults): AND min, OR max, implication min (clip),
aggregation max, centroid defuzzification.

Membership functions, with the MATLAB / scikit-fuzzy formulas: ``trimf [a, b, c]``,
``zmf [a, b]`` (Z-shaped, the left end set) and ``smf [a, b]`` (S-shaped, the right end).

Two discretisation conventions, chosen per rule base with ``convention=``:

``"skfuzzy"`` (default)
    scikit-fuzzy's. Each MF is sampled on its variable's universe (``samples`` points over
    ``universe``); inputs are clipped to their universe and fuzzified by linear interpolation
    of the sampled MFs; each output universe is up-sampled with the points where a sampled MF
    crosses its cut level, and the result is the exact centroid of the piecewise-linear
    aggregate through those points (``skfuzzy.defuzz(x, mu, "centroid")``). skfuzzy's
    ``ControlSystemSimulation`` is an exact oracle for this convention (see the tests).
``"matlab"``
    MATLAB's ``evalfis``. MFs are evaluated analytically at the (clipped) inputs; each output
    aggregate is sampled at 101 points of its range; the result is sum(x mu) / sum(mu).

Inputs outside a universe are clipped to it, as skfuzzy does with ``clip_to_bounds=True``
(for Z/S end sets this is also what analytic evaluation gives). NaN inputs raise ValueError.
Loading checks that every point of each input universe belongs to some set and that the
table is complete, so some rule always fires; should no rule fire anyway (a rule base built
around these checks), the output is the middle of its universe, MATLAB's choice; skfuzzy
raises ``EmptyMembershipError`` there instead.

:class:`FuzzyPIDRules` evaluates batches of any shape (broadcast, numpy, a few microseconds a
sample). :class:`LookupSurface` is the same FIS precomputed for the control loop (exact
fuzzification and rule firing, tabulated defuzzifier, within 1e-3 of the output range; a
plain-Python path for scalars).
"""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any, Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .resources import _at_import, controllers_dir

__all__ = [
    "CONTROLLERS_DIR",
    "CONVENTIONS",
    "FORMAT",
    "MATLAB_OUTPUT_SAMPLES",
    "MF_SHAPES",
    "FuzzyGains",
    "FuzzySet",
    "FuzzyVariable",
    "FuzzyPIDRules",
    "LookupSurface",
]

CONTROLLERS_DIR = _at_import("controllers")     # jsbcub.resources
FORMAT = "jsbcub.fuzzy-pid-rules/1"
CONVENTIONS = ("skfuzzy", "matlab")
MATLAB_OUTPUT_SAMPLES = 101          # evalfis's default NumSamplePoints
MF_SHAPES = {"trimf": 3, "zmf": 2, "smf": 2}   # shape -> number of parameters
INPUTS = ("e", "de")
OUTPUTS = ("kp", "ki", "kd")
_CHUNK = 4096         # samples per block, to bound the memory of huge batches
_TINY = float(np.nextafter(0.0, 1.0))
_REAL = (float, int)

Convention = Literal["skfuzzy", "matlab"]
FloatArray = NDArray[np.float64]


class FuzzyGains(NamedTuple):
    """The three FIS outputs: floats for scalar inputs, arrays of the broadcast shape otherwise."""

    kp: Any
    ki: Any
    kd: Any


# --------------------------------------------------------------------------- sets, variables

@dataclass(frozen=True)
class FuzzySet:
    """One linguistic term: a named membership function with its parameters."""

    name: str
    shape: str
    params: tuple[float, ...]

    def __post_init__(self) -> None:
        where = f"set {self.name!r}"
        if self.shape not in MF_SHAPES:
            raise ValueError(f"{where}: unknown shape {self.shape!r} (known: "
                             f"{', '.join(MF_SHAPES)})")
        if len(self.params) != MF_SHAPES[self.shape]:
            raise ValueError(f"{where}: {self.shape} takes {MF_SHAPES[self.shape]} parameters, "
                             f"got {len(self.params)}")
        p = self.params
        if any(not math.isfinite(v) for v in p):
            raise ValueError(f"{where}: parameters must be finite, got {list(p)}")
        if self.shape == "trimf" and not (p[0] <= p[1] <= p[2] and p[0] < p[2]):
            raise ValueError(f"{where}: trimf needs a <= b <= c and a < c, got {list(p)}")
        if self.shape in ("zmf", "smf") and not p[0] < p[1]:
            raise ValueError(f"{where}: {self.shape} needs a < b, got {list(p)}")

    def __call__(self, x: ArrayLike) -> FloatArray:
        """Membership of `x`, evaluated analytically (any shape)."""
        x = np.asarray(x, dtype=np.float64)
        p = self.params
        if self.shape == "trimf":
            a, b, c = p
            y = np.zeros_like(x)
            if a != b:
                y = np.where((a < x) & (x < b), (x - a) / (b - a), y)
            if b != c:
                y = np.where((b < x) & (x < c), (c - x) / (c - b), y)
            return np.where(x == b, 1.0, y)
        a, b = p
        m = (a + b) / 2.0
        lo = 2.0 * ((x - a) / (b - a)) ** 2          # rising half of an S, from a
        hi = 2.0 * ((x - b) / (b - a)) ** 2          # the same near b
        if self.shape == "zmf":
            return np.where(x <= a, 1.0, np.where(x < m, 1.0 - lo, np.where(x <= b, hi, 0.0)))
        return np.where(x <= a, 0.0, np.where(x < m, lo, np.where(x <= b, 1.0 - hi, 1.0)))

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Where the MF's formula changes (its support is open between these)."""
        return self.params


@dataclass(frozen=True)
class FuzzyVariable:
    """An input or output of the FIS: a universe [lo, hi] sampled at `samples` points, and sets."""

    name: str
    lo: float
    hi: float
    samples: int
    sets: tuple[FuzzySet, ...]
    description: str = ""

    @property
    def set_names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.sets)

    def index(self, set_name: str) -> int:
        if set_name not in self.set_names:
            raise ValueError(f"{self.name} has no set {set_name!r} (sets: "
                             f"{', '.join(self.set_names)})")
        return self.set_names.index(set_name)

    @cached_property
    def universe(self) -> FloatArray:
        """The sampled universe, as skfuzzy's Antecedent / Consequent would hold it."""
        u = np.linspace(self.lo, self.hi, self.samples)
        u.flags.writeable = False
        return u

    @cached_property
    def sampled(self) -> FloatArray:
        """(sets, samples): each MF sampled on :attr:`universe`."""
        m = np.stack([s(self.universe) for s in self.sets])
        m.flags.writeable = False
        return m

    def membership(self, x: ArrayLike, analytic: bool = False) -> FloatArray:
        """(sets, *shape of x): memberships of `x` clipped to the universe."""
        x = np.clip(np.asarray(x, dtype=np.float64), self.lo, self.hi)
        if analytic:
            return np.stack([s(x) for s in self.sets])
        u = self.universe
        return np.stack([np.interp(x, u, m, left=0.0, right=0.0) for m in self.sampled])


# --------------------------------------------------------------------------- validation

def _check_fields(obj: Any, where: str, required: Sequence[str],
                  optional: Sequence[str] = ()) -> Mapping[str, Any]:
    if not isinstance(obj, Mapping):
        raise ValueError(f"{where}: expected an object, got {type(obj).__name__}")
    missing = [k for k in required if k not in obj]
    if missing:
        raise ValueError(f"{where}: missing field(s) {', '.join(missing)}")
    extra = [k for k in obj if k not in required and k not in optional]
    if extra:
        raise ValueError(f"{where}: unknown field(s) {', '.join(map(str, extra))} (allowed: "
                         f"{', '.join([*required, *optional])})")
    return obj


def _number(v: Any, where: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise ValueError(f"{where}: expected a finite number, got {v!r}")
    return float(v)


def _text(v: Any, where: str) -> str:
    if not isinstance(v, str):
        raise ValueError(f"{where}: expected a string, got {type(v).__name__}")
    return v


def _parse_variable(name: str, obj: Any, where: str) -> FuzzyVariable:
    obj = _check_fields(obj, where, ("universe", "samples", "sets"), ("description",))
    uni = obj["universe"]
    if not isinstance(uni, list) or len(uni) != 2:
        raise ValueError(f"{where}.universe: expected [min, max], got {uni!r}")
    lo, hi = (_number(v, f"{where}.universe") for v in uni)
    if not lo < hi:
        raise ValueError(f"{where}.universe: needs min < max, got {uni!r}")
    n = obj["samples"]
    if isinstance(n, bool) or not isinstance(n, int) or n < 3:
        raise ValueError(f"{where}.samples: expected an integer >= 3, got {n!r}")
    sets_obj = obj["sets"]
    if not isinstance(sets_obj, Mapping) or not sets_obj:
        raise ValueError(f"{where}.sets: expected a non-empty object of sets")
    sets = []
    for sname, sobj in sets_obj.items():
        sw = f"{where}.sets.{sname}"
        sobj = _check_fields(sobj, sw, ("shape", "params"))
        params = sobj["params"]
        if not isinstance(params, list):
            raise ValueError(f"{sw}.params: expected a list of numbers, got {params!r}")
        try:
            sets.append(FuzzySet(sname, _text(sobj["shape"], f"{sw}.shape"),
                                 tuple(_number(v, f"{sw}.params") for v in params)))
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None
    var = FuzzyVariable(name, lo, hi, n, tuple(sets),
                        _text(obj.get("description", ""), f"{where}.description"))
    return var


def _check_coverage(var: FuzzyVariable, where: str) -> None:
    """Every point of the universe must belong to some set, in both conventions.

    Sampled: checking the samples suffices (interpolation of non-negative samples is positive
    wherever a neighbouring sample is). Analytic: each MF is positive on an open interval
    between its break points, so the break points and the midpoints between them suffice.
    """
    if not (var.sampled.max(axis=0) > 0.0).all():
        x = var.universe[np.argmin(var.sampled.max(axis=0))]
        raise ValueError(f"{where}: no set covers {x:g} of the sampled universe")
    pts = sorted({var.lo, var.hi, *(b for s in var.sets for b in s.breakpoints
                                    if var.lo < b < var.hi)})
    pts = np.array(pts + [0.5 * (a + b) for a, b in zip(pts[:-1], pts[1:], strict=True)])
    mu = np.stack([s(pts) for s in var.sets]).max(axis=0)
    if not (mu > 0.0).all():
        raise ValueError(f"{where}: no set covers {pts[np.argmin(mu)]:g} of the universe")


def _check_output_sets(var: FuzzyVariable, where: str) -> None:
    x = np.linspace(var.lo, var.hi, MATLAB_OUTPUT_SAMPLES)
    for s, m in zip(var.sets, var.sampled, strict=True):
        if not (m > 0.0).any() or not (s(x) > 0.0).any():
            raise ValueError(f"{where}: set {s.name!r} is empty on the universe")
        p = int(np.argmax(m))
        if (np.diff(m[:p + 1]) < 0.0).any() or (np.diff(m[p:]) > 0.0).any():
            raise ValueError(f"{where}: set {s.name!r} must rise then fall (one peak)")


def _parse(data: Any) -> tuple[dict[str, FuzzyVariable], dict[str, FuzzyVariable],
                               NDArray[np.intp]]:
    """Validate a rule-base document; return inputs, outputs and the consequent table.

    The table is (n_de, n_e, 3) indices into the sets of kp, ki, kd.
    """
    top = _check_fields(data, "rule base",
                        ("format", "name", "provenance", "inputs", "outputs", "rules"),
                        ("description",))
    if top["format"] != FORMAT:
        raise ValueError(f"rule base: format {top['format']!r} is not {FORMAT!r}")
    _text(top["name"], "name")
    _text(top.get("description", ""), "description")
    prov = _check_fields(top["provenance"], "provenance", ("source", "made_by", "date",
                                                          "reading"), ("printed_table",))
    for k in ("source", "made_by", "date"):
        _text(prov[k], f"provenance.{k}")
    for k in ("reading", "printed_table"):
        if k in prov and (not isinstance(prov[k], list)
                          or not all(isinstance(v, str) for v in prov[k])):
            raise ValueError(f"provenance.{k}: expected a list of strings")

    ins = _check_fields(top["inputs"], "inputs", INPUTS)
    outs = _check_fields(top["outputs"], "outputs", OUTPUTS)
    inputs = {k: _parse_variable(k, ins[k], f"inputs.{k}") for k in INPUTS}
    outputs = {k: _parse_variable(k, outs[k], f"outputs.{k}") for k in OUTPUTS}
    for k, v in inputs.items():
        _check_coverage(v, f"inputs.{k}")
    for k, v in outputs.items():
        _check_output_sets(v, f"outputs.{k}")

    rules = _check_fields(top["rules"], "rules", ("rows", "columns", "cell", "table"))
    if sorted(map(repr, (rules["rows"], rules["columns"]))) != sorted(map(repr, INPUTS)):
        raise ValueError(f"rules: rows and columns must be 'de' and 'e' (one each), got "
                         f"{rules['rows']!r}, {rules['columns']!r}")
    cell = rules["cell"]
    if not isinstance(cell, list) or sorted(map(repr, cell)) != sorted(map(repr, OUTPUTS)):
        raise ValueError(f"rules.cell: expected an ordering of {list(OUTPUTS)}, got {cell!r}")
    table = rules["table"]
    if not isinstance(table, Mapping):
        raise ValueError(f"rules.table: expected an object (rows), got {type(table).__name__}")
    rv, cv = inputs[rules["rows"]], inputs[rules["columns"]]
    cons = np.empty((len(inputs["de"].sets), len(inputs["e"].sets), 3), dtype=np.intp)

    def check_keys(obj: Mapping[str, Any], var: FuzzyVariable, where: str) -> None:
        unknown = [k for k in obj if k not in var.set_names]
        if unknown:
            raise ValueError(f"{where}: unknown set(s) {', '.join(unknown)} for "
                             f"{var.name} (sets: {', '.join(var.set_names)})")
        missing = [k for k in var.set_names if k not in obj]
        if missing:
            raise ValueError(f"{where}: has {len(obj)} entries, expected {len(var.sets)} "
                             f"(one per {var.name} set): missing {', '.join(missing)}")

    check_keys(table, rv, "rules.table")
    for rname, row in table.items():
        if not isinstance(row, Mapping):
            raise ValueError(f"rules.table.{rname}: expected an object (cells), got "
                             f"{type(row).__name__}")
        check_keys(row, cv, f"rules.table.{rname}")
        for cname, c in row.items():
            where = f"rules.table[{rv.name}={rname}][{cv.name}={cname}]"
            names = list(c) if isinstance(c, str) else c
            if not isinstance(names, list) or len(names) != 3:
                raise ValueError(f"{where}: expected 3 consequents ({', '.join(cell)}), "
                                 f"got {c!r}")
            idx = {"e": cv.index(cname), "de": rv.index(rname)} if rules["rows"] == "de" \
                else {"e": rv.index(rname), "de": cv.index(cname)}
            for out, sname in zip(cell, names, strict=True):
                var = outputs[out]
                if sname not in var.set_names:
                    raise ValueError(f"{where}: {c!r}: unknown set {sname!r} for {out} "
                                     f"(sets: {', '.join(var.set_names)})")
                cons[idx["de"], idx["e"], OUTPUTS.index(out)] = var.index(sname)
    return inputs, outputs, cons


def _load_json(text: str, where: str) -> Any:
    def no_constants(name: str) -> Any:
        raise ValueError(f"{where}: {name} is not allowed (JSON numbers must be finite)")

    def no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        keys = [k for k, _ in pairs]
        dup = sorted({k for k in keys if keys.count(k) > 1})
        if dup:
            raise ValueError(f"{where}: duplicate key(s) {', '.join(dup)}")
        return dict(pairs)

    try:
        return json.loads(text, parse_constant=no_constants, object_pairs_hook=no_duplicates)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{where}: not valid JSON: {exc}") from None


# --------------------------------------------------------------------------- the engine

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
        inputs, outputs, cons = _parse(data)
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
        from .errors import InputError
        path = Path(path)
        try:         # the rule base's own validator names the key path (InputError: exit 2)
            data = _load_json(path.read_text(encoding="utf-8"), str(path))
        except ValueError as exc:
            raise InputError(str(exc)) from None
        from .schema import FuzzyRulesFile, validate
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


# --------------------------------------------------------------------------- lookup surface

def _kuhn3(t: list[float], m: int, s0: int, s1: int, c0: float, c1: float, c2: float
           ) -> float:
    """Simplex (Kuhn) interpolation at cuts in [0, 1] in a flat (m+2)^3 table (s2 = 1).

    The walk goes from the cube's low corner along the axes in decreasing order of their
    fractions; the table's extra last layer makes a cut of exactly 1 need no branch.
    """
    x0, x1, x2 = c0 * m, c1 * m, c2 * m
    i0, i1, i2 = int(x0), int(x1), int(x2)
    f0, f1, f2 = x0 - i0, x1 - i1, x2 - i2
    k = i0 * s0 + i1 * s1 + i2
    v = t[k]
    if f0 >= f1:
        if f1 >= f2:
            a = k + s0
            b = a + s1
            c = b + 1
            fa, fb, fc = f0, f1, f2
        elif f0 >= f2:
            a = k + s0
            b = a + 1
            c = b + s1
            fa, fb, fc = f0, f2, f1
        else:
            a = k + 1
            b = a + s0
            c = b + s1
            fa, fb, fc = f2, f0, f1
    elif f0 >= f2:
        a = k + s1
        b = a + s0
        c = b + 1
        fa, fb, fc = f1, f0, f2
    elif f1 >= f2:
        a = k + s1
        b = a + 1
        c = b + s0
        fa, fb, fc = f1, f2, f0
    else:
        a = k + 1
        b = a + s1
        c = b + s0
        fa, fb, fc = f2, f1, f0
    va, vb = t[a], t[b]
    return v + fa * (va - v) + fb * (vb - va) + fc * (t[c] - vb)


class LookupSurface:
    """The FIS precomputed for the control loop: kp, ki, kd at (e, de), inputs clipped.

    A bilinear table over (e, de) cannot follow this FIS: its surface has kinks wherever the
    min of two memberships or the max of two rule strengths changes hands, along oblique
    lines at the Z/S end sets, and the steep ones (a far output set starting to fire) cost
    ~1 % of the output range on a 201 x 201 grid. So the kinky part is computed exactly and
    only the smooth part is tabulated:

    1. fuzzification by interpolation on the input samples (exact for the skfuzzy
       convention; for the matlab convention the analytic MFs sampled at `input_samples`),
       only the sets alive on the input's segment;
    2. AND (min) of the at most 2 x 2 live rules and OR (max) into each output set's cut,
       exactly;
    3. the defuzzifier, a smooth function of the cut levels (kp's N, Z, P cuts -> kp),
       tabulated on a (cut_steps + 1)^3 grid and interpolated on the Kuhn simplices of each
       grid cube, whose faces contain the planes c_a = c_b where that function has its own
       kinks. Error ~ 3 (1 / cut_steps)^2 of the output range: < 1e-3 at 64 steps.

    :meth:`evaluate` with two Python floats runs in plain Python (no numpy) and returns
    floats; arrays take a vectorised numpy path. Outputs with at most three used sets.
    """

    def __init__(self, rules: FuzzyPIDRules, cut_steps: int = 64,
                 input_samples: int = 1201) -> None:
        if cut_steps < 2:
            raise ValueError(f"cut_steps must be >= 2, got {cut_steps}")
        self.name = rules.name
        self.convention = rules.convention
        self.cut_steps = m = int(cut_steps)
        analytic = rules.convention == "matlab"
        # fuzzification grids: (universe, sampled MFs) per input
        self._grids = []
        for var in (rules.e, rules.de):
            u = np.linspace(var.lo, var.hi, input_samples) if analytic else var.universe
            mf = np.stack([fs(u) for fs in var.sets]) if analytic else var.sampled
            self._grids.append((u, mf))
        (ue, mfe), (ud, mfd) = self._grids
        self._e0, self._de0 = float(ue[0]), float(ud[0])
        self._e_scale = (ue.size - 1) / float(ue[-1] - ue[0])
        self._de_scale = (ud.size - 1) / float(ud[-1] - ud[0])
        self._e_top, self._de_top = float(ue.size - 1), float(ud.size - 1)
        self._e_last, self._de_last = ue.size - 2, ud.size - 2
        self._seg_e = self._segments(mfe)
        self._seg_de = self._segments(mfd)
        # consequents as slots 3 k + (position of the set among output k's used sets)
        self._groups = rules._groups
        pos = [{t: i for i, t in enumerate(g[2])} for g in self._groups]
        if max(len(g[2]) for g in self._groups) > 3:
            raise ValueError("LookupSurface supports outputs with at most 3 used sets")
        self._slots = [[tuple(3 * k + pos[k][int(t)] for k, t in enumerate(rules.consequents[i, j]))
                        for j in range(len(rules.e.sets))] for i in range(len(rules.de.sets))]
        # defuzzifier tables, shared between outputs defined alike
        grid = np.linspace(0.0, 1.0, m + 1)
        built: dict[tuple[Any, ...], FloatArray] = {}
        tables = []
        for k, (var, g) in enumerate(zip(rules.outputs, self._groups, strict=True)):
            key = (var.lo, var.hi, var.samples, var.sets, g[2])
            if key not in built:
                d = len(g[2])
                cuts = np.stack(np.meshgrid(*[grid] * d, indexing="ij")).reshape(d, -1)
                vals = np.concatenate([rules._defuzz(k, cuts[:, i:i + _CHUNK])
                                       for i in range(0, cuts.shape[1], _CHUNK)])
                # one more layer at cut 1 + 1/m (a copy of cut 1), so that a cut of 1 needs
                # no branch; unused axes (fewer than 3 sets) have two equal layers, cut 0
                vals = np.pad(vals.reshape((m + 1,) * d), [(0, 1)] * d, mode="edge")
                vals = vals.reshape((m + 2,) * d + (1,) * (3 - d))
                built[key] = np.broadcast_to(vals, (m + 2,) * d + (2,) * (3 - d)).copy()
            tables.append(built[key])
        self.tables = tuple(tables)
        for t in self.tables:
            t.flags.writeable = False
        flat = {id(t): t.ravel().tolist() for t in self.tables}
        self._flat = tuple(flat[id(t)] for t in self.tables)
        self._strides = tuple((t.shape[1] * t.shape[2], t.shape[2]) for t in self.tables)

    @staticmethod
    def _segments(mf: FloatArray) -> list[tuple[tuple[int, float, float], ...]]:
        """Per segment of the input grid: (set, membership at its start, rise over it)."""
        alive = (mf[:, :-1] > 0.0) | (mf[:, 1:] > 0.0)
        d = np.diff(mf, axis=1)
        return [tuple((int(s), float(mf[s, i]), float(d[s, i]))
                      for s in np.flatnonzero(alive[:, i])) for i in range(mf.shape[1] - 1)]

    def evaluate(self, e: float | ArrayLike, de: float | ArrayLike) -> FuzzyGains:
        """kp, ki, kd at (e, de): floats for two floats, arrays otherwise."""
        if not (isinstance(e, _REAL) and isinstance(de, _REAL)):
            return self._evaluate_array(e, de)
        x = (e - self._e0) * self._e_scale
        if 0.0 <= x < self._e_top:
            i = int(x)
            tx = x - i
        elif x >= self._e_top:
            i, tx = self._e_last, 1.0
        elif x < 0.0:
            i, tx = 0, 0.0
        else:
            raise ValueError("e must not be NaN")
        y = (de - self._de0) * self._de_scale
        if 0.0 <= y < self._de_top:
            j = int(y)
            ty = y - j
        elif y >= self._de_top:
            j, ty = self._de_last, 1.0
        elif y < 0.0:
            j, ty = 0, 0.0
        else:
            raise ValueError("de must not be NaN")
        c = [0.0] * 9
        mu_e = [(se, a0 + tx * da) for se, a0, da in self._seg_e[i]]
        slots = self._slots
        for sd, b0, db in self._seg_de[j]:
            md = b0 + ty * db
            row = slots[sd]
            for se, me in mu_e:
                w = me if me < md else md
                s0, s1, s2 = row[se]
                if w > c[s0]:
                    c[s0] = w
                if w > c[s1]:
                    c[s1] = w
                if w > c[s2]:
                    c[s2] = w
        m = self.cut_steps
        (p0, p1), (q0, q1), (r0, r1) = self._strides
        t0, t1, t2 = self._flat
        return FuzzyGains(_kuhn3(t0, m, p0, p1, c[0], c[1], c[2]),
                          _kuhn3(t1, m, q0, q1, c[3], c[4], c[5]),
                          _kuhn3(t2, m, r0, r1, c[6], c[7], c[8]))

    def _evaluate_array(self, e: ArrayLike, de: ArrayLike) -> FuzzyGains:
        e_a, de_a = np.broadcast_arrays(np.asarray(e, np.float64), np.asarray(de, np.float64))
        shape = e_a.shape
        if np.isnan(e_a).any() or np.isnan(de_a).any():
            raise ValueError("e and de must not be NaN")
        mus = [np.stack([np.interp(np.clip(x.ravel(), u[0], u[-1]), u, f) for f in mf])
               for x, (u, mf) in zip((e_a, de_a), self._grids, strict=True)]
        w = np.minimum(mus[1][:, None, :], mus[0][None, :, :]).reshape(-1, e_a.size)
        m = self.cut_steps
        out = []
        for (order, starts, used), table in zip(self._groups, self.tables, strict=True):
            cuts = np.zeros((3, e_a.size))
            cuts[:len(used)] = np.maximum.reduceat(w[order], starts, axis=0)
            x = cuts * m
            idx = x.astype(np.intp)
            f = x - idx
            walk = np.argsort(-f, axis=0, kind="stable")
            fs = np.take_along_axis(f, walk, axis=0)
            cols = np.arange(e_a.size)
            v = table[idx[0], idx[1], idx[2]]
            val = v * (1.0 - fs[0])
            for step in range(3):
                idx[walk[step], cols] += 1
                v = table[idx[0], idx[1], idx[2]]
                val += v * (fs[step] - (fs[step + 1] if step < 2 else 0.0))
            out.append(val.reshape(shape))
        if shape == ():
            return FuzzyGains(*(float(v) for v in out))
        return FuzzyGains(*out)
