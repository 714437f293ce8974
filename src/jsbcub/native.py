"""The GA's pitch objective with its loops run inside JSBSim (issue 13).

Why: a closed-loop step in Python costs more than the JSBSim step itself. On 2 cores
(``scripts/bench_core.py``) the adapter alone (write the inputs, ``run()``, read the 12
states) is ~0.7 of bare JSBSim, and a fresh instance per evaluation costs about half of the
960 bare steps; so even a controller of zero cost could not bring the objective to half of
JSBSim's rate in Python. Here the pitch PID and its three support loops (roll attitude, yaw
damper, airspeed hold) are JSBSim ``fcs_function`` components of the aircraft's
``Systems/jsbcub_autopilot.xml`` (C++, a channel that runs only while ``ap/enabled`` is
1), and Python only sets their gains, calls ``run()`` and reads theta.

The Python loops stay the reference. The components repeat their arithmetic operation for
operation (:mod:`jsbcub.controllers.pid`, the scalar form of
:class:`~jsbcub.controllers.lti.LTIFilter`), with the numbers taken from the Python
objects themselves, and they see what the Python loop sees: the Python loop computes the
command of step k from the state after step k-1, which acts from the next frame on, so the
channel computes from the attitude and rates stored in the previous frame (``ap/m-*``) and
from the air data of the previous frame (JSBSim runs its systems before FGAuxiliary).
``tests/test_native.py`` flies both and holds them to 1e-9 rad.

Covered: the pitch axis with a ``pid`` controller and the default support loops (the GA's
``tune pitch`` objective). Everything else flies in Python (:func:`supports`).
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from math import isfinite
from typing import Any

import numpy as np

__all__ = ["SYSTEM_FILE", "render_autopilot_system", "supports", "pitch_inside",
           "available", "NativePitchFlight", "fly_native", "reference_values"]

SYSTEM_FILE = "jsbcub_autopilot"
FT = 0.3048

# the PIDs of the channel: name -> (measured signal property, derivative on)
_PIDS = {"pitch": ("ap/m-theta", "measurement"), "roll": ("ap/m-phi", "error"),
         "speed": ("ap/m-airspeed", "error")}
_PID_PARAMS = ("kp", "ki", "kd", "b", "n", "lo", "hi", "tt", "ref")


def _p(name: str) -> str:
    return f"<property>{name}</property>"


def _fn(name: str, body: str, clip: tuple[str, str] | None = None,
        output: str | None = None) -> str:
    c = (f"\n      <clipto> <min>{clip[0]}</min> <max>{clip[1]}</max> </clipto>"
         if clip else "")
    o = f"\n      <output>{output}</output>" if output else ""
    return (f"    <fcs_function name=\"{name}\">\n      <function>{body}</function>{c}{o}\n"
            f"    </fcs_function>\n")


def _diff(a: str, b: str) -> str:
    return f"<difference>{a}{b}</difference>"


def _prod(*a: str) -> str:
    return f"<product>{''.join(a)}</product>"


def _sum(*a: str) -> str:
    return f"<sum>{''.join(a)}</sum>"


def _quot(a: str, b: str) -> str:
    return f"<quotient>{a}{b}</quotient>"


def _sat(x: str, lo: str, hi: str) -> str:
    """``lo if x < lo else hi if x > hi else x`` (jsbcub.controllers.base.saturate, NaN
    passed through as in Python; JSBSim's min/max would drop it)."""
    return (f"<ifthen><lt>{x}{lo}</lt>{lo}<ifthen><gt>{x}{hi}</gt>{hi}{x}</ifthen>"
            "</ifthen>")


def _pid_components(name: str, y: str, derivative_on: str, output: str | None = None
                    ) -> tuple[str, str, str]:
    """One :class:`~jsbcub.controllers.pid.PID` (back-calculation anti-windup) as
    components, in the order of its update, in three parts: the error, the filtered
    derivative (its state; a channel of its own for a support loop, run only when the
    loop's kd is not zero: kd d is then zero whatever d is), and the output ap/<name>-u
    with the integrator."""
    k = f"ap/{name}"
    e = _diff(_p(f"{k}-ref"), _p(y))
    before = _fn(f"{k}-e", e)
    sig = _p(f"{k}-e") if derivative_on == "error" else _prod("<value>-1.0</value>", _p(y))
    # d = (d + n (sig - prev)) / (1 + n dt)
    deriv = _fn(f"{k}-d", _quot(
        _sum(_p(f"{k}-d"), _prod(_p(f"{k}-n"), _diff(sig, _p(f"{k}-prev")))),
        _sum("<value>1.0</value>", _prod(_p(f"{k}-n"), _p("ap/dt")))))
    deriv += _fn(f"{k}-prev", sig)
    # v = kp (b r - y) + ki I + kd d
    after = _fn(f"{k}-v", _sum(
        _prod(_p(f"{k}-kp"), _diff(_prod(_p(f"{k}-b"), _p(f"{k}-ref")), _p(y))),
        _prod(_p(f"{k}-ki"), _p(f"{k}-i")), _prod(_p(f"{k}-kd"), _p(f"{k}-d"))))
    after += _fn(f"{k}-u", _sat(_p(f"{k}-v"), _p(f"{k}-lo"), _p(f"{k}-hi")), output=output)
    # I += dt (e + (u - v) / (ki tt)), only if ki != 0
    after += _fn(f"{k}-i", "<ifthen>" + f"<nq>{_p(f'{k}-ki')}<value>0.0</value></nq>" + _sum(
        _p(f"{k}-i"), _prod(_p("ap/dt"), _sum(_p(f"{k}-e"), _quot(
            _diff(_p(f"{k}-u"), _p(f"{k}-v")), _prod(_p(f"{k}-ki"), _p(f"{k}-tt")))))) +
        _p(f"{k}-i") + "</ifthen>")
    return before, deriv, after


def _channel(name: str, execute: str, body: str) -> str:
    return f"  <channel name=\"{name}\" execute=\"{execute}\">\n{body}  </channel>\n"


def render_autopilot_system() -> str:
    """The text of ``Systems/jsbcub_autopilot.xml``, committed in each aircraft folder
    (tests/test_native.py checks that it is this rendering)."""
    props = ["ap/enabled", "ap/pitch-internal", "ap/dt", "ap/m-theta", "ap/m-phi", "ap/m-p",
             "ap/m-r", "ap/m-airspeed", "ap/roll-kin", "ap/roll-lim", "ap/yaw-a", "ap/yaw-b",
             "ap/yaw-c", "ap/yaw-d", "ap/yaw-lo", "ap/yaw-hi", "ap/yaw-s",
             "ap/roll-derivative", "ap/speed-derivative"]
    for n in _PIDS:
        props += [f"ap/{n}-{q}" for q in _PID_PARAMS + ("d", "prev", "i")]
    head = "\n".join(f"  <property value=\"0.0\">{p}</property>" for p in props)
    # The commands are written straight to the FCS (the Python loop's 0.0 + u differs
    # from u only for u = -0.0, which the FCS's trim sum makes +0.0 either way).
    pitch = "".join(_pid_components("pitch", *_PIDS["pitch"], output="fcs/elevator-cmd-rad"))
    roll_e, roll_d, body = _pid_components("roll", *_PIDS["roll"])
    # airspeed of the previous frame's FGAuxiliary (JSBSim runs the systems before it), m/s
    body += _fn("ap/m-airspeed", _prod(_p("velocities/vt-fps"), f"<value>{FT}</value>"))
    speed_e, speed_d, speed = _pid_components("speed", *_PIDS["speed"],
                                              output="fcs/throttle-cmd-norm")
    body2 = speed
    # roll attitude: aileron = sat(k_p (p_cmd - p), +/- limit)
    # (each saturation reads a property: the expression inside it would be evaluated up to
    # three times, once per comparison and once for the value)
    body2 += _fn("ap/aileron-v", _prod(_p("ap/roll-kin"), _diff(_p("ap/roll-u"), _p("ap/m-p"))))
    body2 += _fn("ap/aileron", _sat(_p("ap/aileron-v"),
                                   _prod("<value>-1.0</value>", _p("ap/roll-lim")),
                                   _p("ap/roll-lim")), output="fcs/aileron-cmd-rad")
    # yaw damper (first-order Tustin filter): y = sat(c s + d x); s = a s + b x
    body2 += _fn("ap/yaw-v", _sum(_prod(_p("ap/yaw-c"), _p("ap/yaw-s")),
                                 _prod(_p("ap/yaw-d"), _p("ap/m-r"))))
    body2 += _fn("ap/yaw-y", _sat(_p("ap/yaw-v"), _p("ap/yaw-lo"), _p("ap/yaw-hi")),
                output="fcs/rudder-cmd-rad")
    body2 += _fn("ap/yaw-s", _sum(_prod(_p("ap/yaw-a"), _p("ap/yaw-s")),
                                 _prod(_p("ap/yaw-b"), _p("ap/m-r"))))
    # the state of this frame, for the next frame's commands
    for m, src in (("theta", "attitude/theta-rad"), ("phi", "attitude/phi-rad"),
                   ("p", "velocities/p-rad_sec"), ("r", "velocities/r-rad_sec")):
        body2 += _fn(f"ap/m-{m}", _p(src))
    return ("<?xml version=\"1.0\"?>\n<!--\n  jsbcub's native autopilot (src/jsbcub/native.py "
            "renders this file; do not edit):\n  the GA pitch objective's PID and support "
            "loops as JSBSim components. The pitch\n  channel runs while ap/pitch-internal "
            "is 1, the support loops while ap/enabled is 1\n  (a support PID's derivative while "
            "ap/<loop>-derivative is 1: its kd is not zero;\n  jsbcub.native switches them "
            "all off after a flight). The Python loops are the\n  reference "
            "(tests/test_native.py).\n-->\n"
            f"<system name=\"{SYSTEM_FILE}\">\n{head}\n"
            + _channel("pitch", "ap/pitch-internal", pitch)
            + _channel("support", "ap/enabled", roll_e)
            + _channel("support-roll-derivative", "ap/roll-derivative", roll_d)
            + _channel("support-roll", "ap/enabled", body + speed_e)
            + _channel("support-speed-derivative", "ap/speed-derivative", speed_d)
            + _channel("support-commands", "ap/enabled", body2)
            + "</system>\n")


def supports(loops: Any) -> bool:
    """True if the Autopilot `loops` has a native form: roll attitude, yaw damper (washout
    or static gain) and airspeed hold, in that order, around any controller on theta (the
    GA's pitch bench). The support loops then run in JSBSim, and so does the pitch
    controller if it is a PID (:func:`pitch_inside`); any other one runs in Python, once
    per frame, on the same numbers the Python loop would give it."""
    from .autopilot import AirspeedHold, RollAttitude, YawDamper
    lps = getattr(loops, "loops", None)
    if not lps or len(lps) != 4:
        return False
    ra, yd, sp, ax = lps
    return (type(ra) is RollAttitude and type(yd) is YawDamper and type(sp) is AirspeedHold
            # jsbcub.axes.AxisLoop by name: that module sits a layer above this one
            and (type(ax).__module__, type(ax).__qualname__) == ("jsbcub.axes", "AxisLoop")
            and ax.axis.name == "pitch" and ax.axis.channel == "elevator"
            and ra.outer.derivative_on == "error" and sp.pid.derivative_on == "error"
            and ra.outer.windup == sp.pid.windup == "back-calculation"
            and yd.filt.num.size <= 2 and yd.filt.den.size <= 2)


def pitch_inside(loops: Any) -> bool:
    """True if the pitch controller of `loops` (:func:`supports`) runs in JSBSim too: a
    PID with the derivative on the measurement and back-calculation anti-windup."""
    from .controllers.pid import PID
    c = loops.loops[3].controller
    return (type(c) is PID and c.derivative_on == "measurement"
            and c.windup == "back-calculation")


class NativePitchFlight:
    """The channel of `sim` (an aircraft with ``Systems/jsbcub_autopilot.xml``) set up from
    the Python `loops` (:func:`supports`) with the references `refs` (theta, phi, airspeed)
    and flown from the state `sim` is at (after :func:`jsbcub.kernel.start_at`)."""

    def __init__(self, sim: Any, loops: Any, refs: dict[str, float]) -> None:
        if not supports(loops):
            raise ValueError("this loop set has no native form (jsbcub.native.supports)")
        self.sim = sim
        ra, yd, sp, ax = loops.loops
        self.inside = pitch_inside(loops)
        self.controller = ax.controller
        self.reference = refs["theta"]
        dt = sim.dt
        x = self.x0 = sim.state()
        air = sim.air_data()
        y0 = {"pitch": float(x[7]), "roll": float(x[6]), "speed": air["airspeed_mps"]}
        w = {"ap/dt": dt, "ap/m-theta": float(x[7]), "ap/m-phi": float(x[6]),
             "ap/m-p": float(x[9]), "ap/m-r": float(x[11]),
             "ap/roll-kin": ra.k_p, "ap/roll-lim": ra.limit}
        pids = [("roll", ra.outer, refs.get("phi", 0.0)),
                ("speed", sp.pid, refs.get("airspeed", sp.trim_airspeed))]
        # a support PID's derivative channel runs only if its kd is not zero (kd d is
        # zero then, whatever d is); switched on with the flight, off after it
        self._switches = {f"ap/{name}-derivative": 0.0 if pid.kd == 0.0 else 1.0
                          for name, pid, _ in pids}
        ax.controller.reset()
        if self.inside:
            pids.insert(0, ("pitch", ax.controller, refs["theta"]))
        for name, pid, ref in pids:
            pid.reset()
            for q in ("kp", "ki", "kd", "b", "n", "lo", "hi", "tt"):
                w[f"ap/{name}-{q}"] = getattr(pid, q)
            w[f"ap/{name}-ref"] = ref
            w[f"ap/{name}-d"] = 0.0
            w[f"ap/{name}-i"] = 0.0
            # the Python PID's first update takes its own signal as the previous one
            w[f"ap/{name}-prev"] = (ref - y0[name]) if pid.derivative_on == "error" \
                else -y0[name]
        f = yd.filt
        f.reset()
        f._discretise(dt)
        a, b, c, d = f._scalar if f._scalar is not None else (0.0, 0.0, 0.0, f._m[3])
        w.update({"ap/yaw-a": a, "ap/yaw-b": b, "ap/yaw-c": c, "ap/yaw-d": d,
                  "ap/yaw-lo": f.lo, "ap/yaw-hi": f.hi, "ap/yaw-s": 0.0})
        for k, v in w.items():
            sim[k] = float(v)

    def fly(self, steps: int, environment: Any = None,
            reference: Callable[[float], float] | None = None,
            reference_values: Sequence[float] | None = None) -> tuple[list[float], bool]:
        """`steps` frames with the channel on: theta after each (rad), and whether the
        flight diverged (theta non-finite, or any state at the end; the list then stops
        at the first non-finite theta). `environment`: as in
        :func:`jsbcub.kernel.run_flight` (``reset`` first, ``apply(sim, t)`` before every
        frame). `reference`: theta's reference at t (rad, absolute; the Python loop's
        ``references(t)["theta"]``, read before each frame), or `reference_values`: its
        value before each of the `steps` frames (evaluated once, not per frame); neither:
        refs["theta"]."""
        sim = self.sim
        dt = sim.dt
        if reference_values is None and reference is not None:
            reference_values = [reference(i * dt) for i in range(steps)]
        if reference_values is not None and len(reference_values) < steps:
            raise ValueError(f"reference_values has {len(reference_values)} values for "
                             f"{steps} frames")
        out: list[float] = []
        apply = None
        if environment is not None:
            environment.reset(sim)
            apply = environment.apply
        sim["ap/enabled"] = 1.0
        sim["ap/pitch-internal"] = 1.0 if self.inside else 0.0
        for k, v in self._switches.items():
            sim[k] = v
        try:
            if self.inside:
                self._fly_inside(steps, apply, out, reference_values)
            else:
                self._fly_outside(steps, apply, out, reference_values)
        except _DivergedError:
            return out, True
        finally:
            sim["ap/enabled"] = 0.0
            sim["ap/pitch-internal"] = 0.0
            for k in self._switches:
                sim[k] = 0.0
            sim._last = None            # the state cache of the Python loop is stale
        x = sim.state()
        return out, not all(isfinite(v) for v in x)

    def _fly_inside(self, steps: int, apply: Any, out: list[float],
                    values: Sequence[float] | None) -> None:
        """The frames with every loop in JSBSim: Python writes ap/pitch-ref where the
        reference changes (the same value the channel would read before every frame),
        calls ``run()`` and reads theta; raises _DivergedError at the first non-finite
        theta (`out` holds the thetas before)."""
        sim = self.sim
        run = sim.fdm.run
        theta = sim.node("attitude/theta-rad").get_double_value
        set_ref = sim.node("ap/pitch-ref").set_double_value
        append = out.append
        dt = sim.dt
        for start, stop, r in _constant_runs(values, steps):
            if r is not None:
                set_ref(r)
            if apply is None:
                for _ in range(start, stop):
                    run()
                    y = theta()
                    if not isfinite(y):
                        raise _DivergedError
                    append(y)
            else:
                for i in range(start, stop):
                    apply(sim, i * dt)
                    run()
                    y = theta()
                    if not isfinite(y):
                        raise _DivergedError
                    append(y)

    def _fly_outside(self, steps: int, apply: Any, out: list[float],
                     values: Sequence[float] | None) -> None:
        """The frames with the pitch controller in Python: its command of frame k from
        theta after frame k-1, written before the frame (what the Python loop does);
        raises _DivergedError at the first non-finite theta (`out` holds the thetas before).
        A controller with a ``stepper()`` (:class:`~jsbcub.controllers.fuzzy_pid.FuzzyPID`)
        is flown through it: its update as one closure, the same numbers."""
        sim = self.sim
        run = sim.fdm.run
        theta = sim.node("attitude/theta-rad").get_double_value
        elevator = sim.node("fcs/elevator-cmd-rad").set_double_value
        stepper = getattr(self.controller, "stepper", None)
        update = stepper() if stepper is not None else self.controller.update
        dt = sim.dt
        append = out.append
        y = float(self.x0[7])
        for start, stop, r in _constant_runs(values, steps):
            ref = self.reference if r is None else r
            for i in range(start, stop):
                if apply is not None:
                    apply(sim, i * dt)
                elevator(0.0 + update(ref, y, dt))
                run()
                y = theta()
                if not isfinite(y):
                    raise _DivergedError
                append(y)


def _constant_runs(values: Sequence[float] | None, steps: int
                   ) -> list[tuple[int, int, float | None]]:
    """The frames 0..steps-1 as runs (start, stop, value) over which `values` holds the
    same bits (a zero's sign counts: -0.0 and 0.0 start different runs); None: one run
    with no value."""
    if values is None:
        return [(0, steps, None)]
    if steps <= 0:
        return []
    v = np.asarray(values[:steps], dtype=np.float64)
    bits = v.view(np.int64)
    edges = [0, *(np.flatnonzero(bits[1:] != bits[:-1]) + 1).tolist(), steps]
    return [(a, b, float(v[a])) for a, b in zip(edges[:-1], edges[1:], strict=True)]


def reference_values(base: float, offset: Callable[[float], float], steps: int,
                     dt: float) -> list[float]:
    """The reference before each of `steps` frames: ``base + offset(k dt)`` (the kernel's
    offset_references at the frame's time)."""
    return [base + offset(i * dt) for i in range(steps)]


class _DivergedError(Exception):
    """Theta went non-finite in a flight with the pitch controller in Python."""


def available(sim: Any) -> bool:
    """True if `sim`'s aircraft carries the native autopilot channel."""
    return bool(sim.has_property("ap/enabled"))


def fly_native(sim: Any, loops: Any, base: dict[str, float], signal: str,
               offset: Callable[[float], float], steps: int, environment: Any = None,
               values: Sequence[float] | None = None) -> tuple[dict[str, Any], bool]:
    """The pitch bench's flight (:func:`supports`) from where `sim` is, as
    :func:`jsbcub.kernel.run_flight` with ``SignalLog`` logs it: references `base` (theta,
    phi, airspeed, ...) with ``offset(t)`` added to `signal`'s (the kernel's
    offset_references), `steps` frames. `values`: :func:`reference_values` of these
    arguments, when the caller keeps them (a pure `offset` flown again). Returns ({"t",
    "reference", "signal"} arrays, row 0 the start, then one row per frame up to a
    divergence; diverged)."""
    b = base[signal]
    refs = dict(base)
    refs[signal] = b + offset(0.0)
    flight = NativePitchFlight(sim, loops, refs)
    dt = sim.dt
    if values is None:
        values = reference_values(b, offset, steps, dt)
    y, diverged = flight.fly(steps, environment, reference_values=values)
    n = len(y) + 1
    t = np.arange(n) * dt
    r = np.empty(n)
    r[0] = b
    r[1:] = values[:n - 1]
    return {"t": t, "reference": r,
            "signal": np.array([float(flight.x0[7])] + y)}, diverged
