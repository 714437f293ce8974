"""Continuous turbulence: Dryden and von Karman forms of MIL-F-8785C / MIL-HDBK-1797.

Outputs and signs
-----------------
`step(dt_s, airspeed_mps)` returns [u_g, v_g, w_g, p_g, q_g, r_g]:

* u_g, v_g, w_g (m/s): air velocity along body x, y, z (the spec takes the along-wind axis
  as body x). Positive w_g is air moving along body +z, down through the wing.
* p_g, q_g, r_g (rad/s): angular velocity of the air in body axes, the rates the airframe
  subtracts from the body rates (aerodynamic rate = body rate - gust rate,
  :meth:`Simulator.set_gust_rates`). For a frozen field flown along body x,
  p_g = dw_g/dy, q_g = -dw_g/dx, r_g = +dv_g/dx (air turning nose-up moves the air at the
  tail down, w(x) = -q x), so
    p_g = sigma_w sqrt(0.8/V) (pi/4b)^(1/6) / (L_w^(1/3) (1 + 4b/(pi V) s)) * white noise,
    q_g = -(s/V) / (1 + 4b/(pi V) s) * w_g,
    r_g = +(s/V) / (1 + 3b/(pi V) s) * v_g,
  b the wing span. MIL-F-8785C writes q_g = +-(...) w_g and r_g = -+(...) v_g; we take the
  lower signs, the ones consistent with rates that are subtracted. The upper signs (used by
  the thesis's shear rates) are these rates negated.

Spectra (MIL-F-8785C sec. 3.7.2; one-sided, over spatial frequency Omega >= 0 in rad/m,
with integral_0^inf Phi dOmega = sigma^2)
-------------------------------------------------------------------------------------
  Dryden:     Phi_u = sigma_u^2 (2 L_u/pi) / (1 + (L_u Omega)^2)
              Phi_v = sigma_v^2 (L_v/pi) (1 + 3 (L_v Omega)^2) / (1 + (L_v Omega)^2)^2  (w alike)
  von Karman: Phi_u = sigma_u^2 (2 L_u/pi) / (1 + (1.339 L_u Omega)^2)^(5/6)
              Phi_v = sigma_v^2 (L_v/pi) (1 + 8/3 (1.339 L_v Omega)^2)
                      / (1 + (1.339 L_v Omega)^2)^(11/6)                            (w alike)
  both:       Phi_p = sigma_w^2/L_w 0.8 (pi L_w/4b)^(1/3) / (1 + (4b Omega/pi)^2),
              Phi_q = Omega^2 Phi_w / (1 + (4b Omega/pi)^2),
              Phi_r = Omega^2 Phi_v / (1 + (3b Omega/pi)^2).
In time, omega = V Omega (rad/s) and Phi(omega) = Phi(Omega)/V, one-sided per rad/s; a
one-sided Welch estimate per Hz compares as S(f) = 2 pi Phi(omega = 2 pi f).
:func:`dryden_psd` and :func:`von_karman_psd` return these in time (rad/s).

Von Karman shaping filters (rational fits, issue 12)
  H(s) = prod_k (1 + s/z_k) / prod_k (1 + s/p_k),  s = L d/dx (unit DC gain),
poles/zeros fitted once offline (least squares on the dB error over 1e-3 <= L Omega <= 1e5)
to the normalised forms 1/(1 + (1.339 L Omega)^2)^(5/6) (u: 8 poles) and
(1 + 8/3 (1.339 L Omega)^2)/(1 + (1.339 L Omega)^2)^(11/6) (v, w: 9 poles); the values are
VonKarman._U and VonKarman._VW. |H|^2 is within 0.06 dB of the forms over that range and
their variance within 0.1 % of sigma^2 (q_g, r_g 0.2 %), so the -5/3 tail the rate gusts
live on is kept (the MIL-HDBK-1797 2nd/3rd-order forms read 5 dB low at 50 rad/s and
q_g, r_g sigma 20-38 % low). Realised as cascades of lead-lag sections (well conditioned
over the 5 decades) and stepped in modal form (VonKarman._discretise). Dryden's filters
are exact: sigma sqrt(2L/(pi V))/(1 + T s) and sigma sqrt(L/(pi V))(1 + sqrt3 T s)/(1 + T s)^2.

Low-altitude parameters (MIL-F-8785C sec. 3.7.2.3, h below 1000 ft, h and L in ft)
---------------------------------------------------------------------------------
  L_w = h,  L_u = L_v = h / (0.177 + 0.000823 h)^1.2,
  sigma_w = 0.1 W20,  sigma_u / sigma_w = sigma_v / sigma_w = 1 / (0.177 + 0.000823 h)^0.4,
W20 the wind speed 20 ft above ground (any speed unit; m/s here). h is clipped below at
10 ft (as JSBSim does); above 1000 ft the model is refused (the medium/high-altitude model
needs the probability-of-exceedance tables). Results are converted to m.

Discretisation (frozen field, exact)
------------------------------------
Taylor's frozen-field hypothesis makes the filters functions of the distance flown through
the air, x (s/V = d/dx, T s = L d/dx): they are realised once in x, independent of
airspeed, and each step advances them by dx = V dt with the exact discretisation of the
continuous stochastic system driven by white noise of one-sided PSD 1 per rad/m
(E[n(x) n(x')] = pi delta(x - x')):
  z_k+1 = Phi z_k + S n_k,  Phi = exp(A dx),  S S^T = Qd = P - Phi P Phi^T,  n_k ~ N(0, I),
P the stationary covariance (A P + P A^T + pi B B^T = 0). This is the limit of
band-limited white noise of variance pi/dx held over each step, without its O(dx) error:
the samples are exact samples of the continuous process at any step, and a changing
airspeed only changes dx (recomputed each step, cached while it repeats). The initial
state is drawn from P, so the turbulence is stationary from the first sample.

Noise: numpy Generator(PCG64(seed)); the same seed gives a bit-identical sequence for the
same sequence of steps; :meth:`reset` restarts it.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from scipy import linalg, signal
from scipy.linalg.lapack import dpstrf as _dpstrf

from ..sim import FT
from ._check import check_keys, finite, non_negative, positive

if TYPE_CHECKING:
    from ..sim import Simulator

__all__ = ["TurbulenceParams", "ContinuousTurbulence", "Dryden", "VonKarman", "JSBSimDryden",
           "dryden_psd", "von_karman_psd", "turbulence_from_dict", "TURBULENCE_MODELS",
           "J3CUB_SPAN_M", "VK_SCALE"]

J3CUB_SPAN_M = 2.68          # wing span b of the quarter-scale Cub (aircraft/j3cub)
VK_SCALE = 1.339             # von Karman constant a = 1.339 of the spectra
TURBULENCE_MODELS = ("dryden", "von_karman", "jsbsim_milspec", "jsbsim_tustin", "none")
OUTPUTS = ("u_g", "v_g", "w_g", "p_g", "q_g", "r_g")
_LOW_ALT_MAX_FT = 1000.0
_LOW_ALT_MIN_FT = 10.0
_K = 16                      # terms of the short-step series (see _discretise)


@dataclass(frozen=True)
class TurbulenceParams:
    """Intensities (m/s) and scale lengths (m) of the three linear components."""

    sigma_u_mps: float
    sigma_v_mps: float
    sigma_w_mps: float
    L_u_m: float
    L_v_m: float
    L_w_m: float

    def __post_init__(self) -> None:
        for name in ("sigma_u_mps", "sigma_v_mps", "sigma_w_mps"):
            object.__setattr__(self, name, non_negative(f"turbulence {name}",
                                                        getattr(self, name)))
        for name in ("L_u_m", "L_v_m", "L_w_m"):
            object.__setattr__(self, name, positive(f"turbulence scale length {name}",
                                                    getattr(self, name)))

    @classmethod
    def low_altitude(cls, w20_mps: float, altitude_m: float) -> TurbulenceParams:
        """MIL-F-8785C low-altitude model (module docstring) from the 20 ft wind (m/s) and
        the altitude above ground (m); ValueError above 1000 ft."""
        w20 = non_negative("turbulence w20_mps", w20_mps)
        h_ft = positive("turbulence altitude_m", altitude_m) / FT
        if h_ft > _LOW_ALT_MAX_FT:
            raise ValueError(f"turbulence altitude_m = {altitude_m!r} is above 1000 ft "
                             f"({_LOW_ALT_MAX_FT * FT:.1f} m), the limit of the low-altitude "
                             "model; give sigma_* and L_* directly")
        h_ft = max(h_ft, _LOW_ALT_MIN_FT)
        k = 0.177 + 0.000823 * h_ft
        sigma_w = 0.1 * w20
        sigma_uv = sigma_w / k**0.4
        l_uv = h_ft / k**1.2 * FT
        return cls(sigma_uv, sigma_uv, sigma_w, l_uv, l_uv, h_ft * FT)

    def to_dict(self) -> dict[str, float]:
        return asdict(self)


# -- spectra -----------------------------------------------------------------------------
def _angular_psd(out: np.ndarray, om: np.ndarray, airspeed: float, p: TurbulenceParams,
                 span: float) -> None:
    """Fill rows p, q, r of a (6, n) PSD array from rows v, w (temporal, per rad/s)."""
    big_om = om / airspeed
    out[3] = (p.sigma_w_mps**2 / (airspeed * p.L_w_m) * 0.8
              * (math.pi * p.L_w_m / (4.0 * span)) ** (1.0 / 3.0)
              / (1.0 + (4.0 * span * big_om / math.pi) ** 2))
    out[4] = big_om**2 / (1.0 + (4.0 * span * big_om / math.pi) ** 2) * out[2]
    out[5] = big_om**2 / (1.0 + (3.0 * span * big_om / math.pi) ** 2) * out[1]


def dryden_psd(omega_radps: np.ndarray, airspeed_mps: float, params: TurbulenceParams,
               span_m: float = J3CUB_SPAN_M) -> np.ndarray:
    """Analytic Dryden spectra (6, n) [u, v, w, p, q, r], one-sided per rad/s, at airspeed
    V: (m/s)^2/(rad/s) and (rad/s)^2/(rad/s)."""
    om = np.atleast_1d(np.asarray(omega_radps, dtype=float))
    v = positive("airspeed_mps", airspeed_mps)
    p = params
    out = np.empty((6, om.size))
    x = p.L_u_m * om / v
    out[0] = p.sigma_u_mps**2 * 2.0 * p.L_u_m / (math.pi * v) / (1.0 + x**2)
    for row, sig, ell in ((1, p.sigma_v_mps, p.L_v_m), (2, p.sigma_w_mps, p.L_w_m)):
        x = ell * om / v
        out[row] = sig**2 * ell / (math.pi * v) * (1.0 + 3.0 * x**2) / (1.0 + x**2) ** 2
    _angular_psd(out, om, v, p, span_m)
    return out


def von_karman_psd(omega_radps: np.ndarray, airspeed_mps: float, params: TurbulenceParams,
                   span_m: float = J3CUB_SPAN_M) -> np.ndarray:
    """Analytic (irrational) von Karman spectra (6, n), one-sided per rad/s."""
    om = np.atleast_1d(np.asarray(omega_radps, dtype=float))
    v = positive("airspeed_mps", airspeed_mps)
    p = params
    out = np.empty((6, om.size))
    x2 = (VK_SCALE * p.L_u_m * om / v) ** 2
    out[0] = p.sigma_u_mps**2 * 2.0 * p.L_u_m / (math.pi * v) / (1.0 + x2) ** (5.0 / 6.0)
    for row, sig, ell in ((1, p.sigma_v_mps, p.L_v_m), (2, p.sigma_w_mps, p.L_w_m)):
        x2 = (VK_SCALE * ell * om / v) ** 2
        out[row] = (sig**2 * ell / (math.pi * v) * (1.0 + 8.0 / 3.0 * x2)
                    / (1.0 + x2) ** (11.0 / 6.0))
    _angular_psd(out, om, v, p, span_m)
    return out


# -- linear algebra ----------------------------------------------------------------------
def _expm(m: np.ndarray) -> np.ndarray:
    """exp(m) by scaling and squaring of a 12-term Taylor series (|m/2^s|_1 <= 1/4, error
    < 3e-18 relative); ~20x faster than scipy.linalg.expm for these small matrices."""
    norm = float(np.abs(m).sum(axis=0).max())
    s = max(0, math.ceil(math.log2(norm / 0.25))) if norm > 0.25 else 0
    x = m / 2.0**s
    eye = np.eye(m.shape[0])
    e = eye.copy()
    for k in range(12, 0, -1):          # Horner: I + x/1 (I + x/2 (I + ...))
        e = eye + (x @ e) / k
    for _ in range(s):
        e = e @ e
    return e


def _sqrt_psd(q: np.ndarray) -> np.ndarray:
    """S with S S^T = q for a symmetric positive semi-definite q (rounding negatives
    clipped to zero)."""
    w, u = np.linalg.eigh(0.5 * (q + q.T))
    return u * np.sqrt(np.clip(w, 0.0, None))


def _hilbert_sqrt(k: int) -> np.ndarray:
    """L with L L^T = H, H_ij = 1/(i + j + 1) (i, j = 0..k-1)."""
    i = np.arange(k)
    return _sqrt_psd(1.0 / (i[:, None] + i[None, :] + 1.0))


_HILBERT_SQRT = _hilbert_sqrt(_K)
_POWERS = np.arange(_K, dtype=float)
# Simulators on which JSBSim's turbulence was switched on, with the time it was.
_JSBSIM_TURBULENCE_SINCE: weakref.WeakKeyDictionary[Any, float] = weakref.WeakKeyDictionary()


def _realise(num: tuple[float, ...], den: tuple[float, ...], scale_m: float
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C) in distance x of N(L d/dx)/D(L d/dx), coefficients in ascending powers;
    the state is O(1) (realised in x/L, then scaled)."""
    a, b, c, d = signal.tf2ss(num[::-1], den[::-1])
    if np.any(d != 0.0):
        raise AssertionError("shaping filters must be strictly proper")
    return a / scale_m, b / scale_m, c


