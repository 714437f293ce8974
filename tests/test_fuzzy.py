"""The fuzzy PID's Mamdani FIS (thesis ch. 6, Tables 6.2, 6.3): oracle, reading, lookup, files.

Oracle: scikit-fuzzy's ControlSystem, built here straight from the JSON with skfuzzy's own MF
generators. Our 49-rule system costs skfuzzy ~0.2 s per scalar compute() (its rule graph is
re-ordered on every call), so the 1000-input comparison uses skfuzzy's array mode (the same
fuzzify / fire / up-sample / centroid code, one element at a time) and a dozen scalar
compute() calls check that path too. Edges: a fifth of the inputs lie outside the universes,
which skfuzzy clips (clip_to_bounds=True) and so do we. skfuzzy raises when no rule fires;
that cannot happen with a validated rule base (the strongest rule fires at >= 0.5 everywhere,
pinned below).
"""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest
import skfuzzy as fuzz
from skfuzzy import control as ctrl

from jsbcub.fuzzy import CONTROLLERS_DIR, FuzzyPIDRules, LookupSurface

# skfuzzy 0.5 calls np.maximum(a, b, out) positionally, which numpy 2 deprecates
pytestmark = pytest.mark.filterwarnings(
    "ignore:Passing more than 2 positional arguments:DeprecationWarning")

RULES_FILE = CONTROLLERS_DIR / "fuzzy_pid_rules.json"
SETS = ("NB", "NM", "NS", "ZE", "PS", "PM", "PB")
PEAK = dict(zip(SETS, (-1.0, -2 / 3, -1 / 3, 0.0, 1 / 3, 2 / 3, 1.0), strict=True))
END_CENTROID = 17 / 24      # centroid of smf [0, 1] on [0, 1]: the P-only (and -N-only) output


@pytest.fixture(scope="module")
def doc() -> dict:
    return json.loads(RULES_FILE.read_text())


@pytest.fixture(scope="module")
def rules() -> FuzzyPIDRules:
    return FuzzyPIDRules.load()


@pytest.fixture(scope="module")
def matlab() -> FuzzyPIDRules:
    return FuzzyPIDRules.load(convention="matlab")


def skfuzzy_oracle(doc: dict) -> ctrl.ControlSystem:
    """The FIS in skfuzzy, from the raw JSON (independent of jsbcub.fuzzy)."""
    def variable(cls, name, spec, **kw):
        u = np.linspace(*spec["universe"], spec["samples"])
        var = cls(u, name, **kw)
        for sname, s in spec["sets"].items():
            gen = {"trimf": lambda p, u=u: fuzz.trimf(u, p),
                   "zmf": lambda p, u=u: fuzz.zmf(u, *p),
                   "smf": lambda p, u=u: fuzz.smf(u, *p)}[s["shape"]]
            var[sname] = gen(s["params"])
        return var

    ins = {k: variable(ctrl.Antecedent, k, doc["inputs"][k]) for k in ("e", "de")}
    outs = {k: variable(ctrl.Consequent, k, v, defuzzify_method="centroid")
            for k, v in doc["outputs"].items()}
    r = doc["rules"]
    rule_list = []
    for row, cells in r["table"].items():
        for col, cell in cells.items():
            at = {r["rows"]: row, r["columns"]: col}
            rule_list.append(ctrl.Rule(ins["e"][at["e"]] & ins["de"][at["de"]],
                                       [outs[o][c] for o, c in zip(r["cell"], cell, strict=True)]))
    return ctrl.ControlSystem(rule_list)


# --------------------------------------------------------------------------- oracle

