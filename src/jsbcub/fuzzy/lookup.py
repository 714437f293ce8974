"""The fuzzy PID's FIS precomputed for the control loop (:class:`LookupSurface`, see
:mod:`jsbcub.fuzzy`): exact fuzzification and rule firing, a tabulated defuzzifier."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .sets import _CHUNK, FloatArray, FuzzyGains

if TYPE_CHECKING:
    from .mamdani import FuzzyPIDRules

__all__ = ["LookupSurface"]

_REAL = (float, int)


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
        self._ev = self.evaluator()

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
        return FuzzyGains(*self.evaluate_floats(e, de))

    def evaluate_floats(self, e: float, de: float) -> tuple[float, float, float]:
        """(kp, ki, kd) at two Python floats as a plain tuple: :meth:`evaluate`'s scalar
        path, the one the fuzzy PID calls at every step (:meth:`evaluator`'s closure)."""
        return self._ev(e, de)

    def evaluator(self) -> Callable[[float, float], tuple[float, float, float]]:
        """:meth:`evaluate_floats` as a closure with the surface's numbers bound in its
        scope: what a control loop calls at every step."""
        e0, e_scale, e_top, e_last = self._e0, self._e_scale, self._e_top, self._e_last
        de0, de_scale, de_top = self._de0, self._de_scale, self._de_top
        de_last = self._de_last
        seg_e, seg_de, slots = self._seg_e, self._seg_de, self._slots
        m = self.cut_steps
        (p0, p1), (q0, q1), (r0, r1) = self._strides
        t0, t1, t2 = self._flat
        kuhn = _kuhn3
        # kp and kd are often defined alike and fire alike (the thesis's rule base: the
        # same cuts at ~80 % of the inputs): then kd is kp's value, the same function of
        # the same numbers
        kd_like_kp = t2 is t0 and (r0, r1) == (p0, p1)

        def evaluate(e: float, de: float) -> tuple[float, float, float]:
            x = (e - e0) * e_scale
            if 0.0 <= x < e_top:
                i = int(x)
                tx = x - i
            elif x >= e_top:
                i, tx = e_last, 1.0
            elif x < 0.0:
                i, tx = 0, 0.0
            else:
                raise ValueError("e must not be NaN")
            y = (de - de0) * de_scale
            if 0.0 <= y < de_top:
                j = int(y)
                ty = y - j
            elif y >= de_top:
                j, ty = de_last, 1.0
            elif y < 0.0:
                j, ty = 0, 0.0
            else:
                raise ValueError("de must not be NaN")
            c = [0.0] * 9
            live_e = seg_e[i]
            for sd, b0, db in seg_de[j]:
                md = b0 + ty * db
                row = slots[sd]
                for se, a0, da in live_e:
                    me = a0 + tx * da
                    w = me if me < md else md
                    s0, s1, s2 = row[se]
                    if w > c[s0]:
                        c[s0] = w
                    if w > c[s1]:
                        c[s1] = w
                    if w > c[s2]:
                        c[s2] = w
            c0, c1, c2, c6, c7, c8 = c[0], c[1], c[2], c[6], c[7], c[8]
            kp = kuhn(t0, m, p0, p1, c0, c1, c2)
            return (kp, kuhn(t1, m, q0, q1, c[3], c[4], c[5]),
                    kp if kd_like_kp and c6 == c0 and c7 == c1 and c8 == c2
                    else kuhn(t2, m, r0, r1, c6, c7, c8))
        return evaluate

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