def _cascade(poles: tuple[float, ...], zeros: tuple[float, ...], scale_m: float
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C) in distance x of prod(1 + s/z_k) / prod(1 + s/p_k), s = L d/dx, as a
    cascade of unit-DC-gain sections (a lag 1/(1 + s/p_0), then lead-lags
    (1 + s/z_k)/(1 + s/p_k+1)): bidiagonal and well conditioned over the decades the
    poles span, where a companion form of the same polynomial would not be."""
    p = sorted(poles)
    z = sorted(zeros)
    if len(z) != len(p) - 1:
        raise AssertionError("cascade needs one zero fewer than poles (strictly proper)")
    n = len(p)
    a = np.zeros((n, n))
    b = np.zeros((n, 1))
    a[0, 0] = -p[0]
    b[0, 0] = p[0]
    y = np.zeros(n)
    y[0] = 1.0
    for k in range(1, n):
        # x_k' = p_k (y_k-1 - x_k); y_k = (p_k/z) y_k-1 + (1 - p_k/z) x_k
        a[k] += p[k] * y
        a[k, k] = -p[k]
        y = (p[k] / z[k - 1]) * y
        y[k] += 1.0 - p[k] / z[k - 1]
    return a / scale_m, b / scale_m, y[None, :]


def _with_rate(a: np.ndarray, b: np.ndarray, c: np.ndarray, tau_m: float, sign: float
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Append rate = sign * D/(1 + tau D) * y to the single-output system (a, b, c), as
    sign (y - z)/tau with dz/dx = (y - z)/tau (no feed-through of the white noise)."""
    n = a.shape[0]
    aa = np.zeros((n + 1, n + 1))
    aa[:n, :n] = a
    aa[n, :n] = c[0] / tau_m
    aa[n, n] = -1.0 / tau_m
    bb = np.vstack([b, [[0.0]]])
    cc = np.zeros((2, n + 1))
    cc[0, :n] = c[0]
    cc[1, :n] = sign * c[0] / tau_m
    cc[1, n] = -sign / tau_m
    return aa, bb, cc


