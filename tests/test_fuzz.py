"""A fuzz of bad inputs through the command line, in process (``jsbcub.cli.main``).

Each case builds its inputs under ``tmp_path/in`` (a scenario TOML, a gain, tuned,
schedule or ANFIS JSON, aircraft data in a ``JSBCUB_DATA`` folder, a GA checkpoint, or just
arguments) and runs one command with ``--out tmp_path/out`` where the command has one. For
every case: the exit code is 2 (bad input) or 3 (a diverged flight), stderr holds exactly
one line that names the file or the key (or the option), there is no traceback, nothing is
written outside ``--out`` (the listing of ``tmp_path`` and of the repository's data folders
is the same before and after), and a refused resume leaves the checkpoint byte-identical.

Families: cli, paths, scenario, json (gain, tuned, schedule, ANFIS files), aircraft,
checkpoint, divergence. All cases run under the ``slow`` marker; an evenly spread subset
(:data:`FAST`, about 40) is unmarked. ``python tests/test_fuzz.py`` prints the counts.
"""

from __future__ import annotations

import copy
import json
import math
import os
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

REPO = Path(__file__).resolve().parents[1]
SCEN = REPO / "scripts" / "scenarios"
CTRL = REPO / "controllers"
WATCHED = (REPO / "controllers", REPO / "aircraft", REPO / "scripts" / "scenarios")
DELETE = object()
FAST_TARGET = 40


@dataclass(frozen=True)
class Case:
    family: str
    name: str
    make: Callable[[Path], tuple[list[str], tuple[str, ...]]]
    """Builds the inputs under the given folder; returns argv and the strings of which the
    message must contain at least one (the file, the key or the option)."""
    codes: tuple[int, ...] = (2,)
    data: bool = False          # JSBCUB_DATA points at <tmp>/in/data (make builds it)
    diverge: bool = False       # the simulator diverges 0.2 s into the flight
    checkpoint: bool = False    # <tmp>/in/run/ga_checkpoint.json must be left unchanged

    @property
    def id(self) -> str:
        return f"{self.family}-{self.name}"