def test_engine_matches_skfuzzy_on_1000_random_inputs_to_1e9(doc, rules):
    rng = np.random.default_rng(20261213)
    e = rng.uniform(-1.25, 1.25, 1000)
    de = rng.uniform(-1.25, 1.25, 1000)
    # plus every pair of set peaks and the four corners beyond the universe
    pe, pd = np.meshgrid(list(PEAK.values()), list(PEAK.values()))
    e = np.concatenate([e, pe.ravel(), [-3.0, -3.0, 3.0, 3.0]])
    de = np.concatenate([de, pd.ravel(), [-3.0, 3.0, -3.0, 3.0]])
    assert (np.maximum(abs(e), abs(de)) > 1.0).sum() > 150       # edges are exercised
    sim = ctrl.ControlSystemSimulation(skfuzzy_oracle(doc))
    sim.input["e"] = e
    sim.input["de"] = de
    sim.compute()
    ours = rules.evaluate(e, de)
    for name in ("kp", "ki", "kd"):
        err = np.abs(getattr(ours, name) - sim.output[name])
        assert err.max() < 1e-9, f"{name}: {err.max():.2e} at e={e[err.argmax()]:.6f}, " \
                                 f"de={de[err.argmax()]:.6f}"


def test_engine_matches_skfuzzy_scalar_compute_calls(rules):
    sim = ctrl.ControlSystemSimulation(rules.to_skfuzzy(), cache=False)
    points = [(0.0, 0.0), (-1.0, -1.0), (1.0, 1.0), (2.0, -0.3), (-0.2, -7.0), (1 / 6, 1 / 6),
              (-0.8, 0.05), (0.61, -0.93), (0.3337, 0.6663), (-0.5, 0.5), (0.99, -0.01),
              (-0.123456, 0.654321)]
    for e, de in points:
        sim.input["e"] = e
        sim.input["de"] = de
        sim.compute()
        ours = rules.evaluate(e, de)
        for name in ("kp", "ki", "kd"):
            assert abs(getattr(ours, name) - sim.output[name]) < 1e-9, (name, e, de)


def test_strongest_rule_fires_at_least_half_everywhere(rules, matlab):
    """So the no-rule-fires branch (skfuzzy raises; we return the mid-universe) is unreachable."""
    g = np.linspace(-1.2, 1.2, 481)
    ee, dd = np.meshgrid(g, g)
    for fis in (rules, matlab):
        for name, levels in fis.cuts(ee, dd).items():
            strongest = np.max(np.stack(list(levels.values())), axis=0)
            assert strongest.min() >= 0.5 - 1e-12, name


# --------------------------------------------------------------------------- the reading

def test_rule_table_is_the_printed_table_with_ns_nm_relabelled_and_two_cells_corrected(doc):
    printed = doc["provenance"]["printed_table"]
    assert printed[0].split()[1:] == list(SETS)
    rows = {line.split()[0]: line.split()[1:] for line in printed[1:]}
    assert list(rows) == ["NB", "NS", "NM", "ZE", "PS", "PM", "PB"]      # as printed
    reading = {s: dict(zip(SETS, rows[s], strict=True)) for s in SETS}
    reading["NM"], reading["NS"] = (dict(zip(SETS, rows["NS"], strict=True)),
                                    dict(zip(SETS, rows["NM"], strict=True)))
    assert reading["NB"]["ZE"] == "NNN" and reading["PB"]["PS"] == "PNP"
    reading["NB"]["ZE"] = "NPN"
    reading["PB"]["PS"] = "NPN"
    assert doc["rules"]["rows"] == "de" and doc["rules"]["cell"] == ["kp", "ki", "kd"]
    assert doc["rules"]["table"] == reading


def test_rule_table_is_unchanged_by_negating_e_and_de(rules):
    for i, de_set in enumerate(SETS):
        for j, e_set in enumerate(SETS):
            assert rules.rule(e_set, de_set) == rules.rule(SETS[6 - j], SETS[6 - i]), \
                (de_set, e_set)


