"""Controller building blocks with one interface (thesis chapter 5).

Every controller is a small object with

    update(reference, measurement, dt) -> output     (SI units, radians)
    reset() -> None

saturating its output and, where it integrates, protected against wind-up. Loops and
autopilots (:mod:`jsbcub.autopilot`) compose them. Adding a controller touches one new
module and one line of the loop registry, :mod:`jsbcub.loops`.
"""

from .base import Controller, Gain
from .lti import LTIFilter, lead_lag, washout
from .pid import PID

__all__ = ["Controller", "Gain", "PID", "LTIFilter", "lead_lag", "washout"]
