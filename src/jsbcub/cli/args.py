"""The argument parser every jsbcub command uses, its checked argument types and the
options and helpers several command groups share.

:class:`Parser` (argparse.ArgumentParser; subcommand parsers inherit it):

* a negative number in any float form (``-1e2``, ``-.5``, ``-inf``) is a value, not an
  option (argparse's own matcher knows only ``-1`` and ``-1.5``), so that ``--altitude -1e2``
  reaches the range check;
* a usage error is one line, ``jsbcub fly: error: ... (see jsbcub fly --help)``, exit 2;
* the parsed namespace carries ``command_line``, the command as typed (for provenance).

The types (:func:`altitude`, :func:`airspeed`, ...) reject non-finite and out-of-range
values with the range in the message. :func:`subcommand`, :func:`add_trim_point` and
:func:`command_provenance` are the conventions every command group follows.
"""

from __future__ import annotations

import argparse
import math
import re
import shlex
import sys
from collections.abc import Callable, Sequence
from typing import Any

from ..schema import LIMITS

__all__ = ["Parser", "altitude", "airspeed", "duration", "seed", "int_at_least",
           "add_turbulence", "command_line", "ALTITUDE_RANGE_M", "AIRSPEED_RANGE_MPS",
           "MAX_DURATION_S", "MAX_SEED", "subcommand", "add_trim_point", "command_provenance",
           "add_aircraft", "aircraft_of",
           "add_figure_format", "finite"]

_NEGATIVE_NUMBER = re.compile(
    r"^-(?:(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|inf|infinity|nan)$", re.IGNORECASE)

#: The trim's altitude range (the model's atmosphere and engine data), m, and the airspeeds
#: accepted (this airframe trims at about 8-30 m/s; the trim says why outside that): one
#: definition, jsbcub.schema.LIMITS, for the command line, scenario files and the trim.
ALTITUDE_RANGE_M = tuple(LIMITS["altitude_m"])
AIRSPEED_RANGE_MPS = tuple(LIMITS["airspeed_mps"])
#: Longest flight a command flies, s (a log of 1 h at the logging rate is ~50 MB).
MAX_DURATION_S = 3600.0
#: Largest seed (numpy and the turbulence generators take 32-bit seeds).
MAX_SEED = 2**32 - 1