def test_mirror_symmetry_in_e_breaks_only_at_the_medium_diagonal_kd(rules):
    broken = {(de_set, e_set) for de_set in SETS for e_set in SETS
              if rules.rule(e_set, de_set) != rules.rule(SETS[6 - SETS.index(e_set)], de_set)}
    assert broken == {("NM", "NM"), ("NM", "PM"), ("PM", "NM"), ("PM", "PM")}
    assert rules.rule("NM", "NM") == rules.rule("PM", "PM") == ("P", "Z", "P")   # e, de alike
    assert rules.rule("PM", "NM") == rules.rule("NM", "PM") == ("P", "Z", "Z")


def test_each_cell_at_its_set_peaks_gives_its_consequent_sets(rules):
    """At (peak of e set, peak of de set) only that rule fires, at strength 1."""
    value = {"N": -END_CENTROID, "Z": 0.0, "P": END_CENTROID}
    for de_set in SETS:
        for e_set in SETS:
            e, de = PEAK[e_set], PEAK[de_set]
            expected = rules.rule(e_set, de_set)
            cuts = rules.cuts(e, de)
            out = rules.evaluate(e, de)
            for name, letter, got in zip(("kp", "ki", "kd"), expected, out, strict=True):
                levels = {s: float(v) for s, v in cuts[name].items()}
                assert max(levels, key=levels.get) == letter
                assert levels[letter] == pytest.approx(1.0, abs=1e-12)
                assert sorted(levels.values())[-2] < 1e-12
                # the sampled end sets' centroid is 17/24 up to the 0.01 output sampling
                assert got == pytest.approx(value[letter], abs=2e-4), (name, e_set, de_set)


def test_output_is_even_in_e_and_de_together(rules, matlab):
    rng = np.random.default_rng(7)
    e, de = rng.uniform(-1.1, 1.1, (2, 3000))
    for fis in (rules, matlab):
        a, b = fis.evaluate(e, de), fis.evaluate(-e, -de)
        for x, y in zip(a, b, strict=True):
            assert np.abs(x - y).max() < 1e-12


def test_zero_error_and_zero_change_keep_the_gains(rules):
    assert all(abs(v) < 1e-12 for v in rules.evaluate(0.0, 0.0))


def test_matlab_convention_is_evalfis_discrete_centroid_on_101_points(doc, matlab):
    """Against a plain re-statement: analytic MFs at the point, 101 output samples."""
    def mf(spec, x):
        p = spec["params"]
        return {"trimf": lambda: fuzz.trimf(x, p), "zmf": lambda: fuzz.zmf(x, *p),
                "smf": lambda: fuzz.smf(x, *p)}[spec["shape"]]()

    rng = np.random.default_rng(3)
    y = np.linspace(-1.0, 1.0, 101)
    shape = {(o, s): mf(v, y) for o in ("kp", "ki", "kd")
             for s, v in doc["outputs"][o]["sets"].items()}
    for e, de in rng.uniform(-1.0, 1.0, (40, 2)):
        mu_e = {s: float(mf(v, np.array([e]))[0]) for s, v in doc["inputs"]["e"]["sets"].items()}
        mu_de = {s: float(mf(v, np.array([de]))[0])
                 for s, v in doc["inputs"]["de"]["sets"].items()}
        agg = {o: np.zeros_like(y) for o in ("kp", "ki", "kd")}
        for de_set, cells in doc["rules"]["table"].items():
            for e_set, cell in cells.items():
                w = min(mu_e[e_set], mu_de[de_set])
                for o, letter in zip(("kp", "ki", "kd"), cell, strict=True):
                    agg[o] = np.maximum(agg[o], np.minimum(w, shape[o, letter]))
        got = matlab.evaluate(e, de)
        for o, v in zip(("kp", "ki", "kd"), got, strict=True):
            assert v == pytest.approx(float((agg[o] * y).sum() / agg[o].sum()), abs=1e-12)