def _check_seed(seed: Any, minimum: int = 0) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < minimum:
        raise ValueError(f"turbulence seed = {seed!r} must be an integer >= {minimum}")
    return int(seed)


# -- continuous turbulence ---------------------------------------------------------------
class ContinuousTurbulence:
    """Shaping-filter turbulence (module docstring); subclasses set the filter forms.

    Give the intensities and scale lengths directly, or use :meth:`low_altitude`. Step it
    standalone with :meth:`step` (or :meth:`sample`), or let :class:`Environment` drive it
    at the aircraft's airspeed.
    """

    model: ClassVar[str] = ""
    _U: ClassVar[tuple[tuple[float, ...], tuple[float, ...]]]
    _VW: ClassVar[tuple[tuple[float, ...], tuple[float, ...]]]
    OUTPUTS: ClassVar[tuple[str, ...]] = OUTPUTS
    KEYS: ClassVar[tuple[str, ...]] = (
        "model", "seed", "span_m", "angular", "w20_mps", "altitude_m", "sigma_u_mps",
        "sigma_v_mps", "sigma_w_mps", "L_u_m", "L_v_m", "L_w_m")

    def __init__(self, sigma_u_mps: float, sigma_v_mps: float, sigma_w_mps: float,
                 L_u_m: float, L_v_m: float, L_w_m: float, *, span_m: float = J3CUB_SPAN_M,
                 seed: int = 0, angular: bool = True) -> None:
        self._setup(span_m, seed, angular)
        self._fixed: TurbulenceParams | None = TurbulenceParams(
            sigma_u_mps, sigma_v_mps, sigma_w_mps, L_u_m, L_v_m, L_w_m)
        self._w20: float | None = None
        self._alt: float | None = None
        self.reset()

    @classmethod
    def low_altitude(cls, w20_mps: float, altitude_m: float | None = None, *,
                     span_m: float = J3CUB_SPAN_M, seed: int = 0, angular: bool = True):
        """Turbulence of the MIL-F-8785C low-altitude model from the 20 ft wind W20 (m/s)
        at `altitude_m` above ground, or, if None, at the aircraft's altitude when the
        flight starts (:meth:`reset` is then given it by :class:`Environment`). The
        parameters stay fixed during a flight."""
        self = cls.__new__(cls)
        self._setup(span_m, seed, angular)
        self._fixed = None
        self._w20 = non_negative("turbulence w20_mps", w20_mps)
        self._alt = None if altitude_m is None else positive("turbulence altitude_m",
                                                             altitude_m)
        if self._alt is not None:
            self.reset()
        return self

    def _setup(self, span_m: float, seed: int, angular: bool) -> None:
        self.span_m = positive("turbulence span_m", span_m)
        self.seed = _check_seed(seed)
        if not isinstance(angular, bool):
            raise ValueError(f"turbulence angular = {angular!r} must be true or false")
        self.angular = angular
        self._params: TurbulenceParams | None = None
        self._z: np.ndarray | None = None
        self._dx: float | None = None

    @staticmethod
    def _chain(form: tuple[tuple[float, ...], tuple[float, ...]], scale_m: float
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C) in distance of a unit shaping filter given as class data."""
        return _realise(*form, scale_m)

    # -- configuration -------------------------------------------------------------------
    @property
    def params(self) -> TurbulenceParams:
        """The intensities and scale lengths in use (resolved at reset for low_altitude
        without an altitude)."""
        if self._params is None:
            raise RuntimeError(f"{type(self).__name__}.low_altitude(altitude_m=None) has no "
                               "parameters until reset(altitude_m) (Environment.reset does it)")
        return self._params

    def describe(self) -> dict[str, Any]:
        """JSON-ready configuration (round-trips through :func:`turbulence_from_dict`)."""
        d: dict[str, Any] = {"model": self.model, "seed": self.seed, "span_m": self.span_m,
                             "angular": self.angular}
        if self._fixed is not None:
            d.update(self._fixed.to_dict())
        else:
            d.update(w20_mps=self._w20, altitude_m=self._alt)
        return d

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.describe().items() if k != "model")
        return f"{type(self).__name__}({args})"

    # -- filters -------------------------------------------------------------------------
    def _build(self, p: TurbulenceParams) -> None:
        b = self.span_m
        # (A, B, C, output rows, gains): unit-gain filters, the gain on the outputs, so that
        # the state and A stay O(1) in 1/L and 1/tau.
        chains = []
        a, bb, c = self._chain(self._U, p.L_u_m)
        chains.append((a, bb, c, (0,), (p.sigma_u_mps * math.sqrt(2.0 * p.L_u_m / math.pi),)))
        for row, rate_row, sig, ell, tau, sign in (
                (1, 5, p.sigma_v_mps, p.L_v_m, 3.0 * b / math.pi, +1.0),
                (2, 4, p.sigma_w_mps, p.L_w_m, 4.0 * b / math.pi, -1.0)):
            a, bb, c = self._chain(self._VW, ell)
            gain = sig * math.sqrt(ell / math.pi)
            if self.angular:
                chains.append((*_with_rate(a, bb, c, tau, sign), (row, rate_row), (gain, gain)))
            else:
                chains.append((a, bb, c, (row,), (gain,)))
        if self.angular:
            tau_p = 4.0 * b / math.pi
            gain = (p.sigma_w_mps * math.sqrt(0.8) * (math.pi / (4.0 * b)) ** (1.0 / 6.0)
                    / p.L_w_m ** (1.0 / 3.0))
            chains.append((np.array([[-1.0 / tau_p]]), np.array([[1.0 / tau_p]]),
                           np.array([[1.0]]), (3,), (gain,)))
        n = sum(ch[0].shape[0] for ch in chains)
        nc = len(chains)
        A = np.zeros((n, n))
        B = np.zeros((n, nc))
        C = np.zeros((6, n))
        i = 0
        for j, (a, bb, c, rows, gains) in enumerate(chains):
            k = a.shape[0]
            A[i:i + k, i:i + k] = a
            B[i:i + k, j] = bb[:, 0]
            for r, (row, g) in enumerate(zip(rows, gains, strict=True)):
                C[row, i:i + k] = g * c[r]
            i += k
        # Diagonal similarity balancing: the companion forms' large entries would otherwise
        # inflate |A|_1 and push in-flight steps off the short-step series.
        _, t = linalg.matrix_balance(A, permute=False, separate=True)
        t = t[0]
        A, B, C = A * (t[None, :] / t[:, None]), B / t[:, None], C * t[None, :]
        self._A, self._B, self._C = A, B, C
        self._P = linalg.solve_continuous_lyapunov(A, -math.pi * B @ B.T)
        self._P = 0.5 * (self._P + self._P.T)
        self._P_sqrt = _sqrt_psd(self._P)
        self._A_norm = float(np.abs(A).sum(axis=0).max())
        # Series form for short steps: A^k/k! and G_k = A^k sqrt(pi) B / k!.
        pw = [np.eye(n)]
        for k in range(1, _K):
            pw.append(pw[-1] @ A / k)
        self._A_pow = np.array(pw).reshape(_K, n * n)                # rows: A^k/k!
        self._G = np.einsum("kij,jc->ick", np.array(pw), math.sqrt(math.pi) * B)  # (n, nc, K)
        self._params = p
        self._dx = None

    def reset(self, altitude_m: float | None = None) -> None:
        """Restart: parameters (low_altitude at `altitude_m` if none was fixed), the RNG
        from the seed, and the state drawn from the stationary distribution."""
        if self._fixed is not None:
            p = self._fixed
        else:
            alt = self._alt if self._alt is not None else altitude_m
            if alt is None:
                raise ValueError("low-altitude turbulence needs an altitude: give altitude_m "
                                 "to low_altitude() or reset(), or start the flight with "
                                 "Environment.reset(sim) / start_in_wind")
            p = TurbulenceParams.low_altitude(self._w20, alt)
        if p != self._params:
            self._build(p)
        self._rng = np.random.Generator(np.random.PCG64(self.seed))
        self._z = self._P_sqrt @ self._rng.standard_normal(self._A.shape[0])

    def _discretise(self, dx: float) -> None:
        """Phi and a noise map W (z+ = Phi z + W n, n ~ N(0, I)) for a step of dx metres.

        Short steps (|A dx|_1 <= 1/2, every in-flight step) use the exact series
            Phi = sum_k A^k dx^k / k!,
            w = int_0^dx e^(A (dx - x)) sqrt(pi) B dW(x) = sum_k G_k I_k,
        with I_k = int_0^dx (dx - x)^k dW(x), Cov(I_j, I_k) = dx^(j+k+1)/(j+k+1): a fixed
        Hilbert matrix H scaled by dx^(k+1/2), so I = D(dx) L_H n with L_H L_H^T = H. The
        16 terms leave < 1e-18 relative error and no factorisation per step. Long steps
        use exp(A dx) by scaling and squaring and W W^T = P - Phi P Phi^T."""
        n = self._A.shape[0]
        if self._A_norm * dx <= 0.5:
            dxp = dx ** _POWERS
            self._Phi = (dxp @ self._A_pow).reshape(n, n)
            self._W = ((self._G * (dxp * math.sqrt(dx))) @ _HILBERT_SQRT).reshape(n, -1)
        else:
            phi = _expm(self._A * dx)
            self._Phi = phi
            self._W = _sqrt_psd(self._P - phi @ self._P @ phi.T)
        self._dx = dx

    def step(self, dt_s: float, airspeed_mps: float) -> np.ndarray:
        """Advance by dt_s at airspeed_mps (distance V dt through the frozen field) and
        return [u_g, v_g, w_g (m/s), p_g, q_g, r_g (rad/s)] in body axes."""
        if self._z is None:
            self.reset()
        if not (dt_s >= 0.0 and airspeed_mps >= 0.0) or not math.isfinite(dt_s * airspeed_mps):
            raise ValueError(f"turbulence step needs dt_s >= 0 and airspeed_mps >= 0, got "
                             f"{dt_s!r}, {airspeed_mps!r}")
        dx = dt_s * airspeed_mps
        if dx > 0.0:
            if dx != self._dx:
                self._discretise(dx)
            self._z = (self._Phi @ self._z
                       + self._W @ self._rng.standard_normal(self._W.shape[1]))
        return self._C @ self._z

    def output(self) -> np.ndarray:
        """The current [u_g, v_g, w_g, p_g, q_g, r_g] without advancing."""
        if self._z is None:
            self.reset()
        return self._C @ self._z

    def sample(self, n_steps: int, dt_s: float, airspeed_mps: float) -> np.ndarray:
        """(n_steps, 6) outputs of n_steps steps at constant airspeed, from the current
        state (call :meth:`reset` first for a fresh, reproducible sequence)."""
        out = np.empty((int(n_steps), 6))
        for k in range(out.shape[0]):
            out[k] = self.step(dt_s, airspeed_mps)
        return out

    # -- spectra -------------------------------------------------------------------------
    def spectrum(self, omega_radps: np.ndarray, airspeed_mps: float) -> np.ndarray:
        """The spec's analytic spectra (6, n), one-sided per rad/s (module docstring)."""
        raise NotImplementedError

    def filter_spectrum(self, omega_radps: np.ndarray, airspeed_mps: float) -> np.ndarray:
        """Spectra (6, n) of the implemented shaping filters, one-sided per rad/s:
        |C (j Omega I - A)^-1 B|^2 / V with Omega = omega / V (rows p, q, r zero when
        angular is off)."""
        om = np.atleast_1d(np.asarray(omega_radps, dtype=float))
        v = positive("airspeed_mps", airspeed_mps)
        if self._params is None:
            _ = self.params                 # raises, naming what is missing
        n = self._A.shape[0]
        out = np.empty((6, om.size))
        for k, w in enumerate(om / v):
            h = self._C @ np.linalg.solve(1j * w * np.eye(n) - self._A, self._B)
            out[:, k] = (np.abs(h) ** 2).sum(axis=1) / v
        return out