class Parser(argparse.ArgumentParser):
    """argparse.ArgumentParser with exponent-form negative numbers as values, one-line
    errors and ``namespace.command_line`` (see the module docstring)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")

    def parse_args(self, args: Sequence[str] | None = None,  # type: ignore[override]
                   namespace: argparse.Namespace | None = None) -> argparse.Namespace:
        argv = [str(a) for a in (sys.argv[1:] if args is None else args)]
        ns = super().parse_args(argv, namespace)
        ns.command_line = shlex.join([self.prog, *argv])
        return ns


def command_line(args: argparse.Namespace) -> str | None:
    """The command as typed (None if the namespace was not made by :class:`Parser`)."""
    return getattr(args, "command_line", None)


def _float(text: str, what: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number ({what})") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text} is not a finite number ({what})")
    return v


def finite(what: str) -> Callable[[str], float]:
    """An argparse type: any finite number, `what` naming it in the error."""
    def parse(text: str) -> float:
        return _float(text, what)
    return parse


def altitude(text: str) -> float:
    """Altitude above MSL, m, within :data:`ALTITUDE_RANGE_M`."""
    lo, hi = ALTITUDE_RANGE_M
    v = _float(text, "altitude, m")
    if not lo <= v <= hi:
        raise argparse.ArgumentTypeError(f"{text} m is outside the model's altitude range "
                                         f"{lo:g}..{hi:g} m")
    return v


def airspeed(text: str) -> float:
    """True airspeed, m/s, in (0, 100]."""
    lo, hi = AIRSPEED_RANGE_MPS
    v = _float(text, "airspeed, m/s")
    if not lo < v <= hi:
        raise argparse.ArgumentTypeError(f"{text} m/s: the airspeed must be > {lo:g} and "
                                         f"<= {hi:g} m/s")
    return v


def duration(text: str) -> float:
    """A flight time, s, in (0, :data:`MAX_DURATION_S`]."""
    v = _float(text, "duration, s")
    if not 0.0 < v <= MAX_DURATION_S:
        raise argparse.ArgumentTypeError(f"{text} s: the duration must be > 0 and <= "
                                         f"{MAX_DURATION_S:g} s")
    return v


def int_at_least(lo: int, hi: int | None = None, what: str = "") -> Callable[[str], int]:
    """An integer type in [lo, hi]."""
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer"
                                             + (f" ({what})" if what else "")) from None
        if v < lo or (hi is not None and v > hi):
            rng = f">= {lo}" if hi is None else f"in {lo}..{hi}"
            raise argparse.ArgumentTypeError(f"{text} must be an integer {rng}"
                                             + (f" ({what})" if what else ""))
        return v
    parse.__name__ = "integer"
    return parse


seed = int_at_least(0, MAX_SEED, "seed")


def add_turbulence(p: argparse.ArgumentParser, const: Any, const_doc: str) -> None:
    """``--turbulence [SEED]``, the same on every command: absent, calm air; given,
    MIL-F-8785C moderate Dryden turbulence (W20 = 30 kt) seeded with SEED, or without a
    value with `const` (described by `const_doc`). Sets ``args.turbulence`` (None when
    absent)."""
    p.add_argument("--turbulence", nargs="?", type=seed, const=const, default=None,
                   metavar="SEED",
                   help="fly through MIL-F-8785C moderate Dryden turbulence (W20 = 30 kt) "
                        f"seeded with SEED (0..{MAX_SEED}); without SEED: {const_doc}; "
                        "absent: calm air. Put it after the positional arguments")


def add_figure_format(p: argparse.ArgumentParser) -> None:
    """``--format png|svg|pdf``: the file format of the command's figures (default png).
    Sets ``args.format``."""
    from ..io import FIGURE_FORMATS
    p.add_argument("--format", choices=FIGURE_FORMATS, default="png",
                   help="file format of the figures: " + ", ".join(FIGURE_FORMATS)
                        + " (default png)")


def subcommand(sub: Any, name: str, help_: str, description: str = "") -> argparse.ArgumentParser:
    """A subcommand: `help_` in `jsbcub --help`, help and description in its own --help."""
    return sub.add_parser(name, help=help_, description=(help_[0].upper() + help_[1:]
                                                          + (". " + description
                                                             if description else ".")))


def add_trim_point(p: argparse.ArgumentParser, json_help: str = "print one JSON object (with "
                   "provenance) instead of the table") -> None:
    """``--airspeed``, ``--altitude`` (the trim point, SI) and ``--json``."""
    p.add_argument("--airspeed", type=airspeed, default=15.0,
                   help="true airspeed of the trim point, m/s (default 15)")
    p.add_argument("--altitude", type=altitude, default=150.0,
                   help="altitude of the trim point above MSL, m (default 150; "
                        f"{ALTITUDE_RANGE_M[0]:g}..{ALTITUDE_RANGE_M[1]:g})")
    p.add_argument("--json", action="store_true", help=json_help)


def add_aircraft(p: argparse.ArgumentParser) -> None:
    """``--aircraft NAME``: the aircraft folder flown (default j3cub). Checked by the
    command with :func:`jsbcub.resources.check_aircraft` (unknown name: exit 2, naming the
    available aircraft), not here, so that --help lists none."""
    p.add_argument("--aircraft", default="j3cub", metavar="NAME",
                   help="aircraft under aircraft/ (default j3cub; j3cub_geometry is the "
                        "geometry twin)")


def aircraft_of(args: argparse.Namespace) -> str:
    """The checked ``--aircraft`` of `args` (j3cub when the command has none)."""
    from ..resources import check_aircraft
    return check_aircraft(getattr(args, "aircraft", None) or "j3cub")


def command_provenance(args: argparse.Namespace, **kw: Any) -> dict:
    """The provenance object of this command (jsbcub.provenance), its command line."""
    from ..provenance import provenance
    return provenance(command=command_line(args), **kw)