def test_conventions_differ_by_less_than_one_percent_of_the_range(rules, matlab):
    rng = np.random.default_rng(5)
    e, de = rng.uniform(-1.0, 1.0, (2, 5000))
    for a, b in zip(rules.evaluate(e, de), matlab.evaluate(e, de), strict=True):
        assert 1e-4 < np.abs(a - b).max() < 0.02


# --------------------------------------------------------------------------- evaluation API

def test_evaluate_broadcasts_chunks_and_returns_floats_for_scalars(rules):
    rng = np.random.default_rng(11)
    de = rng.uniform(-1, 1, (3, 4))
    out = rules.evaluate(0.25, de)
    assert all(v.shape == (3, 4) for v in out)
    one = rules.evaluate(0.25, float(de[1, 2]))
    assert isinstance(one.kp, float) and one.ki == pytest.approx(out.ki[1, 2], rel=1e-12, abs=1e-12)
    big_e, big_de = rng.uniform(-1, 1, (2, 10000))        # more than one block
    big = rules.evaluate(big_e, big_de)
    part = rules.evaluate(big_e[9000:], big_de[9000:])
    # the centroid is a BLAS product: its last bits may depend on the block shape
    np.testing.assert_allclose(big.kd[9000:], part.kd, rtol=1e-12, atol=1e-12)


def test_inputs_beyond_the_universe_are_clipped_and_nan_is_rejected(rules):
    assert rules.evaluate(4.0, -9.0) == rules.evaluate(1.0, -1.0)
    with pytest.raises(ValueError, match="NaN"):
        rules.evaluate([0.1, math.nan], 0.0)


def test_round_trip_and_provenance(rules):
    again = FuzzyPIDRules.from_dict(rules.to_dict())
    assert np.array_equal(again.consequents, rules.consequents)
    prov = rules.provenance
    assert "Table 6.3" in prov["source"] and len(prov["date"]) == 10
    assert rules.with_convention("matlab").convention == "matlab"
    with pytest.raises(ValueError, match="convention"):
        FuzzyPIDRules.load(convention="octave")       # type: ignore[arg-type]


# --------------------------------------------------------------------------- lookup

@pytest.mark.parametrize("convention", ["skfuzzy", "matlab"])
def test_lookup_surface_matches_engine_within_1e3_of_output_range(convention):
    fis = FuzzyPIDRules.load(convention=convention)
    lut = fis.lookup_surface()
    rng = np.random.default_rng(17)
    e, de = rng.uniform(-1.2, 1.2, (2, 20000))
    exact = fis.evaluate(e, de)
    tol = 1e-3 * (fis.outputs[0].hi - fis.outputs[0].lo)
    for got, ref in zip(lut.evaluate(e, de), exact, strict=True):
        assert np.abs(got - ref).max() < tol
    for i in range(0, 20000, 10):                         # the scalar path, 2000 calls
        got = lut.evaluate(float(e[i]), float(de[i]))
        for g, ref in zip(got, exact, strict=True):
            assert abs(g - ref[i]) < tol


def test_lookup_scalar_path_is_plain_python_and_equals_the_array_path(rules):
    lut = LookupSurface(rules, cut_steps=16)
    rng = np.random.default_rng(19)
    e, de = rng.uniform(-1.1, 1.1, (2, 500))
    arr = lut.evaluate(e, de)
    for i in range(500):
        one = lut.evaluate(float(e[i]), float(de[i]))
        assert all(type(v) is float for v in one)
        for v, a in zip(one, arr, strict=True):
            assert v == pytest.approx(a[i], abs=1e-12)


def test_lookup_clips_inputs_hits_the_corners_exactly_and_rejects_nan(rules):
    lut = rules.lookup_surface()
    assert lut.evaluate(7.0, -7.0) == lut.evaluate(1.0, -1.0)
    for e, de in ((1.0, -1.0), (-1.0, -1.0), (0.0, 0.0), (1, 1)):
        for g, ref in zip(lut.evaluate(e, de), rules.evaluate(e, de), strict=True):
            assert g == pytest.approx(ref, abs=1e-12)     # cut levels 0 or 1 sit on nodes
    with pytest.raises(ValueError, match="NaN"):
        lut.evaluate(math.nan, 0.0)
    with pytest.raises(ValueError, match="NaN"):
        lut.evaluate(0.0, math.nan)