class Dryden(ContinuousTurbulence):
    """Dryden turbulence, MIL-F-8785C exact rational filters (module docstring)."""

    model = "dryden"
    _U = ((1.0,), (1.0, 1.0))
    _VW = ((1.0, math.sqrt(3.0)), (1.0, 2.0, 1.0))

    def spectrum(self, omega_radps: np.ndarray, airspeed_mps: float) -> np.ndarray:
        return dryden_psd(omega_radps, airspeed_mps, self.params, self.span_m)


class VonKarman(ContinuousTurbulence):
    """Von Karman turbulence through rational fits of the MIL-F-8785C forms over
    1e-3 <= L Omega <= 1e5 (module docstring: within 0.06 dB there)."""

    model = "von_karman"
    # (poles, zeros) of the unit filters in s = L d/dx (VK_FITS in the module docstring).
    _U = ((0.806104, 2.87435, 14.6902, 76.7501, 401.387, 2099.65, 11030.2, 64180.3),
          (2.21652, 11.1584, 58.2563, 304.658, 1593.53, 8356.2, 46493.7))
    _VW = ((0.569739, 1.08497, 5.14732, 24.5548, 117.476, 562.168, 2690.99, 12953.1,
            69909.7),
           (0.427305, 3.97161, 18.9183, 90.497, 433.056, 2072.71, 9954.2, 51166.9))

    _MODAL_MAX_COND: ClassVar[float] = 1e8

    @staticmethod
    def _chain(form: tuple[tuple[float, ...], tuple[float, ...]], scale_m: float
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return _cascade(*form, scale_m)

    def _build(self, p: TurbulenceParams) -> None:
        super()._build(p)
        # Modal form for the per-step discretisation: A's poles are real and distinct (the
        # cascade's and the rate lags), so A = V diag(lam) V^-1, Phi = V diag(e^lam dx)
        # V^-1 and, in modal coordinates, Qd_ij = pi G_ij (e^((lam_i+lam_j) dx) - 1)
        # / (lam_i + lam_j) with G = (V^-1 B)(V^-1 B)^T: no matrix exponential and no
        # eigendecomposition per step (fast poles make |A dx| >> 1 in flight). Should two
        # poles nearly coincide (V ill-conditioned), the exact general path is kept.
        lam, vec = np.linalg.eig(self._A)
        self._modal = None
        if np.all(np.abs(lam.imag) == 0.0) and np.linalg.cond(vec) < self._MODAL_MAX_COND:
            lam, vec = lam.real, vec.real
            vinv = np.linalg.inv(vec)
            bt = vinv @ self._B
            ssum = lam[:, None] + lam[None, :]
            self._modal = (lam, vec, vinv, math.pi * (bt @ bt.T), ssum)

    def _discretise(self, dx: float) -> None:
        if self._modal is None:
            super()._discretise(dx)
            return
        lam, vec, vinv, g, ssum = self._modal
        self._Phi = (vec * np.exp(lam * dx)) @ vinv
        qm = g * (np.expm1(ssum * dx) / ssum)
        # Pivoted Cholesky: the slow modes' increments are nearly collinear over a short
        # step (qm is semi-definite to rounding); dpstrf stops at its numerical rank.
        c, piv, rank, info = _dpstrf(qm, lower=1)
        if info < 0:
            raise RuntimeError(f"pivoted Cholesky failed (info {info})")
        low = np.tril(c)
        low[:, rank:] = 0.0
        w = np.zeros_like(low)
        w[piv - 1] = low
        self._W = vec @ w
        self._dx = dx

    def spectrum(self, omega_radps: np.ndarray, airspeed_mps: float) -> np.ndarray:
        return von_karman_psd(omega_radps, airspeed_mps, self.params, self.span_m)


class JSBSimDryden:
    """JSBSim's own MIL-F-8785C Dryden turbulence ("milspec", type 3, or "tustin", type 4)
    as a backend: it only configures JSBSim, which then adds its turbulence to the wind
    jsbcub writes (read the total with `Simulator.wind_ned()` and `gust_rates()`).

    Below 1000 ft only `w20_mps` sets the intensity; `severity` (1..7, MIL-F-8785C
    probability-of-exceedance curve) matters above it, and must be >= 1 to switch it on.
    `seed` >= 1 (JSBSim treats 0 like 1). :class:`Environment` enables it after the initial
    condition is set (the Tustin form turns the state to NaN in zero-dt evaluations).
    JSBSim orients its u and v components along its mean-wind direction, not body axes,
    and keeps its filter memories across run_ic: one flight per Simulator (enable() refuses
    a second), and bit-identical repeats need a fresh Simulator with the same seed."""

    KEYS: ClassVar[tuple[str, ...]] = ("model", "w20_mps", "severity", "seed")
    KINDS: ClassVar[tuple[str, ...]] = ("milspec", "tustin")

    def __init__(self, w20_mps: float, *, kind: str = "milspec", severity: int = 3,
                 seed: int = 1) -> None:
        if kind not in self.KINDS:
            raise ValueError(f"unknown JSBSim turbulence kind {kind!r}; valid: "
                             f"{', '.join(self.KINDS)}")
        self.kind = kind
        self.w20_mps = non_negative("turbulence w20_mps", w20_mps)
        if isinstance(severity, bool) or not isinstance(severity, (int, np.integer)) \
                or not 1 <= severity <= 7:
            raise ValueError(f"turbulence severity = {severity!r} must be an integer 1..7")
        self.severity = int(severity)
        self.seed = _check_seed(seed, minimum=1)

    @property
    def model(self) -> str:
        return f"jsbsim_{self.kind}"

    def enable(self, sim: Simulator) -> None:
        """Switch JSBSim's turbulence on, freshly seeded. RuntimeError if this Simulator
        has already flown with JSBSim's turbulence: JSBSim keeps the filter memories
        across run_ic, so that flight's turbulence would carry over (measured: a Tustin
        flight after a Milspec one started in a 10 m/s spurious wind)."""
        t0 = _JSBSIM_TURBULENCE_SINCE.get(sim)
        if t0 is not None and sim.time_s > t0:
            raise RuntimeError("this Simulator has already flown with JSBSim's turbulence, "
                               "whose filter memories survive run_ic; use a fresh Simulator "
                               "for each JSBSimDryden flight")
        sim.set_jsbsim_turbulence(self.kind, self.w20_mps, self.severity, self.seed)
        _JSBSIM_TURBULENCE_SINCE[sim] = sim.time_s

    @staticmethod
    def disable(sim: Simulator) -> None:
        sim.set_jsbsim_turbulence("none")

    def describe(self) -> dict[str, Any]:
        return {"model": self.model, "w20_mps": self.w20_mps, "severity": self.severity,
                "seed": self.seed}

    def __repr__(self) -> str:
        return (f"JSBSimDryden({self.w20_mps!r}, kind={self.kind!r}, "
                f"severity={self.severity!r}, seed={self.seed!r})")


def turbulence_from_dict(d: Mapping[str, Any] | None
                         ) -> ContinuousTurbulence | JSBSimDryden | None:
    """A turbulence model from its :meth:`describe` dict ("model" one of
    TURBULENCE_MODELS; "none" or None gives None). Unknown keys or models, negative
    intensities or scale lengths raise ValueError naming them."""
    if d is None:
        return None
    check_keys("turbulence", d, (*ContinuousTurbulence.KEYS, "severity"), required=("model",))
    model = d["model"]
    if model not in TURBULENCE_MODELS:
        raise ValueError(f"unknown turbulence model {model!r}; valid: "
                         f"{', '.join(TURBULENCE_MODELS)}")
    if model == "none":
        check_keys("turbulence 'none'", d, ("model",))
        return None
    if model.startswith("jsbsim_"):
        check_keys(f"turbulence {model!r}", d, JSBSimDryden.KEYS, required=("w20_mps",))
        kw = {k: v for k, v in d.items() if k != "model"}
        return JSBSimDryden(kind=model[len("jsbsim_"):], **kw)
    check_keys(f"turbulence {model!r}", d, ContinuousTurbulence.KEYS)
    cls = Dryden if model == "dryden" else VonKarman
    common = {k: d[k] for k in ("seed", "span_m", "angular") if k in d}
    direct = [k for k in ("sigma_u_mps", "sigma_v_mps", "sigma_w_mps", "L_u_m", "L_v_m",
                          "L_w_m")]
    given = [k for k in direct if k in d]
    if "w20_mps" in d:
        if given:
            raise ValueError(f"turbulence: give either w20_mps (low-altitude model) or "
                             f"{', '.join(direct)}, not both (got {', '.join(given)})")
        return cls.low_altitude(d["w20_mps"], d.get("altitude_m"), **common)
    if "altitude_m" in d:
        raise ValueError("turbulence altitude_m needs w20_mps (low-altitude model)")
    missing = [k for k in direct if k not in d]
    if missing:
        raise ValueError(f"turbulence {model!r} needs w20_mps or all of {', '.join(direct)};"
                         f" missing {', '.join(missing)}")
    return cls(*(finite(f"turbulence {k}", d[k]) for k in direct), **common)