# -- writing inputs ------------------------------------------------------------------------------
def toml_dumps(d: dict[str, Any]) -> str:
    """TOML text of a dict (tables, arrays of tables, nan/inf floats); DELETE drops a key."""
    out: list[str] = []

    def scalar(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, int):
            return str(v)
        if isinstance(v, float):
            if math.isnan(v):
                return "nan"
            if math.isinf(v):
                return "inf" if v > 0 else "-inf"
            return repr(v)
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list):
            return "[" + ", ".join(scalar(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{" + ", ".join(f"{json.dumps(k)} = {scalar(x)}" for k, x in v.items()) + "}"
        raise TypeError(v)

    def table(prefix: str, t: dict[str, Any]) -> None:
        subs, arrays = [], []
        for k, v in t.items():
            if v is DELETE:
                continue
            if isinstance(v, dict) and v:
                subs.append((k, v))
            elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
                arrays.append((k, v))
            else:
                out.append(f"{json.dumps(k)} = {scalar(v)}")
        for k, v in subs:
            name = f"{prefix}.{json.dumps(k)}" if prefix else json.dumps(k)
            out.append(f"\n[{name}]")
            table(name, v)
        for k, v in arrays:
            name = f"{prefix}.{json.dumps(k)}" if prefix else json.dumps(k)
            for item in v:
                out.append(f"\n[[{name}]]")
                table(name, item)

    table("", d)
    return "\n".join(out) + "\n"


def put(doc: Any, path: tuple, value: Any) -> Any:
    """A deep copy of `doc` with `path` set to `value` (DELETE removes it)."""
    doc = copy.deepcopy(doc)
    cur = doc
    for k in path[:-1]:
        cur = cur[k]
    if value is DELETE:
        del cur[path[-1]]
    else:
        cur[path[-1]] = value
    return doc


def dotted(path: tuple) -> str:
    s = ""
    for p in path:
        s += f"[{p}]" if isinstance(p, int) else ("." if s else "") + str(p)
    return s


BASE_SCENARIO: dict[str, Any] = {
    "name": "fuzz", "description": "fuzz base", "duration_s": 0.5, "seed": 1,
    "trim": {"airspeed_mps": 15.0, "altitude_m": 150.0},
    "initial": {"theta_rad": 0.0, "psi_rad": 0.0},
    "controller": {"gains": "classical", "loops": ["pitch_attitude_pid", "airspeed_hold",
                                                   "roll_attitude", "yaw_damper"]},
    "command": [{"signal": "theta", "type": "step", "at_s": 0.0, "value": 0.087}],
    "outputs": {"track": ["theta"]},
}
ENV = {"wind": {"speed_mps": 3.0, "from_rad": 0.5, "down_mps": 0.0},
       "gusts": [{"start_s": 1.0, "amplitude_mps": 2.0, "axis": "w", "length_m": 20.0}],
       "turbulence": {"model": "dryden", "w20_mps": 7.7, "seed": 3, "span_m": 2.68},
       "shear": {"w20_mps": 5.0, "from_rad": 0.0, "z0_m": 0.05}}
BASE_ENV_SCENARIO = BASE_SCENARIO | {"environment": ENV}


def scenario_case(name: str, doc: dict | str | bytes, tokens: tuple[str, ...],
                  cmd: str = "fly", family: str = "scenario") -> Case:
    def make(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
        f = tmp / "in" / "scenario.toml"
        if isinstance(doc, bytes):
            f.write_bytes(doc)
        else:
            f.write_text(doc if isinstance(doc, str) else toml_dumps(doc))
        argv = (["fly", str(f), "--out", str(tmp / "out")] if cmd == "fly" else
                ["anfis", "fly", "pitch", "--scenario", str(f), "--out", str(tmp / "out")])
        return argv, tuple(t.format(file=f) for t in tokens)
    return Case(family, name, make)


def argv_case(family: str, name: str, argv: list[str], tokens: tuple[str, ...],
              codes: tuple[int, ...] = (2,)) -> Case:
    def make(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
        sub = {"{out}": str(tmp / "out"), "{in}": str(tmp / "in")}
        a = [sub.get(x, x).replace("{in}", str(tmp / "in")).replace("{out}", str(tmp / "out"))
             for x in argv]
        return a, tuple(t.replace("{in}", str(tmp / "in")) for t in tokens)
    return Case(family, name, make, codes)


# -- families --------------------------------------------------------------------------------
BAD_NUMBERS = (("string", "15"), ("bool", True), ("list", [1.0]), ("table", {"a": 1}),
               ("nan", math.nan), ("inf", math.inf), ("-inf", -math.inf), ("1e308", 1e308),
               ("-1e308", -1e308))


def scenario_cases() -> list[Case]:
    cases: list[Case] = []
    numeric = [(BASE_SCENARIO, p) for p in (
        ("duration_s",), ("seed",), ("trim", "airspeed_mps"), ("trim", "altitude_m"),
        ("initial", "theta_rad"), ("initial", "psi_rad"), ("command", 0, "at_s"),
        ("command", 0, "value"))]
    numeric += [(BASE_ENV_SCENARIO, p) for p in (
        ("environment", "wind", "speed_mps"), ("environment", "wind", "from_rad"),
        ("environment", "gusts", 0, "amplitude_mps"), ("environment", "gusts", 0, "length_m"),
        ("environment", "turbulence", "w20_mps"), ("environment", "turbulence", "seed"),
        ("environment", "shear", "w20_mps"), ("environment", "shear", "z0_m"))]
    for base, path in numeric:
        for tag, value in BAD_NUMBERS:
            # a range check across keys names the table ("command[0]: value = ...")
            cases.append(scenario_case(f"{dotted(path)}={tag}", put(base, path, value),
                                       (dotted(path), f"{dotted(path[:-1])}: {path[-1]}")))
    for path in ((), ("trim",), ("initial",), ("controller",), ("outputs",), ("command", 0)):
        where = dotted((*path, "bogus"))
        cases.append(scenario_case(f"unknown-{where}", put(BASE_SCENARIO, (*path, "bogus"), 1),
                                   (where,)))
    for path in (("environment", "bogus"), ("environment", "wind", "bogus"),
                 ("environment", "gusts", 0, "bogus"), ("environment", "turbulence", "bogus"),
                 ("environment", "shear", "bogus")):
        cases.append(scenario_case(f"unknown-{dotted(path)}", put(BASE_ENV_SCENARIO, path, 1),
                                   (dotted(path),)))
    for base, path in ((BASE_SCENARIO, ("name",)), (BASE_SCENARIO, ("duration_s",)),
                       (BASE_SCENARIO, ("command", 0, "signal")),
                       (BASE_SCENARIO, ("command", 0, "at_s")),
                       (BASE_SCENARIO, ("command", 0, "type")),
                       (BASE_ENV_SCENARIO, ("environment", "wind", "speed_mps")),
                       (BASE_ENV_SCENARIO, ("environment", "gusts", 0, "start_s")),
                       (BASE_ENV_SCENARIO, ("environment", "turbulence", "model"))):
        cases.append(scenario_case(f"missing-{dotted(path)}", put(base, path, DELETE),
                                   (dotted(path),)))
    for tag, name in (("dotdot-slash", "../../x"), ("dotdot", ".."), ("empty", ""),
                      ("absolute", "/tmp/jsbcub-fuzz-escape"), ("slash", "a/b"),
                      ("hidden", ".hidden"), ("long", "x" * 65), ("backslash", "a\\b"),
                      ("space", "with space"), ("unicode", "ümlaut"), ("nul", "a\u0000b"),
                      ("int", 5), ("bool", True)):
        cases.append(scenario_case(f"name-{tag}", put(BASE_SCENARIO, ("name",), name),
                                   ("name",)))
    for tag, dur in (("1e6", 1e6), ("1e9", 1e9), ("3600.5", 3600.5), ("zero", 0.0),
                     ("negative", -1.0), ("int-huge", 10**12)):
        cases.append(scenario_case(f"duration-{tag}", put(BASE_SCENARIO, ("duration_s",), dur),
                                   ("duration_s",)))
    step = BASE_SCENARIO["command"][0]
    for tag, cmd, token in (
            ("type-zigzag", step | {"type": "zigzag"}, "command[0].type"),
            ("signal-mach", step | {"signal": "mach"}, "command[0].signal"),
            ("theta-3rad", step | {"value": 3.0}, "command[0]"),
            ("altitude-1e4", step | {"signal": "altitude", "value": 1e4}, "command[0]"),
            ("ramp-backwards", {"signal": "theta", "type": "ramp", "start_s": 2.0,
                                "end_s": 1.0, "value": 0.1}, "command[0]"),
            ("doublet-zero-period", {"signal": "phi", "type": "doublet", "start_s": 0.0,
                                     "half_period_s": 0.0, "value": 0.1},
             "command[0].half_period_s"),
            ("waypoints-lengths", {"signal": "theta", "type": "waypoints",
                                   "times_s": [0.0, 1.0], "values": [0.1]}, "command[0]"),
            ("waypoints-backwards", {"signal": "theta", "type": "waypoints",
                                     "times_s": [1.0, 0.0], "values": [0.1, 0.0]},
             "command[0]"),
            ("step-extra-param", step | {"start_s": 1.0}, "command[0].start_s")):
        cases.append(scenario_case(f"command-{tag}", put(BASE_SCENARIO, ("command",), [cmd]),
                                   (token,)))
    cases.append(scenario_case("command-not-tables", put(BASE_SCENARIO, ("command",), 5),
                               ("command",)))
    for tag, path, value, token in (
            ("gains-mine", ("controller", "gains"), "mine", "controller.gains"),
            ("loop-warp", ("controller", "loops"), ["warp_drive"], "warp_drive"),
            ("loops-string", ("controller", "loops"), "pitch_attitude_pid", "controller.loops"),
            ("loops-int", ("controller", "loops"), [1], "controller.loops[0]"),
            ("anfis-nosuch", ("controller", "loops"), ["anfis:nosuch"], "anfis:nosuch"),
            ("track-mach", ("outputs", "track"), ["mach"], "outputs.track[0]"),
            ("decay-zz", ("outputs", "decay"), ["zz"], "zz"),
            ("model-following-yes", ("outputs", "model_following"), "yes",
             "outputs.model_following"),
            ("eigenvector-phugoid", ("initial", "eigenvector"), "phugoid",
             "initial.eigenvector"),
            ("amplitude-negative", ("initial", "amplitude"), -1.0, "initial.amplitude"),
            ("airspeed-offset-100", ("initial", "airspeed_mps"), 100.0, "initial.airspeed_mps"),
            ("trim-table-int", ("trim",), 5, "trim"),
            ("seed-negative", ("seed",), -1, "seed"), ("seed-2^40", ("seed",), 2**40, "seed"),
            ("seed-float", ("seed",), 1.5, "seed")):
        cases.append(scenario_case(tag, put(BASE_SCENARIO, path, value), (token,)))
    env = ("environment",)
    for tag, path, value, token in (
            ("turbulence-kolmogorov", (*env, "turbulence"), {"model": "kolmogorov"},
             "environment.turbulence.model"),
            ("jsbsim-severity-9", (*env, "turbulence"), {"model": "jsbsim_milspec",
                                                         "w20_mps": 7.7, "severity": 9},
             "environment.turbulence.severity"),
            ("gust-both-extents", (*env, "gusts"), [ENV["gusts"][0] | {"duration_s": 1.0}],
             "environment.gusts[0]"),
            ("gust-no-extent", (*env, "gusts"), [{"start_s": 1.0, "amplitude_mps": 2.0}],
             "environment.gusts[0]"),
            ("gust-axis-z", (*env, "gusts", 0, "axis"), "z", "environment.gusts[0].axis"),
            ("gusts-table", (*env, "gusts"), {"start_s": 1.0}, "environment.gusts"),
            ("turbulence-w20-and-sigma", (*env, "turbulence"),
             {"model": "dryden", "w20_mps": 7.7, "sigma_u_mps": 1.0}, "environment"),
            ("turbulence-altitude-alone", (*env, "turbulence"),
             {"model": "dryden", "altitude_m": 100.0}, "environment"),
            ("shear-z0-10m", (*env, "shear", "z0_m"), 10.0, "environment.shear.z0_m"),
            ("wind-1e5", (*env, "wind", "speed_mps"), 1e5, "environment.wind.speed_mps"),
            ("environment-list", env, [1, 2], "environment")):
        cases.append(scenario_case(tag, put(BASE_ENV_SCENARIO, path, value), (token,)))
    good = toml_dumps(BASE_SCENARIO)
    for tag, text in (("unterminated-string", 'name = "fuzz\nduration_s = 1\n'),
                      ("duplicate-key", good + 'name = "again"\n'),
                      ("missing-value", "name =\n"), ("garbage", "\x00\x01\x02 ]]]"),
                      ("empty", ""), ("only-comment", "# nothing\n"),
                      ("nested-arrays", "name = " + "[" * 5000 + "]" * 5000 + "\n")):
        cases.append(scenario_case(f"toml-{tag}", text, ("{file}",)))
    cases.append(scenario_case("toml-not-utf8", b'name = "\xff\xfe"\nduration_s = 1\n',
                               ("{file}",)))
    for tag, path, value, token in (
            ("anfis-fly-nan", ("duration_s",), math.nan, "duration_s"),
            ("anfis-fly-name", ("name",), "../x", "name"),
            ("anfis-fly-unknown", ("bogus",), 1, "bogus")):
        cases.append(scenario_case(tag, put(BASE_SCENARIO, path, value), (token,),
                                   cmd="anfis"))
    return cases


def cli_cases() -> list[Case]:
    c: list[tuple[str, list[str], tuple[str, ...]]] = [
        ("no-command", [], ("command",)), ("unknown-command", ["warp"], ("warp",)),
        ("unknown-option", ["trim", "--warp"], ("--warp",)),
        ("fly-no-file", ["fly"], ("scenario",)),
        ("airspeed-word", ["trim", "--airspeed", "fast"], ("--airspeed",)),
        ("airspeed-nan", ["trim", "--airspeed", "nan"], ("--airspeed",)),
        ("airspeed-inf", ["trim", "--airspeed", "inf"], ("--airspeed",)),
        ("airspeed-negative-exp", ["trim", "--airspeed", "-1e2"], ("--airspeed", "airspeed")),
        ("airspeed-1e308", ["modes", "--airspeed", "1e308"], ("--airspeed", "airspeed")),
        ("airspeed-1", ["trim", "--airspeed", "1"], ("trim", "airspeed")),
        ("altitude-negative-exp", ["trim", "--altitude", "-1e4"], ("--altitude", "altitude")),
        ("altitude-1e9", ["linearize", "--altitude", "1e9"], ("--altitude", "altitude")),
        ("altitude-nan", ["trim", "--altitude", "nan"], ("--altitude",)),
        ("duration-1e9", ["main", "--duration", "1e9", "--out", "{out}"], ("--duration",)),
        ("duration-negative", ["main", "--duration", "-1", "--out", "{out}"], ("--duration",)),
        ("duration-nan", ["main", "--duration", "nan", "--out", "{out}"], ("--duration",)),
        ("validate-group", ["validate", "everything"], ("group", "everything")),
        ("validate-workers-0", ["validate", "envelope", "--workers", "0", "--out", "{out}"],
         ("--workers", "workers")),
        ("tune-loop", ["tune", "elevator"], ("loop", "elevator")),
        ("tune-controller", ["tune", "pitch", "--controller", "lqr"], ("--controller",)),
        ("tune-pop-0", ["tune", "pitch", "--pop", "0", "--out", "{out}"], ("pop",)),
        ("tune-pop-1", ["tune", "pitch", "--pop", "1", "--out", "{out}"], ("pop",)),
        ("tune-pop-1e12", ["tune", "pitch", "--pop", "1e12"], ("--pop",)),
        ("tune-pop-10001", ["tune", "pitch", "--pop", "10001", "--out", "{out}"], ("pop",)),
        ("tune-pop-huge-int", ["tune", "pitch", "--pop", str(10**12), "--out", "{out}"],
         ("pop",)),
        ("tune-budget", ["tune", "pitch", "--pop", "5000", "--gens", "5000", "--out", "{out}"],
         ("--pop", "evaluations")),
        ("tune-gens-negative", ["tune", "pitch", "--gens", "-1", "--out", "{out}"],
         ("gens", "generations")),
        ("tune-gens-1e6", ["tune", "pitch", "--gens", "1000000", "--out", "{out}"],
         ("gens", "generations")),
        ("tune-gens-word", ["tune", "pitch", "--gens", "many"], ("--gens",)),
        ("tune-seed-negative", ["tune", "pitch", "--seed", "-1"], ("--seed", "seed")),
        ("tune-seed-2^40", ["tune", "pitch", "--seed", str(2**40)], ("--seed", "seed")),
        ("tune-workers-0", ["tune", "pitch", "--workers", "0", "--out", "{out}"],
         ("workers",)),
        ("tune-workers-100000", ["tune", "pitch", "--workers", "100000", "--out", "{out}"],
         ("workers",)),
        ("tune-bounds-inverted", ["tune", "pitch", "--bounds", "5", "-5", "--out", "{out}"],
         ("bounds",)),
        ("tune-bounds-words", ["tune", "pitch", "--bounds", "a", "b"], ("--bounds",)),
        ("tune-bounds-three", ["tune", "pitch", "--bounds", "1", "2", "3", "--out", "{out}"],
         ("bounds",)),
        ("tune-bounds-nan", ["tune", "pitch", "--bounds", "nan", "1", "--out", "{out}"],
         ("bounds",)),
        ("tune-bounds-1e308", ["tune", "pitch", "--bounds", "-1e308", "1e308", "--out",
                               "{out}"], ("bounds",)),
        ("tune-objective", ["tune", "pitch", "--objective", "itea", "--out", "{out}"],
         ("objective",)),
        ("tune-operators", ["tune", "pitch", "--operators", "magic", "--out", "{out}"],
         ("operator",)),
        ("tune-scaling-pid", ["tune", "pitch", "--tune-scaling", "--out", "{out}"],
         ("tune_scaling", "scaling")),
        ("tune-stop-after-negative", ["tune", "pitch", "--stop-after", "-1"],
         ("--stop-after",)),
        ("tune-scheduler-http", ["tune", "pitch", "--scheduler", "http://x:1", "--out",
                                 "{out}"], ("tcp://",)),
        ("tune-scheduler-timeout-0", ["tune", "pitch", "--scheduler-timeout", "0"],
         ("--scheduler-timeout",)),
        ("compare-loop", ["compare", "elevator"], ("loop", "elevator")),
        ("compare-turbulence-word", ["compare", "pitch", "--turbulence", "strong"],
         ("--turbulence",)),
        ("fly-turbulence-word", ["fly", "pitch_step", "--turbulence", "strong"],
         ("--turbulence",)),
        ("anfis-no-sub", ["anfis"], ("anfis",)),
        ("anfis-train-nosuch", ["anfis", "train", "nosuch", "--out", "{out}"], ("nosuch",)),
        ("anfis-train-epochs-negative", ["anfis", "train", "pitch", "--epochs", "-1"],
         ("--epochs", "epochs")),
        ("anfis-train-epochs-1e9", ["anfis", "train", "pitch", "--epochs", "1000000000"],
         ("--epochs", "epochs")),
        ("anfis-train-duration-1e9", ["anfis", "train", "pitch", "--duration", "1e9"],
         ("--duration", "duration")),
        ("anfis-train-flights-1", ["anfis", "train", "pitch", "--flights", "1"],
         ("--flights", "flights")),
        ("anfis-fly-nosuch", ["anfis", "fly", "nosuch"], ("nosuch",)),
        ("anfis-fly-manoeuvre", ["anfis", "fly", "pitch", "--manoeuvre", "loop_the_loop"],
         ("loop_the_loop",)),
        ("anfis-fly-axis-mismatch", ["anfis", "fly", "pitch", "--manoeuvre", "bank_step"],
         ("bank_step",)),
        ("anfis-fly-airspeed-nan", ["anfis", "fly", "pitch", "--airspeed", "nan"],
         ("--airspeed",)),
    ]
    return [argv_case("cli", n, a, t) for n, a, t in c]


def path_cases() -> list[Case]:
    cases: list[Case] = []

    def case(name: str, build: Callable[[Path], tuple[list[str], tuple[str, ...]]]) -> None:
        cases.append(Case("paths", name, build))

    pitch = str(SCEN / "pitch_step.toml")
    case("fly-missing", lambda t: (["fly", str(t / "in" / "nope.toml"), "--out",
                                    str(t / "out")], ("nope.toml",)))
    case("fly-directory", lambda t: (["fly", str(t / "in"), "--out", str(t / "out")],
                                     (str(t / "in"),)))
    case("fly-nul-byte", lambda t: (["fly", str(t / "in" / "a\x00b.toml")], ("b.toml",)))
    case("fly-name-too-long", lambda t: (["fly", str(t / "in" / ("x" * 300 + ".toml"))],
                                         ("xxxx",)))
    case("fly-proc-mem", lambda t: (["fly", "/proc/self/mem", "--out", str(t / "out")],
                                    ("/proc/self/mem",)))
    case("fly-dev-null", lambda t: (["fly", "/dev/null", "--out", str(t / "out")],
                                    ("/dev/null",)))

    def big(t: Path) -> tuple[list[str], tuple[str, ...]]:
        f = t / "in" / "big.toml"
        with f.open("wb") as fh:
            fh.truncate(65 * 2**20)           # sparse: no disk, no read (size checked first)
        return ["fly", str(f), "--out", str(t / "out")], ("big.toml",)
    case("fly-65MiB", big)

    def out_is_file(t: Path) -> tuple[list[str], tuple[str, ...]]:
        (t / "in" / "taken").write_text("x")
        return ["fly", pitch, "--out", str(t / "in" / "taken")], ("taken",)
    case("fly-out-is-a-file", out_is_file)

    def out_under_file(t: Path) -> tuple[list[str], tuple[str, ...]]:
        (t / "in" / "taken").write_text("x")
        return ["fly", pitch, "--out", str(t / "in" / "taken" / "sub")], ("taken",)
    case("fly-out-under-a-file", out_under_file)
    case("fly-out-unwritable", lambda t: (["fly", pitch, "--out", "/sys/jsbcub-fuzz"],
                                          ("/sys",)))
    case("build-aircraft-out-unwritable", lambda t: (["build-aircraft", "--out",
                                                      "/sys/jsbcub-fuzz"], ("/sys",)))

    def ba_out_file(t: Path) -> tuple[list[str], tuple[str, ...]]:
        (t / "in" / "taken").write_text("x")
        return ["build-aircraft", "--out", str(t / "in" / "taken")], ("taken",)
    case("build-aircraft-out-is-a-file", ba_out_file)

    def main_out_file(t: Path) -> tuple[list[str], tuple[str, ...]]:
        (t / "in" / "taken").write_text("x")
        return ["main", "--duration", "1", "--out", str(t / "in" / "taken")], ("taken",)
    case("main-out-is-a-file", main_out_file)
    tune = ["tune", "pitch", "--pop", "4", "--gens", "2", "--seed", "3", "--quiet",
            "--workers", "1"]
    case("tune-resume-missing", lambda t: ([*tune, "--resume", str(t / "in" / "nope")],
                                           ("nope",)))

    def resume_file(t: Path) -> tuple[list[str], tuple[str, ...]]:
        (t / "in" / "ck").write_text("{}")
        return [*tune, "--resume", str(t / "in" / "ck")], ("ck",)
    case("tune-resume-a-file", resume_file)

    def resume_empty(t: Path) -> tuple[list[str], tuple[str, ...]]:
        (t / "in" / "empty").mkdir()
        return [*tune, "--resume", str(t / "in" / "empty")], ("empty",)
    case("tune-resume-empty-dir", resume_empty)

    def tune_out_file(t: Path) -> tuple[list[str], tuple[str, ...]]:
        (t / "in" / "taken").write_text("x")
        return [*tune, "--out", str(t / "in" / "taken")], ("taken",)
    case("tune-out-is-a-file", tune_out_file)
    case("compare-tuned-dir-missing", lambda t: (["compare", "pitch", "--tuned-dir",
                                                  str(t / "in" / "nope")], ("nope",)))

    def tuned_file(t: Path) -> tuple[list[str], tuple[str, ...]]:
        (t / "in" / "taken").write_text("x")
        return ["compare", "pitch", "--tuned-dir", str(t / "in" / "taken")], ("taken",)
    case("compare-tuned-dir-is-a-file", tuned_file)
    case("anfis-fly-models-dir-missing", lambda t: (["anfis", "fly", "pitch", "--models-dir",
                                                     str(t / "in" / "nope")], ("nope",)))

    def models_file(t: Path) -> tuple[list[str], tuple[str, ...]]:
        (t / "in" / "taken").write_text("x")
        return ["anfis", "fly", "pitch", "--models-dir", str(t / "in" / "taken")], ("taken",)
    case("anfis-fly-models-dir-is-a-file", models_file)
    case("anfis-fly-scenario-missing", lambda t: (["anfis", "fly", "pitch", "--scenario",
                                                   str(t / "in" / "nope.toml")], ("nope",)))
    case("anfis-fly-scenario-dir", lambda t: (["anfis", "fly", "pitch", "--scenario",
                                               str(t / "in")], (str(t / "in"),)))

    def anfis_out_file(t: Path) -> tuple[list[str], tuple[str, ...]]:
        (t / "in" / "taken").write_text("x")
        return ["anfis", "fly", "pitch", "--out", str(t / "in" / "taken")], ("taken",)
    case("anfis-fly-out-is-a-file", anfis_out_file)
    for name, value in (("missing", "nope"), ("a-file", "taken"), ("empty-dir", "empty")):
        def data_env(t: Path, value: str = value) -> tuple[list[str], tuple[str, ...]]:
            (t / "in" / "taken").write_text("x")
            (t / "in" / "empty").mkdir(exist_ok=True)
            os.environ["JSBCUB_DATA"] = str(t / "in" / value)
            return ["trim"], (value, "JSBCUB_DATA")
        cases.append(Case("paths", f"jsbcub-data-{name}", data_env, data=True))
    return cases


# JSON files of the controllers folder, in a JSBCUB_DATA copy (or a --tuned-dir/--models-dir)
def data_root(tmp: Path, replace: dict[str, bytes | str] | None = None,
              aircraft_copy: bool = False) -> Path:
    """<tmp>/in/data: the repository's data with some files replaced (the rest linked)."""
    root = tmp / "in" / "data"
    (root / "controllers").mkdir(parents=True)
    (root / "scenarios").symlink_to(SCEN)
    if aircraft_copy:
        import shutil
        shutil.copytree(REPO / "aircraft", root / "aircraft")
    else:
        (root / "aircraft").symlink_to(REPO / "aircraft")
    for entry in CTRL.iterdir():
        (root / "controllers" / entry.name).symlink_to(entry)
    for rel, content in (replace or {}).items():
        f = root / rel
        if f.is_symlink():
            f.unlink()
        f.parent.mkdir(parents=True, exist_ok=True)
        (f.write_bytes if isinstance(content, bytes) else f.write_text)(content)
    os.environ["JSBCUB_DATA"] = str(root)
    return root


def _load(rel: str) -> Any:
    return json.loads((CTRL / rel).read_text())


BAD_JSON = (("string", "15"), ("bool", True), ("null", None), ("nan", math.nan),
            ("inf", math.inf), ("1e308", 1e308), ("-1e308", -1e308), ("list", [1]))


def json_cases() -> list[Case]:
    cases: list[Case] = []

    def data_case(name: str, rel: str, content: Any, argv: list[str], tokens: tuple[str, ...],
                  dump: bool = True) -> None:
        def make(t: Path) -> tuple[list[str], tuple[str, ...]]:
            text = json.dumps(content) if dump else content
            data_root(t, {f"controllers/{rel}": text})
            return [a.replace("{out}", str(t / "out")) for a in argv], tokens
        cases.append(Case("json", name, make, data=True))

    fly = ["fly", str(SCEN / "pitch_step.toml"), "--out", "{out}"]
    classical = _load("classical.json")
    kp = ("loops", "pitch_attitude_pid", "gains", "kp")
    for tag, v in BAD_JSON:
        data_case(f"classical-kp-{tag}", "classical.json", put(classical, kp, v), fly,
                  ("classical.json",))
    for tag, doc, token in (
            ("kp-missing", put(classical, kp, DELETE), "pitch_attitude_pid"),
            ("gain-unknown", put(classical, (*kp[:3], "kz"), 1.0), "kz"),
            ("loops-list", put(classical, ("loops",), []), "loops"),
            ("loops-empty", put(classical, ("loops",), {}), "loops"),
            ("loop-missing", put(classical, ("loops", "roll_attitude"), DELETE),
             "roll_attitude"),
            ("top-unknown", put(classical, ("bogus",), 1), "bogus"),
            ("gains-not-table", put(classical, kp[:3], 5), "gains")):
        data_case(f"classical-{tag}", "classical.json", doc, fly, (token,))
    for tag, text in (("not-json", "{'loops': 1}"), ("nan-literal", '{"loops": NaN}'),
                      ("duplicate", '{"loops": {}, "loops": {}}'), ("empty", ""),
                      ("array", "[]")):
        data_case(f"classical-{tag}", "classical.json", text, fly, ("classical.json",),
                  dump=False)
    thesis_fly = str(REPO / "tests" / "data" / "none")
    del thesis_fly
    thesis = _load("thesis.json")
    for tag, doc in (("kq-nan", put(thesis, ("loops", "pitch_rate_damper", "gains", "kq"),
                                    math.nan)),
                     ("kq-string", put(thesis, ("loops", "pitch_rate_damper", "gains", "kq"),
                                       "0.08"))):
        def make_thesis(t: Path, doc: Any = doc) -> tuple[list[str], tuple[str, ...]]:
            data_root(t, {"controllers/thesis.json": json.dumps(doc)})
            f = t / "in" / "thesis.toml"
            f.write_text(toml_dumps(put(BASE_SCENARIO, ("controller", "gains"), "thesis")))
            return ["fly", str(f), "--out", str(t / "out")], ("thesis.json",)
        cases.append(Case("json", f"thesis-{tag}", make_thesis, data=True))
    axis = _load("axis_classic.json")
    for tag, doc, token in (("kd-string", put(axis, ("loops", "roll", "gains", "kd"), "x"),
                             "loops.roll.gains.kd"),
                            ("kd-inf", put(axis, ("loops", "roll", "gains", "kd"), math.inf),
                             "loops.roll.gains.kd"),
                            ("roll-missing", put(axis, ("loops", "roll"), DELETE),
                             "loops.roll")):
        data_case(f"axis-classic-{tag}", "axis_classic.json", doc, ["compare", "roll"],
                  (token,))
    sched = _load("pitch_schedule.json")
    sched_fly = ["fly", str(SCEN / "schedule_envelope.toml"), "--out", "{out}"]
    for tag, doc, token in (
            ("kp-nan", put(sched, ("points", 0, "gains", "kp"), math.nan),
             "points[0].gains.kp"),
            ("kp-string", put(sched, ("points", 0, "gains", "kp"), "1"), "points[0].gains.kp"),
            ("not-designed", put(sched, ("points", 0, "ok"), False), "points[0]"),
            ("no-points", put(sched, ("points",), []), "points"),
            ("airspeed-missing", put(sched, ("points", 0, "airspeed_mps"), DELETE),
             "points[0].airspeed_mps"),
            ("hole-in-grid", put(sched, ("points",), sched["points"][1:]), "points"),
            ("unknown-key", put(sched, ("points", 0, "bogus"), 1), "points[0].bogus")):
        data_case(f"schedule-{tag}", "pitch_schedule.json", doc, sched_fly, (token,))
    tuned = json.loads((CTRL / "tuned" / "pitch_pid.json").read_text())
    for tag, doc, token in (
            ("kp-nan", put(tuned, ("controller", "kp"), math.nan), "controller.kp"),
            ("kp-string", put(tuned, ("controller", "kp"), "11.7"), "controller.kp"),
            ("kp-1e308", put(tuned, ("controller", "kp"), 1e308), "controller.kp"),
            ("kind-lqr", put(tuned, ("controller", "kind"), "lqr"), "controller.kind"),
            ("loop-roll", put(tuned, ("loop",), "roll"), "loop"),
            ("kind-fuzzy", put(tuned, ("controller", "kind"), "fuzzy-pid"), "controller.kind"),
            ("no-controller", put(tuned, ("controller",), DELETE), "controller"),
            ("best-cost-negative", put(tuned, ("best_cost",), -1.0), "best_cost"),
            ("unknown-key", put(tuned, ("bogus",), 1), "bogus")):
        def make_tuned(t: Path, doc: Any = doc, token: str = token
                       ) -> tuple[list[str], tuple[str, ...]]:
            d = t / "in" / "tuned"
            d.mkdir()
            (d / "pitch_pid.json").write_text(json.dumps(doc))
            return ["compare", "pitch", "--tuned-dir", str(d)], (token,)
        cases.append(Case("json", f"tuned-{tag}", make_tuned))

    def make_tuned_text(t: Path) -> tuple[list[str], tuple[str, ...]]:
        d = t / "in" / "tuned"
        d.mkdir()
        (d / "pitch_fuzzy_pid.json").write_text('{"controller": ')
        return ["compare", "pitch", "--tuned-dir", str(d)], ("pitch_fuzzy_pid.json",)
    cases.append(Case("json", "tuned-truncated", make_tuned_text))
    anfis = _load("anfis/pitch.json")
    c00 = ("outputs", 0, "model", "premise", "c", 0, 0)
    for tag, doc, token in (
            ("format", put(anfis, ("format",), "other"), "format"),
            ("b-theta-nan", put(anfis, ("feature_params", "b_theta"), math.nan),
             "feature_params.b_theta"),
            ("b-theta-string", put(anfis, ("feature_params", "b_theta"), "0.7"),
             "feature_params.b_theta"),
            ("premise-string", put(anfis, c00, "x"), "outputs[0].model.premise.c[0][0]"),
            ("premise-inf", put(anfis, c00, math.inf), "outputs[0].model.premise.c[0][0]"),
            ("outputs-empty", put(anfis, ("outputs",), []), "outputs"),
            ("name-path", put(anfis, ("name",), "../x"), "name"),
            ("consequent-shape", put(anfis, ("outputs", 0, "model", "consequent"), [[1.0]]),
             "outputs[0]"),
            ("inputs-other", put(anfis, ("outputs", 0, "inputs"), ["q", "p", "r"]),
             "outputs[0]"),
            ("unknown-key", put(anfis, ("bogus",), 1), "bogus"),
            ("n-mfs-huge", put(anfis, ("outputs", 0, "model", "n_mfs"), 10**9),
             "outputs[0].model.n_mfs")):
        def make_anfis(t: Path, doc: Any = doc, token: str = token
                       ) -> tuple[list[str], tuple[str, ...]]:
            d = t / "in" / "models"
            d.mkdir()
            (d / "pitch.json").write_text(json.dumps(doc))
            return ["anfis", "fly", "pitch", "--models-dir", str(d)], (token,)
        cases.append(Case("json", f"anfis-{tag}", make_anfis))

    def make_anfis_text(t: Path) -> tuple[list[str], tuple[str, ...]]:
        d = t / "in" / "models"
        d.mkdir()
        (d / "pitch.json").write_text('{"format": "jsbcub.anfis_controller", "format": 1}')
        return ["anfis", "fly", "pitch", "--models-dir", str(d)], ("pitch.json",)
    cases.append(Case("json", "anfis-duplicate-key", make_anfis_text))
    return cases


def aircraft_cases() -> list[Case]:
    import tomllib
    raw = tomllib.loads((REPO / "aircraft" / "j3cub" / "coefficients.toml").read_text())
    cases: list[Case] = []

    def coef_case(name: str, doc: dict | str, token: str) -> None:
        def make(t: Path) -> tuple[list[str], tuple[str, ...]]:
            data_root(t, aircraft_copy=True)
            f = t / "in" / "data" / "aircraft" / "j3cub" / "coefficients.toml"
            f.write_text(doc if isinstance(doc, str) else toml_dumps(doc))
            return ["build-aircraft", "--out", str(t / "out")], (token,)
        cases.append(Case("aircraft", name, make, data=True))

    for tag, v in (("string", "5.5"), ("nan", math.nan), ("inf", math.inf),
                   ("negative", -1.0), ("1e308", 1e308), ("bool", True)):
        coef_case(f"mass-{tag}", put(raw, ("geometry", "mass_kg"), v), "geometry.mass_kg")
    for tag, path, v, token in (
            ("value-out-of-range", ("coefficient", 1, "value"), 50.0, "coefficient[1]"),
            ("value-nan", ("coefficient", 1, "value"), math.nan, "coefficient[1].value"),
            ("value-string", ("coefficient", 1, "value"), "5.1", "coefficient[1].value"),
            ("axis-unknown", ("coefficient", 0, "axis"), "up", "coefficient[0].axis"),
            ("name-bad", ("coefficient", 0, "name"), "CL 0", "coefficient[0].name"),
            ("duplicate-name", ("coefficient", 1, "name"), "CL0", "coefficient[1]"),
            ("unknown-key", ("coefficient", 0, "bogus"), 1, "coefficient[0].bogus"),
            ("geometry-unknown", ("geometry", "bogus"), 1, "geometry.bogus"),
            ("geometry-missing", ("geometry",), DELETE, "geometry"),
            ("span-missing", ("geometry", "wing_span_m"), DELETE, "geometry.wing_span_m"),
            ("coefficients-none", ("coefficient",), [], "coefficient")):
        coef_case(tag, put(raw, path, v), token)
    missing = copy.deepcopy(raw)
    missing["coefficient"] = [c for c in raw["coefficient"] if c["name"] != "CLalpha"]
    coef_case("CLalpha-missing", missing, "CLalpha")
    coef_case("not-toml", "[geometry\nmass_kg = 5\n", "coefficients.toml")
    coef_case("empty", "", "geometry")

    def xml_case(name: str, text: str | None) -> None:
        def make(t: Path) -> tuple[list[str], tuple[str, ...]]:
            data_root(t, aircraft_copy=True)
            f = t / "in" / "data" / "aircraft" / "j3cub" / "j3cub.xml"
            if text is None:
                f.unlink()
            else:
                f.write_text(text)
            return ["trim"], ("j3cub.xml",)
        cases.append(Case("aircraft", name, make, data=True))
    xml_case("xml-unclosed", "<fdm_config><broken")
    xml_case("xml-empty", "")
    xml_case("xml-missing", None)
    xml_case("xml-not-jsbsim", "<html><body/></html>")
    return cases


# GA checkpoints: a valid one of `tune pitch --pop 4 --gens 2 --seed 3` (pid, itae), made
# without JSBSim, then corrupted or resumed with other options
TUNE = ["tune", "pitch", "--pop", "4", "--gens", "2", "--seed", "3", "--quiet",
        "--workers", "1"]


def make_checkpoint(folder: Path, axis: str = "pitch", kind: str = "pid") -> Path:
    import numpy as np

    from jsbcub.ga import GeneticAlgorithm
    from jsbcub.tuning import tuning_config
    cfg = tuning_config(axis, kind, pop=4, gens=2, seed=3)
    run = {"loop": axis, "controller": kind, "objective": "itae", "tune_scaling": False}
    GeneticAlgorithm(cfg, lambda pop: np.arange(len(pop), dtype=float), checkpoint_dir=folder,
                     progress=False, run=run).run(stop_after=0)
    return folder / "ga_checkpoint.json"


def checkpoint_cases() -> list[Case]:
    cases: list[Case] = []

    def ck_case(name: str, mutate: Callable[[dict], Any] | None, extra: list[str],
                token: str, text: str | None = None) -> None:
        def make(t: Path) -> tuple[list[str], tuple[str, ...]]:
            ck = make_checkpoint(t / "in" / "run")
            if text is not None:
                ck.write_text(text)
            elif mutate is not None:
                doc = json.loads(ck.read_text())
                doc = mutate(doc)
                ck.write_text(json.dumps(doc))
            return [*TUNE, "--resume", str(t / "in" / "run"), *extra], (token,)
        cases.append(Case("checkpoint", name, make, checkpoint=True))

    def make_other_loop(t: Path) -> tuple[list[str], tuple[str, ...]]:
        make_checkpoint(t / "in" / "run")              # of the pitch loop
        argv = [*TUNE, "--resume", str(t / "in" / "run")]
        argv[1] = "roll"
        return argv, ("run: the checkpoint is of another run (loop",)
    cases.append(Case("checkpoint", "other-loop", make_other_loop, checkpoint=True))
    for tag, extra, token in (
            ("other-controller", ["--controller", "fuzzy-pid"], "run"),
            ("other-objective", ["--objective", "iae"], "run"),
            ("other-seed", ["--seed", "4"], "config"),
            ("other-pop", ["--pop", "6"], "config"),
            ("other-gens", ["--gens", "3"], "config"),
            ("other-bounds", ["--bounds", "thesis"], "config"),
            ("other-operators", ["--operators", "thesis"], "config")):
        ck_case(tag, None, extra, token)

    def other_kind(d: dict) -> dict:
        d["run"]["controller"] = "fuzzy-pid"
        return d
    ck_case("run-other-controller", other_kind, [], "run")

    def other_loop(d: dict) -> dict:
        d["run"]["loop"] = "roll"
        return d
    ck_case("run-other-loop", other_loop, [], "run")
    ck_case("run-missing", lambda d: put(d, ("run",), DELETE), [], "run")
    for tag, path, v, token in (
            ("format", ("format",), "other", "format"),
            ("version-2", ("version",), 2, "version"),
            ("population-missing", ("population",), DELETE, "population"),
            ("population-row", ("population", 0), [1.0], "population"),
            ("population-string", ("population", 0, 0), "x", "population[0][0]"),
            ("costs-word", ("costs", 0), "big", "costs[0]"),
            ("generation-negative", ("generation",), -1, "generation"),
            ("generation-huge", ("generation",), 10**12, "generation"),
            ("generation-string", ("generation",), "0", "generation"),
            ("rng-state-list", ("rng_state",), [1, 2], "rng_state"),
            ("rng-state-garbage", ("rng_state",), {"bit_generator": "PCG64"}, "state"),
            ("config-pop", ("config", "pop_size"), 6, "config"),
            ("config-unknown", ("config", "bogus"), 1, "config"),
            ("history-short", ("history", "generation"), [], "history"),
            ("unknown-key", ("bogus",), 1, "bogus"),
            ("best-missing", ("best",), DELETE, "best")):
        ck_case(tag, lambda d, path=path, v=v: put(d, path, v), [], token)
    for tag, text in (("not-json", "{"), ("nan", '{"format": NaN}'), ("empty", ""),
                      ("array", "[]")):
        ck_case(f"text-{tag}", None, [], "ga_checkpoint.json", text=text)

    def ck_dir(t: Path) -> tuple[list[str], tuple[str, ...]]:
        (t / "in" / "run" / "ga_checkpoint.json").mkdir(parents=True)
        return [*TUNE, "--resume", str(t / "in" / "run")], ("ga_checkpoint.json",)
    cases.append(Case("checkpoint", "checkpoint-is-a-dir", ck_dir))

    def fresh_over(t: Path) -> tuple[list[str], tuple[str, ...]]:
        make_checkpoint(t / "in" / "run")
        return [*TUNE, "--out", str(t / "in" / "run")], ("ga_checkpoint.json",)
    cases.append(Case("checkpoint", "fresh-run-over-a-checkpoint", fresh_over,
                      checkpoint=True))
    return cases


def divergence_cases() -> list[Case]:
    def fly(t: Path) -> tuple[list[str], tuple[str, ...]]:
        return ["fly", str(SCEN / "pitch_step.toml"), "--out", str(t / "out")], ("diverged",)

    def anfis(t: Path) -> tuple[list[str], tuple[str, ...]]:
        return ["anfis", "fly", "pitch", "--out", str(t / "out")], ("diverged",)

    def free(t: Path) -> tuple[list[str], tuple[str, ...]]:
        return ["main", "--duration", "2", "--out", str(t / "out")], ("diverged",)
    return [Case("divergence", n, m, codes=(3,), diverge=True)
            for n, m in (("fly", fly), ("anfis-fly", anfis), ("main", free))]


def all_cases() -> list[Case]:
    cases = (cli_cases() + path_cases() + scenario_cases() + json_cases() + aircraft_cases()
             + checkpoint_cases() + divergence_cases())
    ids = [c.id for c in cases]
    dup = [k for k, n in Counter(ids).items() if n > 1]
    assert not dup, f"duplicate case ids: {dup}"
    return cases


CASES = all_cases()


def _fast_ids(cases: list[Case], target: int = FAST_TARGET) -> set[str]:
    """An evenly spread subset: per family, about its share of `target` (at least 2)."""
    by: dict[str, list[Case]] = {}
    for c in cases:
        by.setdefault(c.family, []).append(c)
    out: set[str] = set()
    for cs in by.values():
        k = max(2, round(target * len(cs) / len(cases)))
        step = len(cs) / k
        out |= {cs[int(i * step)].id for i in range(k)}
    return out


FAST = _fast_ids(CASES)


# -- the check -------------------------------------------------------------------------------
def _listing(root: Path, skip: Path | None = None) -> set[tuple[str, int]]:
    out = set()
    for dirpath, dirnames, filenames in os.walk(root):
        d = Path(dirpath)
        if skip is not None and (d == skip or skip in d.parents):
            dirnames[:] = []
            continue
        for n in filenames + [x for x in dirnames if (d / x).is_symlink()]:
            p = d / n
            try:
                size = p.lstat().st_size
            except OSError:
                size = -1
            out.add((str(p.relative_to(root)), size))
    return out


def _watched() -> dict[str, tuple[int, int]]:
    out = {}
    for root in WATCHED:
        for p in root.rglob("*"):
            if p.is_file():
                st = p.stat()
                out[str(p)] = (st.st_size, st.st_mtime_ns)
    return out


@pytest.fixture(scope="module")
def watched_before() -> dict[str, tuple[int, int]]:
    return _watched()


def _diverging_step(real_step: Callable) -> Callable:
    from jsbcub.sim import SimulationDiverged

    def step(self, *n: int):  # noqa: ANN001
        if self.time_s >= 0.2:
            raise SimulationDiverged(self.time_s, ["theta", "q"])
        return real_step(self, *n)
    return step


@pytest.mark.parametrize("case", [pytest.param(c, id=c.id, marks=() if c.id in FAST
                                               else pytest.mark.slow) for c in CASES])
def test_bad_input_is_one_clean_line_and_nothing_escapes(case, tmp_path, capsys, monkeypatch,
                                                        watched_before):
    from jsbcub.cli import main
    monkeypatch.chdir(tmp_path)                   # relative default outputs land here
    monkeypatch.delenv("JSBCUB_DATA", raising=False)
    (tmp_path / "in").mkdir()
    try:
        argv, tokens = case.make(tmp_path)
    finally:                                      # make() may set JSBCUB_DATA
        data = os.environ.pop("JSBCUB_DATA", None)
    if data is not None:
        monkeypatch.setenv("JSBCUB_DATA", data)
    if case.diverge:
        import jsbcub.sim
        monkeypatch.setattr(jsbcub.sim.Simulator, "step",
                            _diverging_step(jsbcub.sim.Simulator.step))
        monkeypatch.setattr(jsbcub.sim.Simulator, "advance",     # the kernel's step
                            _diverging_step(jsbcub.sim.Simulator.advance))
    ck = tmp_path / "in" / "run" / "ga_checkpoint.json"
    ck_before = ck.read_bytes() if case.checkpoint else None
    out = tmp_path / "out"
    before = _listing(tmp_path, skip=out)
    capsys.readouterr()
    try:
        rc = main(argv)
    except SystemExit as e:                       # argparse's own usage errors
        rc = e.code
    err = capsys.readouterr().err
    assert rc in case.codes, f"exit {rc}, stderr {err!r}"
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, f"stderr is not one line: {err!r}"
    assert lines[0].startswith("jsbcub"), lines[0]
    assert any(t.lower() in lines[0].lower() for t in tokens), \
        f"{lines[0]!r} names none of {tokens}"
    assert _listing(tmp_path, skip=out) == before, "files written outside --out"
    assert not Path("/tmp/jsbcub-fuzz-escape").exists()
    if ck_before is not None:
        assert ck.read_bytes() == ck_before, "the refused checkpoint was rewritten"
    if rc == 3:
        assert not out.exists() or not any(out.iterdir()), "a diverged flight wrote output"
    assert _watched() == watched_before, "the repository's data folders changed"


def test_the_fuzz_has_at_least_300_cases_in_every_family():
    counts = Counter(c.family for c in CASES)
    assert sum(counts.values()) >= 300, counts
    assert set(counts) == {"cli", "paths", "scenario", "json", "aircraft", "checkpoint",
                           "divergence"}
    assert 30 <= len(FAST) <= 50


if __name__ == "__main__":
    counts = Counter(c.family for c in CASES)
    fast = Counter(c.family for c in CASES if c.id in FAST)
    for fam, n in counts.items():
        print(f"{fam:<12}{n:>5}  (fast subset {fast[fam]})")
    print(f"{'total':<12}{sum(counts.values()):>5}  (fast subset {len(FAST)})")