# --------------------------------------------------------------------------- bad rule files

def _mutations():
    def drop(path):
        def f(d):
            *head, last = path
            for k in head:
                d = d[k]
            del d[last]
        return f

    def put(path, value):
        def f(d):
            *head, last = path
            for k in head:
                d = d[k]
            d[last] = value
        return f

    table = ("rules", "table")
    return [
        ("missing-source", drop(("provenance", "source")),
         r"provenance: missing field\(s\) source"),
        ("missing-input", drop(("inputs", "de")), r"inputs: missing field\(s\) de"),
        ("missing-universe", drop(("outputs", "ki", "universe")),
         r"outputs\.ki\.universe: required key missing"),
        ("unknown-set-in-cell", put((*table, "NB", "NB"), "PXP"),
         r"\[de=NB\]\[e=NB\].*unknown set 'X' for ki"),
        ("unknown-row", lambda d: d["rules"]["table"].__setitem__(
            "NX", d["rules"]["table"].pop("NB")), r"unknown set\(s\) NX for de"),
        ("extra-top-field", put(("comment",), "hi"), r"comment: unknown key"),
        ("extra-set-field", put(("inputs", "e", "sets", "ZE", "width"), 1.0),
         r"inputs\.e\.sets\.ZE\.width: unknown key"),
        ("six-rows", drop((*table, "PB")), r"has 6 entries, expected 7 .*missing PB"),
        ("six-cells", drop((*table, "ZE", "PS")), r"rules\.table\.ZE: has 6 entries.*missing PS"),
        ("short-cell", put((*table, "ZE", "ZE"), "ZZ"), r"expected 3 consequents"),
        ("unknown-shape", put(("inputs", "e", "sets", "ZE", "shape"), "gaussmf"),
         r"unknown shape 'gaussmf'"),
        ("bad-order", put(("inputs", "e", "sets", "ZE", "params"), [0.3, 0.0, -0.3]),
         r"trimf needs a <= b <= c"),
        ("gap", put(("inputs", "de", "sets", "NS", "params"), [-0.2, -0.1, 0.0]),
         r"inputs\.de: no set covers"),
        ("wrong-format", put(("format",), "other/9"), r"format: got the string 'other/9'"),
        ("rows-twice", put(("rules", "columns"), "de"), r"rows and columns must be"),
    ]


@pytest.mark.parametrize("name, mutate, message", _mutations(), ids=[m[0] for m in _mutations()])
def test_bad_rule_file_gives_a_value_error_naming_the_problem(tmp_path, doc, name, mutate,
                                                              message):
    bad = copy.deepcopy(doc)
    mutate(bad)
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(bad))
    with pytest.raises(ValueError, match=message) as info:
        FuzzyPIDRules.from_json(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize("text, message", [
    ('{"format": NaN}', "NaN is not allowed"),
    ('{"a": 1, "a": 2}', r"duplicate key\(s\) a"),
    ("{'format': 1}", "not valid JSON"),
    ("[]", "input should be a valid dictionary"),
])
def test_rule_file_must_be_plain_json(tmp_path, text, message):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        FuzzyPIDRules.from_json(path)


def test_loading_by_name_finds_the_controllers_folder(tmp_path, doc):
    (tmp_path / "mine.json").write_text(json.dumps(doc))
    assert FuzzyPIDRules.load("mine", directory=tmp_path).name == "fuzzy_pid_rules"
    with pytest.raises(FileNotFoundError):
        FuzzyPIDRules.load("absent", directory=tmp_path)
