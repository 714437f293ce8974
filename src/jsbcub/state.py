"""The one definition of the aircraft state and input vectors (thesis Table 3.1).

State x (12, SI, radians):   [x_N, y_E, z_D, u, v, w, phi, theta, psi, p, q, r]
  x_N, y_E, z_D  position in the local NED frame of the start point, m (z_D = -altitude)
  u, v, w        velocity relative to the ground in body axes, m/s
  phi, theta, psi  Euler angles 3-2-1, rad
  p, q, r        body angular rates, rad/s
Inputs u (4):               [throttle, elevator, aileron, rudder]
  throttle 0..1; surfaces in rad, positive elevator/aileron/rudder giving a negative
  pitching/rolling/yawing moment (thesis sec. 2.3).

Trim, linearization, logging and plotting all index through these tuples. Logged columns
carry their unit in the name (:func:`column_name`): ``theta_rad``, ``u_mps``, ``q_radps``,
``x_n_m``; the throttle, a fraction 0..1, ``throttle_frac``.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Signal", "STATES", "INPUTS", "STATE_NAMES", "INPUT_NAMES", "state_index",
           "input_index", "LONGITUDINAL_STATES", "LONGITUDINAL_INPUTS", "LATERAL_STATES",
           "LATERAL_INPUTS", "UNIT_SUFFIX", "column_name", "STATE_COLUMNS", "INPUT_COLUMNS",
           "AIR_NAMES", "WIND_NAMES"]


@dataclass(frozen=True)
class Signal:
    """A named, unit-carrying element of the state or input vector."""

    name: str
    unit: str
    description: str


STATES: tuple[Signal, ...] = (
    Signal("x_N", "m", "north position"),
    Signal("y_E", "m", "east position"),
    Signal("z_D", "m", "down position (-altitude)"),
    Signal("u", "m/s", "body x velocity"),
    Signal("v", "m/s", "body y velocity"),
    Signal("w", "m/s", "body z velocity"),
    Signal("phi", "rad", "roll angle"),
    Signal("theta", "rad", "pitch angle"),
    Signal("psi", "rad", "yaw angle"),
    Signal("p", "rad/s", "roll rate"),
    Signal("q", "rad/s", "pitch rate"),
    Signal("r", "rad/s", "yaw rate"),
)

INPUTS: tuple[Signal, ...] = (
    Signal("throttle", "-", "throttle 0..1"),
    Signal("elevator", "rad", "elevator, positive gives nose-down moment"),
    Signal("aileron", "rad", "aileron, positive gives left-roll moment"),
    Signal("rudder", "rad", "rudder, positive gives nose-left moment"),
)

STATE_NAMES: tuple[str, ...] = tuple(s.name for s in STATES)
INPUT_NAMES: tuple[str, ...] = tuple(s.name for s in INPUTS)

#: Unit -> the suffix a column name carries (ASCII, no slashes).
UNIT_SUFFIX = {"m": "m", "m/s": "mps", "rad": "rad", "rad/s": "radps", "-": "frac"}


def column_name(sig: Signal) -> str:
    """The log column of a signal: lower-case name and unit suffix (``theta_rad``)."""
    return f"{sig.name.lower()}_{UNIT_SUFFIX[sig.unit]}"


STATE_COLUMNS: tuple[str, ...] = tuple(column_name(s) for s in STATES)
INPUT_COLUMNS: tuple[str, ...] = tuple(column_name(s) for s in INPUTS)

#: Air data logged beside the state (SI): the flight log's and the schema's names.
AIR_NAMES = ("airspeed_mps", "alpha_rad", "beta_rad", "altitude_m", "propeller_rpm",
             "thrust_n")
#: The wind JSBSim applied (NED, m/s) and the rotational gust (body, rad/s).
WIND_NAMES = ("wind_n_mps", "wind_e_mps", "wind_d_mps", "gust_p_radps", "gust_q_radps",
              "gust_r_radps")

LONGITUDINAL_STATES = ("u", "w", "q", "theta")
LONGITUDINAL_INPUTS = ("elevator", "throttle")
LATERAL_STATES = ("v", "p", "r", "phi")
LATERAL_INPUTS = ("aileron", "rudder")


def state_index(name: str) -> int:
    """Index of a state by name; raises KeyError naming the valid states."""
    try:
        return STATE_NAMES.index(name)
    except ValueError:
        raise KeyError(f"unknown state {name!r}; valid: {', '.join(STATE_NAMES)}") from None


def input_index(name: str) -> int:
    """Index of an input by name; raises KeyError naming the valid inputs."""
    try:
        return INPUT_NAMES.index(name)
    except ValueError:
        raise KeyError(f"unknown input {name!r}; valid: {', '.join(INPUT_NAMES)}") from None
