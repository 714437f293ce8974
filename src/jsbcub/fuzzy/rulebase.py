"""The rule-base document of the fuzzy PID (``controllers/fuzzy_pid_rules.json``): reading
and checking it (see :mod:`jsbcub.fuzzy`).

:func:`parse_rule_base` validates a document (the fields, the variables and their sets,
that each input universe is covered and each output set has one peak, a complete rule
table) and returns the inputs, the outputs and the consequent table; every problem is a
ValueError naming the key path. :func:`read_json` refuses NaN/Infinity literals and
duplicate keys, which ``json.loads`` would take.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .sets import MATLAB_OUTPUT_SAMPLES, FuzzySet, FuzzyVariable

__all__ = ["FORMAT", "INPUTS", "OUTPUTS", "parse_rule_base", "read_json"]

FORMAT = "jsbcub.fuzzy-pid-rules/1"
INPUTS = ("e", "de")
OUTPUTS = ("kp", "ki", "kd")


def _check_fields(obj: Any, where: str, required: Sequence[str],
                  optional: Sequence[str] = ()) -> Mapping[str, Any]:
    if not isinstance(obj, Mapping):
        raise ValueError(f"{where}: expected an object, got {type(obj).__name__}")
    missing = [k for k in required if k not in obj]
    if missing:
        raise ValueError(f"{where}: missing field(s) {', '.join(missing)}")
    extra = [k for k in obj if k not in required and k not in optional]
    if extra:
        raise ValueError(f"{where}: unknown field(s) {', '.join(map(str, extra))} (allowed: "
                         f"{', '.join([*required, *optional])})")
    return obj


def _number(v: Any, where: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise ValueError(f"{where}: expected a finite number, got {v!r}")
    return float(v)


def _text(v: Any, where: str) -> str:
    if not isinstance(v, str):
        raise ValueError(f"{where}: expected a string, got {type(v).__name__}")
    return v


def _parse_variable(name: str, obj: Any, where: str) -> FuzzyVariable:
    obj = _check_fields(obj, where, ("universe", "samples", "sets"), ("description",))
    uni = obj["universe"]
    if not isinstance(uni, list) or len(uni) != 2:
        raise ValueError(f"{where}.universe: expected [min, max], got {uni!r}")
    lo, hi = (_number(v, f"{where}.universe") for v in uni)
    if not lo < hi:
        raise ValueError(f"{where}.universe: needs min < max, got {uni!r}")
    n = obj["samples"]
    if isinstance(n, bool) or not isinstance(n, int) or n < 3:
        raise ValueError(f"{where}.samples: expected an integer >= 3, got {n!r}")
    sets_obj = obj["sets"]
    if not isinstance(sets_obj, Mapping) or not sets_obj:
        raise ValueError(f"{where}.sets: expected a non-empty object of sets")
    sets = []
    for sname, sobj in sets_obj.items():
        sw = f"{where}.sets.{sname}"
        sobj = _check_fields(sobj, sw, ("shape", "params"))
        params = sobj["params"]
        if not isinstance(params, list):
            raise ValueError(f"{sw}.params: expected a list of numbers, got {params!r}")
        try:
            sets.append(FuzzySet(sname, _text(sobj["shape"], f"{sw}.shape"),
                                 tuple(_number(v, f"{sw}.params") for v in params)))
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None
    var = FuzzyVariable(name, lo, hi, n, tuple(sets),
                        _text(obj.get("description", ""), f"{where}.description"))
    return var


def _check_coverage(var: FuzzyVariable, where: str) -> None:
    """Every point of the universe must belong to some set, in both conventions.

    Sampled: checking the samples suffices (interpolation of non-negative samples is positive
    wherever a neighbouring sample is). Analytic: each MF is positive on an open interval
    between its break points, so the break points and the midpoints between them suffice.
    """
    if not (var.sampled.max(axis=0) > 0.0).all():
        x = var.universe[np.argmin(var.sampled.max(axis=0))]
        raise ValueError(f"{where}: no set covers {x:g} of the sampled universe")
    pts = sorted({var.lo, var.hi, *(b for s in var.sets for b in s.breakpoints
                                    if var.lo < b < var.hi)})
    pts = np.array(pts + [0.5 * (a + b) for a, b in zip(pts[:-1], pts[1:], strict=True)])
    mu = np.stack([s(pts) for s in var.sets]).max(axis=0)
    if not (mu > 0.0).all():
        raise ValueError(f"{where}: no set covers {pts[np.argmin(mu)]:g} of the universe")


def _check_output_sets(var: FuzzyVariable, where: str) -> None:
    x = np.linspace(var.lo, var.hi, MATLAB_OUTPUT_SAMPLES)
    for s, m in zip(var.sets, var.sampled, strict=True):
        if not (m > 0.0).any() or not (s(x) > 0.0).any():
            raise ValueError(f"{where}: set {s.name!r} is empty on the universe")
        p = int(np.argmax(m))
        if (np.diff(m[:p + 1]) < 0.0).any() or (np.diff(m[p:]) > 0.0).any():
            raise ValueError(f"{where}: set {s.name!r} must rise then fall (one peak)")


def parse_rule_base(data: Any) -> tuple[dict[str, FuzzyVariable], dict[str, FuzzyVariable],
                               NDArray[np.intp]]:
    """Validate a rule-base document; return inputs, outputs and the consequent table.

    The table is (n_de, n_e, 3) indices into the sets of kp, ki, kd.
    """
    top = _check_fields(data, "rule base",
                        ("format", "name", "provenance", "inputs", "outputs", "rules"),
                        ("description",))
    if top["format"] != FORMAT:
        raise ValueError(f"rule base: format {top['format']!r} is not {FORMAT!r}")
    _text(top["name"], "name")
    _text(top.get("description", ""), "description")
    prov = _check_fields(top["provenance"], "provenance", ("source", "made_by", "date",
                                                          "reading"), ("printed_table",))
    for k in ("source", "made_by", "date"):
        _text(prov[k], f"provenance.{k}")
    for k in ("reading", "printed_table"):
        if k in prov and (not isinstance(prov[k], list)
                          or not all(isinstance(v, str) for v in prov[k])):
            raise ValueError(f"provenance.{k}: expected a list of strings")

    ins = _check_fields(top["inputs"], "inputs", INPUTS)
    outs = _check_fields(top["outputs"], "outputs", OUTPUTS)
    inputs = {k: _parse_variable(k, ins[k], f"inputs.{k}") for k in INPUTS}
    outputs = {k: _parse_variable(k, outs[k], f"outputs.{k}") for k in OUTPUTS}
    for k, v in inputs.items():
        _check_coverage(v, f"inputs.{k}")
    for k, v in outputs.items():
        _check_output_sets(v, f"outputs.{k}")

    rules = _check_fields(top["rules"], "rules", ("rows", "columns", "cell", "table"))
    if sorted(map(repr, (rules["rows"], rules["columns"]))) != sorted(map(repr, INPUTS)):
        raise ValueError(f"rules: rows and columns must be 'de' and 'e' (one each), got "
                         f"{rules['rows']!r}, {rules['columns']!r}")
    cell = rules["cell"]
    if not isinstance(cell, list) or sorted(map(repr, cell)) != sorted(map(repr, OUTPUTS)):
        raise ValueError(f"rules.cell: expected an ordering of {list(OUTPUTS)}, got {cell!r}")
    table = rules["table"]
    if not isinstance(table, Mapping):
        raise ValueError(f"rules.table: expected an object (rows), got {type(table).__name__}")
    rv, cv = inputs[rules["rows"]], inputs[rules["columns"]]
    cons = np.empty((len(inputs["de"].sets), len(inputs["e"].sets), 3), dtype=np.intp)

    def check_keys(obj: Mapping[str, Any], var: FuzzyVariable, where: str) -> None:
        unknown = [k for k in obj if k not in var.set_names]
        if unknown:
            raise ValueError(f"{where}: unknown set(s) {', '.join(unknown)} for "
                             f"{var.name} (sets: {', '.join(var.set_names)})")
        missing = [k for k in var.set_names if k not in obj]
        if missing:
            raise ValueError(f"{where}: has {len(obj)} entries, expected {len(var.sets)} "
                             f"(one per {var.name} set): missing {', '.join(missing)}")

    check_keys(table, rv, "rules.table")
    for rname, row in table.items():
        if not isinstance(row, Mapping):
            raise ValueError(f"rules.table.{rname}: expected an object (cells), got "
                             f"{type(row).__name__}")
        check_keys(row, cv, f"rules.table.{rname}")
        for cname, c in row.items():
            where = f"rules.table[{rv.name}={rname}][{cv.name}={cname}]"
            names = list(c) if isinstance(c, str) else c
            if not isinstance(names, list) or len(names) != 3:
                raise ValueError(f"{where}: expected 3 consequents ({', '.join(cell)}), "
                                 f"got {c!r}")
            idx = {"e": cv.index(cname), "de": rv.index(rname)} if rules["rows"] == "de" \
                else {"e": rv.index(rname), "de": cv.index(cname)}
            for out, sname in zip(cell, names, strict=True):
                var = outputs[out]
                if sname not in var.set_names:
                    raise ValueError(f"{where}: {c!r}: unknown set {sname!r} for {out} "
                                     f"(sets: {', '.join(var.set_names)})")
                cons[idx["de"], idx["e"], OUTPUTS.index(out)] = var.index(sname)
    return inputs, outputs, cons


def read_json(text: str, where: str) -> Any:
    def no_constants(name: str) -> Any:
        raise ValueError(f"{where}: {name} is not allowed (JSON numbers must be finite)")

    def no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        keys = [k for k, _ in pairs]
        dup = sorted({k for k in keys if keys.count(k) > 1})
        if dup:
            raise ValueError(f"{where}: duplicate key(s) {', '.join(dup)}")
        return dict(pairs)

    try:
        return json.loads(text, parse_constant=no_constants, object_pairs_hook=no_duplicates)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{where}: not valid JSON: {exc}") from None
