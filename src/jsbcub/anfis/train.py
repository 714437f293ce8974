"""Training and flying the ANFIS flight controllers of :mod:`jsbcub.anfis.control`: record
the teacher's data (:mod:`jsbcub.anfis.data`), fit one ANFIS per output and write
``controllers/anfis/<name>.json`` (:func:`train_controller`); the scenarios that fly a
trained controller, or its teacher, on a manoeuvre (:func:`scenario_dict`).

Above the flight kernel: the controller itself (a loop) is in :mod:`jsbcub.anfis.control`,
which knows nothing of flights.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..io import write_json
from .control import (
    CHANNEL_LIMITS,
    FEATURES,
    FORMAT_NAME,
    FORMAT_VERSION,
    THESIS_RMSE,
    _models_dir,
    get_spec,
)
from .model import ANFIS

__all__ = ["train_controller", "scenario_dict", "SCENARIO_KINDS", "MAX_EPOCHS", "MAX_FLIGHTS",
           "MAX_FLIGHT_S"]


# -- training --------------------------------------------------------------------------------
def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


MAX_EPOCHS = 10_000
MAX_FLIGHTS = 1000
MAX_FLIGHT_S = 3600.0


def _check_sizes(epochs: Any, n_flights: Any, duration: Any) -> None:
    """Bounded sizes before any flight or allocation (InputError naming the option)."""
    from ..errors import InputError

    def whole(v: Any) -> bool:
        return isinstance(v, int) and not isinstance(v, bool)

    if not whole(epochs) or not 0 <= epochs <= MAX_EPOCHS:
        raise InputError(f"--epochs {epochs!r}; valid: an integer 0..{MAX_EPOCHS}")
    if n_flights is not None and (not whole(n_flights) or not 2 <= n_flights <= MAX_FLIGHTS):
        raise InputError(f"--flights {n_flights!r}; valid: an integer 2..{MAX_FLIGHTS} (at "
                         f"least one training and one checking flight)")
    if duration is not None and not (isinstance(duration, int | float)
                                     and not isinstance(duration, bool)
                                     and math.isfinite(duration)
                                     and 0 < duration <= MAX_FLIGHT_S):
        raise InputError(f"--duration {duration!r}; valid: seconds per flight in "
                         f"(0, {MAX_FLIGHT_S:g}]")


def train_controller(name: str, *, epochs: int = 30, seed: int = 1,
                     directory: Path | str | None = None, n_flights: int | None = None,
                     flight_duration_s: float | None = None, record: bool = False,
                     step_size: float = 0.01, progress: Any = None,
                     data_dirs: Sequence[Path | str] = (), command: str | None = None,
                     aircraft: str = "j3cub") -> dict[str, Any]:
    """Record (or reuse) the controller's data, train one ANFIS per output, write
    ``<models dir>/<name>.json``; return a summary (RMSE per output, sample counts, files).

    The data file ``<models dir>/data/<name>.npz`` (+ ``.json`` provenance) is reused when
    it was recorded with the same seed, flight count, duration and recipe (spec and
    excitation ranges, :func:`jsbcub.anfis.data.recipe`), else the first such file in
    ``data_dirs`` (other models folders, copied in), else recorded again (always with
    ``record=True``). ``seed`` drives the excitation, turbulence and the
    split; training itself is deterministic (MFs initialised on the data range).
    The controller's ``provenance`` (:func:`jsbcub.provenance.provenance`, `command` its
    command line) names the data file relative to the controller file (``data/<name>.npz``).
    `aircraft`: the aircraft whose teacher is recorded (:func:`jsbcub.anfis.data.record_dataset`;
    a data file is reused only if it was recorded on it)."""
    from ..provenance import provenance
    from .data import Dataset, recipe, record_dataset

    spec = get_spec(name)
    _check_sizes(epochs, n_flights, flight_duration_s)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 100:
        raise ValueError(f"seed = {seed!r} must be an integer in [0, 100) (training "
                         f"turbulence seeds are 100000 + 1000 seed + flight)")
    d = _models_dir(directory)
    n_flights = spec.n_flights if n_flights is None else n_flights
    duration = spec.flight_duration_s if flight_duration_s is None else flight_duration_s
    data_path = d / "data" / f"{name}.npz"
    ds = None
    for src in [d, *(Path(x) for x in data_dirs)] if not record else []:
        src_path = src / "data" / f"{name}.npz"
        if not src_path.is_file():
            continue
        old = Dataset.load(src_path)
        p = old.provenance
        if (p.get("seed") == seed and p.get("n_flights") == n_flights
                and p.get("flight_duration_s") == float(duration)
                and p.get("recipe") == recipe(name)
                and p.get("aircraft", "j3cub") == aircraft):
            ds = old
            if src_path.resolve() != data_path.resolve():
                ds.save(data_path)              # the same bytes, in this models folder
            break
    recorded = ds is None
    if ds is None:
        ds = record_dataset(name, seed=seed, n_flights=n_flights,
                            flight_duration_s=duration, progress=progress,
                            aircraft=aircraft)
        ds.save(data_path)
    data_sha = _sha256(data_path)
    outputs, summary_out = [], {}
    dp = ds.provenance
    for o in spec.outputs:
        Xt, yt = ds.arrays("train", o.inputs, o.channel)
        Xc, yc = ds.arrays("check", o.inputs, o.channel)
        outer = None
        if o.outer_integral:        # the map learns the command minus the outer Ki I
            outer = {"input": o.outer_integral,
                     "gain": float(dp["integral_gains"][o.outer_integral])}
            yt = yt - outer["gain"] * ds.arrays("train", (o.outer_integral,), o.channel)[0][:, 0]
            yc = yc - outer["gain"] * ds.arrays("check", (o.outer_integral,), o.channel)[0][:, 0]
        model = ANFIS(len(o.inputs), n_mfs=3, mf="gauss", order=1)
        h = model.fit(Xt, yt, epochs=epochs, X_check=Xc, y_check=yc, step_size=step_size)
        res = {"inputs": list(o.inputs), "n_train": h.n_train, "n_check": h.n_check,
               "train_rmse": h.best_train_rmse, "check_rmse": h.best_check_rmse,
               "best_epoch": h.best_epoch,
               "target_rms": float(np.sqrt(np.mean(np.concatenate([yt, yc]) ** 2)))}
        summary_out[o.channel] = res
        prov = {"controller": name, "channel": o.channel, "inputs": list(o.inputs),
                "input_units": [FEATURES[n] for n in o.inputs],
                "output": f"{o.channel} command, delta from trim, rad (saturated at "
                          f"+/-{CHANNEL_LIMITS[o.channel]} in flight)",
                "train_rmse": res["train_rmse"], "check_rmse": res["check_rmse"]}
        if outer:
            prov["outer_integral"] = outer
        outputs.append({"channel": o.channel, "inputs": list(o.inputs),
                        "outer_integral": outer, "model": model.to_dict(prov)})
    doc = {
        "format": FORMAT_NAME, "format_version": FORMAT_VERSION, "name": name,
        "description": spec.description, "replaces": list(spec.replaces),
        "feature_params": dp["feature_params"],
        "outputs": outputs,
        "provenance": provenance(command=command, seeds={"data": seed}, extra={
            "made_by": f"jsbcub anfis train {name} --epochs {epochs} --seed {seed}",
            "data": f"data/{name}.npz", "data_sha256": data_sha,
            "data_provenance": f"data/{name}.json",
            "seed": seed, "epochs": epochs, "step_size": step_size,
            "mf": "gauss", "n_mfs": 3, "order": 1,
            "teacher": dp["teacher"], "trim": dp["trim"],
            "n_flights": n_flights, "flight_duration_s": float(duration),
            "train_flights": dp["train_flights"], "check_flights": dp["check_flights"],
            "results": summary_out,
            "thesis_train_rmse": THESIS_RMSE[spec.axis],
        } | ({"aircraft": aircraft} if aircraft != "j3cub" else {})),
    }
    path = write_json(d / f"{name}.json", doc)
    return {"name": name, "file": str(path), "data": str(data_path), "recorded": recorded,
            "epochs": epochs, "seed": seed, "outputs": summary_out,
            "thesis_train_rmse": THESIS_RMSE[spec.axis]}


# -- scenarios for flying ---------------------------------------------------------------------
#: Manoeuvres for :func:`scenario_dict`: which axis, duration, the command and what is tracked.
SCENARIO_KINDS: dict[str, dict[str, Any]] = {
    "pitch_step": {"axis": "longitudinal", "duration_s": 6.0, "track": ["theta"],
                   "command": [{"signal": "theta", "type": "step", "at_s": 0.0,
                                "value": 0.087}]},
    "pitch_doublet": {"axis": "longitudinal", "duration_s": 8.0, "track": ["theta"],
                      "command": [{"signal": "theta", "type": "doublet", "start_s": 0.5,
                                   "half_period_s": 1.5, "value": 0.087}]},
    "bank_step": {"axis": "lateral", "duration_s": 8.0, "track": ["phi", "beta"],
                  "command": [{"signal": "phi", "type": "step", "at_s": 0.0,
                               "value": 0.349}]},
    "bank_doublet": {"axis": "lateral", "duration_s": 10.0, "track": ["phi", "beta"],
                     "command": [{"signal": "phi", "type": "doublet", "start_s": 0.5,
                                  "half_period_s": 2.0, "value": 0.175}]},
    "heading_step": {"axis": "lateral", "duration_s": 30.0, "track": ["heading", "beta"],
                     "outer": ["heading_hold"],
                     "command": [{"signal": "heading", "type": "step", "at_s": 0.0,
                                  "value": math.pi / 2}]},
}


_LOW_ALTITUDE_LIMIT_M = 1000 * 0.3048


def scenario_dict(name: str, kind: str | None = None, *, airspeed_mps: float = 15.0,
                  altitude_m: float = 150.0, turbulence_seed: int | None = None,
                  teacher: bool = False) -> dict[str, Any]:
    """A scenario (the dict form of a TOML file, :func:`jsbcub.scenario.parse_scenario`)
    flying controller ``name`` on manoeuvre ``kind`` (default: the axis's step), at a trim
    point, with MIL-F-8785C moderate Dryden turbulence of the given seed (above 1000 ft,
    the low-altitude model's limit, its 1000 ft intensity with the 1750 ft scale length).
    ``teacher=True`` flies the classical loops it learnt from instead, for comparison."""
    from ..scenario import MODERATE_W20_MPS
    spec = get_spec(name)
    kind = kind or ("pitch_step" if spec.axis == "longitudinal" else "bank_step")
    if kind not in SCENARIO_KINDS:
        raise ValueError(f"unknown manoeuvre {kind!r}; valid: {', '.join(SCENARIO_KINDS)}")
    k = SCENARIO_KINDS[kind]
    if k["axis"] != spec.axis:
        valid = [n for n, v in SCENARIO_KINDS.items() if v["axis"] == spec.axis]
        raise ValueError(f"manoeuvre {kind!r} is {k['axis']}, controller {name!r} is "
                         f"{spec.axis}; valid: {', '.join(valid)}")
    outer = list(k.get("outer", []))
    loops = outer + list(spec.teacher_loops) if teacher else spec.loops(outer)
    d: dict[str, Any] = {
        "name": f"{'teacher' if teacher else 'anfis'}_{name}_{kind}",
        "description": f"{kind} flown by {'the teacher of ' if teacher else ''}ANFIS "
                       f"controller {name} at {airspeed_mps:g} m/s, {altitude_m:g} m",
        "duration_s": k["duration_s"], "seed": turbulence_seed or 1,
        "trim": {"airspeed_mps": float(airspeed_mps), "altitude_m": float(altitude_m)},
        "controller": {"gains": "classical", "loops": loops},
        "command": [dict(c) for c in k["command"]],
        "outputs": {"track": list(k["track"])},
    }
    if turbulence_seed is not None:
        turb: dict[str, Any] = {"model": "dryden", "w20_mps": MODERATE_W20_MPS}
        if altitude_m > _LOW_ALTITUDE_LIMIT_M:
            # above the low-altitude model: its moderate intensity at 1000 ft (0.1 W20,
            # isotropic) with the MIL-F-8785C medium/high-altitude scale length 1750 ft
            sig = 0.1 * MODERATE_W20_MPS
            turb = {"model": "dryden", **{f"sigma_{c}_mps": sig for c in "uvw"},
                    **{f"L_{c}_m": 1750 * 0.3048 for c in "uvw"}}
        d["environment"] = {"turbulence": turb | {"seed": int(turbulence_seed)}}
    return d
