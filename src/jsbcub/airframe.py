"""The J3-Cub airframe data: one TOML file rendered into the JSBSim aircraft XML.

`aircraft/j3cub/coefficients.toml` is the single source of the geometry (thesis Table 2.1
plus documented estimates) and of every aerodynamic coefficient (estimate, method, flown
value, physical range). :func:`render_aircraft_xml` writes `j3cub.xml` from it and
:func:`render_coefficient_table` the table of `aircraft/j3cub/README.md`, so the XML that
JSBSim flies, the README and the ranges the tests enforce cannot drift apart.

Each scalar coefficient becomes a JSBSim property `aero/param/<name>` declared in the
aerodynamics section, so calibration can change it at run time without reloading.
All values are SI and radians; only the XML attributes carry units for JSBSim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .resources import _at_import, aircraft_dir

__all__ = [
    "AIRCRAFT_DIR",
    "Coefficient",
    "AirframeData",
    "load_airframe",
    "lift_table",
    "drag_table",
    "pitch_stall_table",
    "render_aircraft_xml",
    "render_coefficient_table",
    "PARAM_PREFIX",
    "three_point_attitude_rad",
]

AIRCRAFT_DIR = _at_import("aircraft")     # jsbcub.resources; aircraft_dir() at call time
PARAM_PREFIX = "aero/param/"

# Alpha breakpoints of the lift/drag/moment tables, deg: -10..+25 deg with stall and
# post-stall, extended to +/-30 deg so that JSBSim's end-clamping is never reached in flight.
_ALPHA_DEG = (-30, -20, -14, -12, -10, -8, -6, -4, -2, 0, 2, 4, 6, 8, 10, 11, 12, 13, 14,
              15, 16, 18, 20, 22, 25, 30)


@dataclass(frozen=True)
class Coefficient:
    """One aerodynamic coefficient with its provenance and physical range."""

    name: str
    axis: str
    value: float
    estimate: float
    min: float
    max: float
    method: str
    unit: str = "-"

    @property
    def calibrated(self) -> bool:
        """True when the flown value differs from the build-up estimate."""
        return not math.isclose(self.value, self.estimate, rel_tol=1e-9, abs_tol=1e-12)


@dataclass(frozen=True)
class AirframeData:
    """Geometry (SI) and coefficients read from `coefficients.toml`."""

    geometry: dict[str, float]
    coefficients: dict[str, Coefficient]
    gear: dict[str, Any] | None = None      # [gear] of the TOML; None: no landing gear

    def __getitem__(self, name: str) -> float:
        try:
            return self.coefficients[name].value
        except KeyError:
            raise KeyError(f"unknown coefficient {name!r}; known: "
                           f"{', '.join(sorted(self.coefficients))}") from None


def load_airframe(path: Path | None = None, aircraft: str = "j3cub") -> AirframeData:
    """Read the airframe TOML (default `aircraft/<aircraft>/coefficients.toml`)."""
    path = path or aircraft_dir() / aircraft / "coefficients.toml"
    from .schema import CoefficientsFile, read_toml, validate
    raw = read_toml(path, "aircraft coefficients file")
    m = validate(CoefficientsFile, raw, path)   # types, ranges, names: InputError (exit 2)
    coefs = {c.name: Coefficient(**c.model_dump()) for c in m.coefficient}
    return AirframeData(geometry=m.geometry.model_dump(), coefficients=coefs,
                        gear=m.gear.model_dump() if m.gear is not None else None)


def lift_table(a: AirframeData) -> list[tuple[float, float]]:
    """CL over alpha (rad): linear CL0 + CLalpha*alpha, rounded into CLmax at alpha_stall,
    then a post-stall drop; mirrored negative stall at CLmin = -0.6 CLmax."""
    cl0, cla, clmax, a_st = a["CL0"], a["CLalpha"], a["CLmax"], a["alpha_stall"]
    a_lin = (clmax * 0.86 - cl0) / cla      # end of the linear range
    clmin = -0.6 * clmax
    a_neg = (clmin - cl0) / cla             # negative stall
    out = []
    for deg in _ALPHA_DEG:
        al = math.radians(deg)
        if al <= a_neg:
            cl = clmin * (1.0 - 0.3 * min(1.0, (a_neg - al) / math.radians(10)))
        elif al <= a_lin:
            cl = cl0 + cla * al
        elif al <= a_st:
            # quadratic blend from the linear slope at a_lin to zero slope at CLmax
            s = (al - a_lin) / (a_st - a_lin)
            cl_lin_end = cl0 + cla * a_lin
            cl = cl_lin_end + (clmax - cl_lin_end) * (2 * s - s * s)
        else:
            d = math.degrees(al - a_st)
            if d <= 4.0:
                cl = clmax * (1.0 - 0.25 * d / 4.0)
            else:
                cl = clmax * (0.75 - 0.07 * min(1.0, (d - 4.0) / 7.0))
        out.append((al, cl))
    return out


def drag_table(a: AirframeData) -> list[tuple[float, float]]:
    """CD - CD0 over alpha (rad): the parabolic polar's lift-dependent part on the lift
    table, plus separated-flow drag growing past the stall towards flat-plate values.
    CD0 itself is a separate term so that it can be calibrated at run time."""
    k, clmd, a_st = a["CD_k"], a["CL_mindrag"], a["alpha_stall"]
    out = []
    for al, cl in lift_table(a):
        cd = k * (cl - clmd) ** 2
        excess = max(0.0, abs(al) - a_st) if al > 0 else max(0.0, -al - math.radians(12))
        cd += 1.2 * math.sin(excess) ** 2 + 0.6 * excess
        out.append((al, cd))
    return out


def pitch_stall_table(a: AirframeData) -> list[tuple[float, float]]:
    """Post-stall pitching-moment increment (nose down beyond alpha_stall), zero before."""
    a_st = a["alpha_stall"]
    return [(math.radians(d), -0.5 * max(0.0, math.radians(d) - a_st))
            for d in _ALPHA_DEG]


def _table(rows: list[tuple[float, float]], indent: str) -> str:
    return "\n".join(f"{indent}{x:9.5f}  {y:9.5f}" for x, y in rows)


def _param(c: Coefficient) -> str:
    return f'    <property value="{c.value:.6g}">{PARAM_PREFIX}{c.name}</property>'


def _fn(name: str, desc: str, factors: list[str]) -> str:
    body = "\n".join(f"          {f}" for f in factors)
    return (f'      <function name="aero/coefficient/{name}">\n'
            f"        <description>{desc}</description>\n"
            f"        <product>\n{body}\n        </product>\n      </function>")


def _alpha_table_fn(name: str, desc: str, factors: list[str], rows: str) -> str:
    """A coefficient function: the factors times a table over alpha."""
    body = "\n".join(f"          {f}" for f in factors)
    return (f'      <function name="aero/coefficient/{name}">\n'
            f"        <description>{desc}</description>\n"
            f"        <product>\n{body}\n          <table>\n"
            f'            <independentVar lookup="row">aero/alpha-rad</independentVar>\n'
            f"            <tableData>\n{rows}\n            </tableData>\n          </table>\n"
            f"        </product>\n      </function>")


def _p(name: str) -> str:
    return f"<property>{name}</property>"


def _k(name: str) -> str:
    return _p(PARAM_PREFIX + name)


QS = [_p("aero/qbar-psf"), _p("metrics/Sw-sqft")]
QSB = QS + [_p("metrics/bw-ft")]
QSC = QS + [_p("metrics/cbarw-ft")]


_J3CUB_DESCRIPTION = ("Piper J3-Cub quarter-scale UAV (thesis Table 2.1 mass properties,\n"
                      "      component build-up aerodynamics calibrated to the thesis modes)")


def render_aircraft_xml(a: AirframeData, name: str = "j3cub",
                        description: str | None = None) -> str:
    """The complete JSBSim aircraft file for the airframe data: `name` is the
    ``fdm_config`` name (the aircraft folder and file stem), `description` the file header's
    (default: j3cub's). The flight-control system file is ``Systems/j3cub_fcs.xml`` beside
    the XML, the engine ``Engines/gas26cc.xml`` and ``Engines/prop16x10.xml``."""
    description = _J3CUB_DESCRIPTION if description is None else description
    g = a.geometry
    params = "\n".join(_param(c) for c in a.coefficients.values())
    tab = "              "
    lift_rows = _table(lift_table(a), tab)
    drag_rows = _table(drag_table(a), tab)
    cm_rows = _table(pitch_stall_table(a), tab)
    # The lift table holds CL0 + CLalpha*alpha in its linear range; the CL0/CLalpha params are
    # therefore baked into the table (recalibrating them needs a re-render, see calibrate.py).
    lift = [
        _alpha_table_fn("CL_alpha", "Lift due to alpha, with stall and post-stall", QS,
                        lift_rows),
        _fn("CL_q", "Lift due to pitch rate", QS + [_p("aero/ci2vel"),
            _p("aero/q-eff-rad_sec"), _k("CLq")]),
        _fn("CL_alphadot", "Lift due to alpha rate", QS + [_p("aero/ci2vel"),
            _p("aero/alphadot-eff-rad_sec"), _k("CLalphadot")]),
        _fn("CL_de", "Lift due to elevator", QS + [_p("fcs/elevator-pos-rad"), _k("CLde")]),
    ]
    drag = [
        _fn("CD_0", "Zero-lift drag", QS + [_k("CD0")]),
        _alpha_table_fn("CD_alpha", "Lift-dependent drag over alpha (polar on the lift "
                        "table, stall)", QS, drag_rows),
        _fn("CD_de", "Drag due to elevator", QS + [
            "<abs><property>fcs/elevator-pos-rad</property></abs>", _k("CDde")]),
        _fn("CD_beta", "Drag due to sideslip", QS + [
            _p("aero/beta-rad"), _p("aero/beta-rad"), _k("CDbeta2")]),
    ]
    side = [
        _fn("CY_beta", "Side force due to sideslip", QS + [_p("aero/beta-rad"), _k("CYbeta")]),
        _fn("CY_p", "Side force due to roll rate", QS + [_p("aero/bi2vel"),
            _p("aero/p-eff-rad_sec"), _k("CYp")]),
        _fn("CY_r", "Side force due to yaw rate", QS + [_p("aero/bi2vel"),
            _p("aero/r-eff-rad_sec"), _k("CYr")]),
        _fn("CY_dr", "Side force due to rudder", QS + [_p("fcs/rudder-pos-rad"), _k("CYdr")]),
    ]
    roll = [
        _fn("Cl_beta", "Roll due to sideslip", QSB + [_p("aero/beta-rad"), _k("Clbeta")]),
        _fn("Cl_p", "Roll damping", QSB + [_p("aero/bi2vel"),
            _p("aero/p-eff-rad_sec"), _k("Clp")]),
        _fn("Cl_r", "Roll due to yaw rate", QSB + [_p("aero/bi2vel"),
            _p("aero/r-eff-rad_sec"), _k("Clr")]),
        _fn("Cl_da", "Roll due to aileron", QSB + [_p("fcs/aileron-pos-rad"), _k("Clda")]),
        _fn("Cl_dr", "Roll due to rudder", QSB + [_p("fcs/rudder-pos-rad"), _k("Cldr")]),
    ]
    pitch = [
        _fn("Cm_0", "Pitching moment at zero alpha", QSC + [_k("Cm0")]),
        _fn("Cm_alpha", "Pitch stiffness", QSC + [_p("aero/alpha-rad"), _k("Cmalpha")]),
        _alpha_table_fn("Cm_stall", "Nose-down pitch break past the stall", QSC, cm_rows),
        _fn("Cm_q", "Pitch damping", QSC + [_p("aero/ci2vel"),
            _p("aero/q-eff-rad_sec"), _k("Cmq")]),
        _fn("Cm_alphadot", "Pitch due to alpha rate", QSC + [_p("aero/ci2vel"),
            _p("aero/alphadot-eff-rad_sec"), _k("Cmalphadot")]),
        _fn("Cm_de", "Pitch due to elevator", QSC + [_p("fcs/elevator-pos-rad"), _k("Cmde")]),
    ]
    yaw = [
        _fn("Cn_beta", "Weathercock stability", QSB + [_p("aero/beta-rad"), _k("Cnbeta")]),
        _fn("Cn_p", "Yaw due to roll rate", QSB + [_p("aero/bi2vel"),
            _p("aero/p-eff-rad_sec"), _k("Cnp")]),
        _fn("Cn_r", "Yaw damping", QSB + [_p("aero/bi2vel"),
            _p("aero/r-eff-rad_sec"), _k("Cnr")]),
        _fn("Cn_da", "Adverse yaw due to aileron", QSB + [_p("fcs/aileron-pos-rad"),
            _k("Cnda")]),
        _fn("Cn_dr", "Yaw due to rudder", QSB + [_p("fcs/rudder-pos-rad"), _k("Cndr")]),
    ]

    def axis(name: str, fns: list[str]) -> str:
        return f'    <axis name="{name}">\n' + "\n".join(fns) + "\n    </axis>"

    # Body rates relative to the air: JSBSim's p/q/r-aero (which already remove JSBSim's own
    # turbulence rates) minus the rotational gust written by jsbcub's environment models
    # (von Karman/Dryden angular components, wind-shear rates; thesis eqs 2.43-2.45).
    eff = "\n".join(
        f'''    <property value="0.0">atmosphere/ext/{c}-gust-rad_sec</property>
    <function name="aero/{c}-eff-rad_sec">
      <description>{c} relative to the air, incl. rotational gusts</description>
      <difference>
        <property>velocities/{c}-aero-rad_sec</property>
        <property>atmosphere/ext/{c}-gust-rad_sec</property>
      </difference>
    </function>''' for c in "pqr")
    # JSBSim's aero/alphadot-rad_sec is computed from the accelerations of the previous frame,
    # i.e. at the state one step back: flown with it, the short period's damping is off by
    # ~0.02 at 1/240 s. The previous frame's value, copied by the `alphadot_history` system
    # (systems run before the auxiliary model), extrapolates it linearly to the current state:
    # 2 adot(x[n-1]) - adot(x[n-2]) = adot(x[n]) + O(dt^2). At a set state (trim, linearize)
    # both equal adot, so the linear model is unchanged.
    eff += """
    <function name="aero/alphadot-eff-rad_sec">
      <description>alpha rate extrapolated to the current state</description>
      <difference>
        <product> <value>2.0</value> <property>aero/alphadot-rad_sec</property> </product>
        <property>aero/alphadot-prev-rad_sec</property>
      </difference>
    </function>"""
    aero = "\n".join([axis("LIFT", lift), axis("DRAG", drag), axis("SIDE", side),
                      axis("ROLL", roll), axis("PITCH", pitch), axis("YAW", yaw)])
    cgx, cgz = g["cg_x_m"], g["cg_z_m"]
    empty = g["mass_kg"] - g["fuel_kg"]
    return f'''<?xml version="1.0"?>
<!--
  Piper J3-Cub 1/4-scale UAV for jsbcub. GENERATED from coefficients.toml by
  `jsbcub build-aircraft`: edit the TOML, not this file. Provenance of every number in
  README.md beside this file. Mass and inertia: thesis Table 2.1.
-->
<fdm_config name="{name}" version="2.0" release="BETA">
  <fileheader>
    <author>jsbcub developers</author>
    <description>{description}</description>
  </fileheader>

  <metrics>
    <wingarea unit="M2"> {g["wing_area_m2"]} </wingarea>
    <wingspan unit="M"> {g["wing_span_m"]} </wingspan>
    <chord unit="M"> {g["mean_chord_m"]} </chord>
    <htailarea unit="M2"> {g["htail_area_m2"]} </htailarea>
    <htailarm unit="M"> {g["htail_arm_m"]} </htailarm>
    <vtailarea unit="M2"> {g["vtail_area_m2"]} </vtailarea>
    <vtailarm unit="M"> {g["vtail_arm_m"]} </vtailarm>
    <location name="AERORP" unit="M"> <x> {cgx} </x> <y> 0.0 </y> <z> {cgz} </z> </location>
    <location name="EYEPOINT" unit="M"> <x> 0.60 </x> <y> 0.0 </y> <z> 0.10 </z> </location>
    <location name="VRP" unit="M"> <x> {cgx} </x> <y> 0.0 </y> <z> {cgz} </z> </location>
  </metrics>

  <mass_balance>
    <ixx unit="KG*M2"> {g["ixx_kgm2"]} </ixx>
    <iyy unit="KG*M2"> {g["iyy_kgm2"]} </iyy>
    <izz unit="KG*M2"> {g["izz_kgm2"]} </izz>
    <ixz unit="KG*M2"> {g["ixz_kgm2"]} </ixz>
    <ixy unit="KG*M2"> 0.0 </ixy>
    <iyz unit="KG*M2"> 0.0 </iyz>
    <emptywt unit="KG"> {empty:.4f} </emptywt>
    <location name="CG" unit="M"> <x> {cgx} </x> <y> 0.0 </y> <z> {cgz} </z> </location>
  </mass_balance>

{_ground_reactions(a)}

  <propulsion>
    <engine file="gas26cc">
      <feed> 0 </feed>
      <thruster file="prop16x10">
        <location unit="M">
          <x> {g["engine_x_m"]} </x> <y> 0.0 </y> <z> {g["thrust_z_m"]} </z>
        </location>
        <orient unit="DEG"> <roll> 0.0 </roll> <pitch> 0.0 </pitch> <yaw> 0.0 </yaw> </orient>
        <sense> 1 </sense>
        <p_factor> 0.0 </p_factor>
      </thruster>
    </engine>
    <tank type="FUEL">
      <location unit="M"> <x> {cgx} </x> <y> 0.0 </y> <z> {cgz} </z> </location>
      <!-- capacity: twice the fuel plus 10 % of the mass, room for the Monte Carlo's mass
           draws (jsbcub.uncertainty sets the contents; the tank sits at the CG) -->
      <capacity unit="KG"> {2 * g["fuel_kg"] + 0.1 * g["mass_kg"]:.4f} </capacity>
      <contents unit="KG"> {g["fuel_kg"]} </contents>
    </tank>
  </propulsion>

  <system file="jsbcub_autopilot"/>
  <system file="j3cub_fcs"/>
  <system name="alphadot_history">
    <!-- alpha rate of the previous frame, for aero/alphadot-eff-rad_sec -->
    <channel name="alphadot">
      <pure_gain name="alphadot-prev">
        <input>aero/alphadot-rad_sec</input>
        <gain>1.0</gain>
        <output>aero/alphadot-prev-rad_sec</output>
      </pure_gain>
    </channel>
  </system>

  <aerodynamics>
    <!-- Scalar coefficients, SI/radians, rates non-dimensional (see coefficients.toml). -->
{params}

{eff}

{aero}
  </aerodynamics>
</fdm_config>
'''


def _ground_reactions(a: AirframeData) -> str:
    """The <ground_reactions> section: one BOGEY per [[gear.contact]] (structural frame, SI
    attributes), or the empty section JSBSim needs when the aircraft has no gear. In the
    air a contact above the ground adds no force, so trim and linear models are the same
    with and without it."""
    gear = a.gear
    if not gear:
        return ("  <!-- No landing gear (thesis sec. 2.2.1); JSBSim needs the section to "
                "exist. -->\n  <ground_reactions/>")
    rows = []
    for c in gear["contact"]:
        rows.append(f'''    <contact type="BOGEY" name="{c["name"]}">
      <location unit="M"> <x> {c["x_m"]} </x> <y> {c["y_m"]} </y> <z> {c["z_m"]} </z> </location>
      <static_friction> {gear["static_friction"]} </static_friction>
      <dynamic_friction> {gear["dynamic_friction"]} </dynamic_friction>
      <rolling_friction> {gear["rolling_friction"]} </rolling_friction>
      <spring_coeff unit="N/M"> {c["spring_n_per_m"]} </spring_coeff>
      <damping_coeff unit="N/M/SEC"> {c["damping_n_s_per_m"]} </damping_coeff>
      <max_steer unit="DEG"> 0.0 </max_steer>
      <brake_group> {c["brake_group"]} </brake_group>
      <retractable> 0 </retractable>
    </contact>''')
    return ("  <!-- Landing gear: [gear] of coefficients.toml (fixed, no steering; the "
            "contacts carry no\n       force in the air) -->\n  <ground_reactions>\n"
            + "\n".join(rows) + "\n  </ground_reactions>")


def three_point_attitude_rad(a: AirframeData) -> float:
    """Pitch attitude (rad, nose up) at which the main and tail contacts all touch level
    ground, springs uncompressed: the tail contact is the aftmost one, the mains the others
    (their mean x, z)."""
    if not a.gear:
        raise ValueError("the aircraft has no [gear]; valid: an aircraft with gear contacts")
    cs = sorted(a.gear["contact"], key=lambda c: c["x_m"])
    mains, tail = cs[:-1], cs[-1]
    xm = sum(c["x_m"] for c in mains) / len(mains)
    zm = sum(c["z_m"] for c in mains) / len(mains)
    return math.atan2(tail["z_m"] - zm, tail["x_m"] - xm)


def render_coefficient_table(a: AirframeData) -> str:
    """Markdown table of every coefficient: estimate, method, flown value, range; then the
    landing gear's contact points when the aircraft has gear."""
    lines = ["| coefficient | axis | unit | estimate | flown value | calibrated | range | "
             "how it was estimated |",
             "|---|---|---|---|---|---|---|---|"]
    for c in a.coefficients.values():
        lines.append(f"| `{c.name}` | {c.axis} | {c.unit} | {c.estimate:.4g} | {c.value:.4g} | "
                     f"{'yes' if c.calibrated else 'no'} | [{c.min:.4g}, {c.max:.4g}] | "
                     f"{c.method} |")
    gear = a.gear
    if gear:
        lines += ["", f"Landing gear (`[gear]`, rendered into `<ground_reactions>`): friction "
                  f"static {gear['static_friction']:g}, dynamic {gear['dynamic_friction']:g}, "
                  f"rolling {gear['rolling_friction']:g} ({gear['method']}). Three-point "
                  f"attitude {math.degrees(three_point_attitude_rad(a)):.2f} deg.", "",
                  "| contact | x (m) | y (m) | z (m) | spring (N/m) | damping (N s/m) | brake | "
                  "how it was estimated |", "|---|---|---|---|---|---|---|---|"]
        for c in gear["contact"]:
            lines.append(f"| `{c['name']}` | {c['x_m']:g} | {c['y_m']:g} | {c['z_m']:g} | "
                         f"{c['spring_n_per_m']:g} | {c['damping_n_s_per_m']:g} | "
                         f"{c['brake_group']} | {c['method']} |")
    return "\n".join(lines) + "\n"


def update_coefficient_values(values: dict[str, float], path: Path | None = None) -> None:
    """Rewrite the `value = ...` line of the named coefficients in the TOML file (comments
    and layout kept), atomically."""
    import re

    from .io import write_text
    path = path or aircraft_dir() / "j3cub" / "coefficients.toml"
    text = path.read_text()
    blocks = text.split("[[coefficient]]")
    done = set()
    for i, blk in enumerate(blocks[1:], start=1):
        m = re.search(r'^name = "([^"]+)"', blk, flags=re.M)
        if m and m.group(1) in values:
            name = m.group(1)
            blk, n = re.subn(r"^value = .*$", f"value = {values[name]:.6g}", blk, count=1,
                             flags=re.M)
            if n != 1:
                raise ValueError(f"{path}: coefficient {name!r} has no value line")
            blocks[i] = blk
            done.add(name)
    missing = set(values) - done
    if missing:
        raise KeyError(f"{path}: no coefficient named {', '.join(sorted(missing))}")
    write_text(path, "[[coefficient]]".join(blocks))
