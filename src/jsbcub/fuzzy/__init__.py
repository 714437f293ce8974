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

Modules: :mod:`.sets` (membership functions, variables), :mod:`.rulebase` (the rule-base
document: reading and checking it), :mod:`.mamdani` (the engine, :class:`FuzzyPIDRules`),
:mod:`.lookup` (:class:`LookupSurface`).
"""

from ..resources import _at_import
from .lookup import LookupSurface
from .mamdani import CONVENTIONS, FuzzyGains, FuzzyPIDRules
from .rulebase import FORMAT
from .sets import MATLAB_OUTPUT_SAMPLES, MF_SHAPES, FuzzySet, FuzzyVariable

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
