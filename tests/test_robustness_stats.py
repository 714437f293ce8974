"""scripts/robustness_stats.py: the Monte Carlo record of the comparison loops (issue 14
item 4), its structure and its statistics on a small run."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _script():
    spec = importlib.util.spec_from_file_location("robustness_stats",
                                                  ROOT / "scripts" / "robustness_stats.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["robustness_stats"] = mod
    spec.loader.exec_module(mod)
    return mod


rs = _script()


@pytest.fixture(scope="module")
def small() -> dict:
    return rs.robustness_stats(samples=8, seed=3, workers=1, aircraft=("j3cub",),
                               loops=("pitch",))


def test_structure_and_statistics(small: dict) -> None:
    cell = small["aircraft"]["j3cub"]["loops"]["pitch"]
    ctrl = cell["controllers"]
    assert {"fuzzy_pid_ga", "classic_pid", "ga_pid", "fuzzy_pid",
            "thesis_classic_pid"} <= set(ctrl)
    names = [r["name"] for r in small["requirements"]["pitch"]]
    assert names == ["settling", "overshoot"]
    for c, v in ctrl.items():
        assert v["samples"] == 8
        assert 0.0 <= v["diverged_fraction"] <= 1.0
        assert v["diverged_fraction"] == pytest.approx(v["diverged"] / 8, abs=1e-12)
        for name in names + ["all"]:
            r = v["requirements"][name] if name != "all" else v["all_requirements"]
            assert 0.0 <= r["p_meet"] <= 1.0, (c, name)
            lo, hi = r["ci95"]
            assert 0.0 <= lo <= r["p_meet"] <= hi <= 1.0, (c, name)
            assert r["p_meet"] == pytest.approx(r["met"] / 8, abs=1e-12)
            assert hi - lo > 0.05        # 8 samples cannot pin a proportion
        # all requirements together are met no more often than any one of them
        assert v["all_requirements"]["met"] <= min(v["requirements"][n]["met"] for n in names)
        calm = v["calm_air"]
        assert set(calm["requirements"]) == set(names)
        assert calm["itae"] > 0.0 and math.isfinite(calm["itae"])
        # turbulence and parameter scatter: the sampled ITAE spreads about the calm value
        m = v["metrics"]["itae"]
        assert m["min"] <= m["median"] <= m["max"] and m["std"] > 0.0


def test_calm_air_matches_compare_loop(small: dict) -> None:
    from jsbcub.compare import compare_loop
    rows = {r["controller"]: r for r in compare_loop("pitch")["rows"]}
    for c, v in small["aircraft"]["j3cub"]["loops"]["pitch"]["controllers"].items():
        assert v["calm_air"]["itae"] == pytest.approx(rows[c]["itae"], rel=1e-12)
        ok = (rows[c]["settling_time_s"] is not None and rows[c]["settling_time_s"] <= 1.5)
        assert v["calm_air"]["requirements"]["settling"] is ok


def test_paired_verdict_consistent(small: dict) -> None:
    p = small["aircraft"]["j3cub"]["loops"]["pitch"]["paired"]
    assert (p["a"], p["b"], p["metric"]) == ("fuzzy_pid_ga", "classic_pid", "itae")
    assert p["n"] + p["dropped"] == 8
    lo, hi = p["ci95"]
    assert lo <= p["mean_diff"] <= hi
    want = ("fuzzy PID + GA better" if hi < 0 else "classic PID better" if lo > 0
            else "no difference resolved")
    assert p["verdict"] == want
    assert rs.verdict([-2.0, -1.0]) == "fuzzy PID + GA better"
    assert rs.verdict([1.0, 2.0]) == "classic PID better"
    assert rs.verdict([-1.0, 2.0]) == "no difference resolved"
    assert rs.verdict(None) == "no pairs"


def test_written_atomically_with_provenance(small: dict, tmp_path: Path) -> None:
    path = rs.write_robustness(tmp_path / "out", small)
    d = json.loads(path.read_text())
    assert sorted(p.name for p in path.parent.iterdir()) == ["robustness.json"]
    assert d["provenance"]["seeds"] == {"montecarlo": 3}
    t = d["provenance"]["wall_s"]
    assert t["flights"] == 8 * 5 * 2 and t["flights_per_s_per_core"] > 0.0


def test_bad_input_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert rs.main(["--out", str(tmp_path / "x"), "--samples", "0"]) == 2
    assert "--samples" in capsys.readouterr().err
    assert rs.main(["--out", str(tmp_path / "x"), "--loops", "pich", "--samples", "1"]) == 2
    assert "valid: pitch, roll, yaw" in capsys.readouterr().err
    assert rs.main(["--out", str(tmp_path / "x"), "--extra", "pitch"]) == 2
    assert not (tmp_path / "x").exists()


def test_extra_controller_flies_the_same_samples(tmp_path: Path) -> None:
    """An extra controller with a comparison controller's gains scores as that controller
    on every sample (same draws, index by index), and is paired against our classic PID."""
    loop, spec = rs.load_extra(f"pitch=again:{ROOT / 'controllers/tuned/pitch_pid.json'}")
    assert (loop, spec.label, spec.kind) == ("pitch", "again", "pid")
    assert rs.load_extra(f"pitch={ROOT / 'controllers/tuned/pitch_pid.json'}")[1].label \
        == "ga_pid"
    with pytest.raises(rs.InputError, match="valid: a roll controller"):
        rs.load_extra(f"roll={ROOT / 'controllers/tuned/pitch_pid.json'}")
    d = rs.robustness_stats(samples=2, seed=5, workers=1, aircraft=("j3cub",),
                            loops=("pitch",), controllers=("ga_pid", "classic_pid"),
                            extra={"pitch": [spec]})
    cell = d["aircraft"]["j3cub"]["loops"]["pitch"]
    assert list(cell["controllers"]) == ["ga_pid", "classic_pid", "again"]
    a, g = cell["controllers"]["again"], cell["controllers"]["ga_pid"]
    for k in ("itae", "doublet_rms"):
        assert a["metrics"][k]["mean"] == pytest.approx(g["metrics"][k]["mean"], rel=1e-12)
    assert a["calm_air"]["itae"] == pytest.approx(g["calm_air"]["itae"], rel=1e-12)
    assert cell["paired"] is None and "fuzzy_pid_ga" in cell["not_paired"]
    (p,) = cell["paired_extra"]
    assert (p["a"], p["b"], p["n"]) == ("again", "classic_pid", 2)
    assert d["provenance"]["wall_s"]["flights"] == 2 * 3 * 2


def _synthetic(itae: dict[str, list[float]]) -> list[dict]:
    """Comparison-loop samples with the given step ITAE per controller and sample."""
    n = len(next(iter(itae.values())))
    return [{"index": i, "controllers": {c: {"diverged": False, "metrics": {"itae": v[i]}}
                                         for c, v in itae.items()}} for i in range(n)]


def test_four_way_pairs_each_tuned_label_with_classic_pid() -> None:
    """Each GA-tuned label is paired with classic_pid on its own samples, in the order
    tuned minus classic: a controller lower on every sample beats it, one higher loses."""
    import numpy as np
    rng = np.random.default_rng(0)
    classic = list(1.0 + rng.random(30))
    samples = _synthetic({
        "classic_pid": classic,
        "fuzzy_pid_ga": [c + 0.5 for c in classic],            # worse on every sample
        "ga_pid": [c + (0.1 if i % 2 else -0.1) for i, c in enumerate(classic)],   # tie
        "fuzzy_pid_ga_robust": [c - 0.25 for c in classic],    # better on every sample
        "ga_pid_robust": [2.0 * c for c in classic]})           # worse by classic's mean
    tv = rs.tuned_vs_classic(samples, list(samples[0]["controllers"]))
    assert "not_flown" not in tv
    assert {t: (v["kind"], v["objective"]) for t, v in tv.items()} == {
        "fuzzy_pid_ga": ("fuzzy-pid", "calm air"), "ga_pid": ("pid", "calm air"),
        "fuzzy_pid_ga_robust": ("fuzzy-pid", "robust"), "ga_pid_robust": ("pid", "robust")}
    for t, v in tv.items():
        assert (v["a"], v["b"], v["n"]) == (t, "classic_pid", 30)
    assert tv["fuzzy_pid_ga"]["mean_diff"] == pytest.approx(0.5, abs=1e-12)
    assert tv["fuzzy_pid_ga_robust"]["mean_diff"] == pytest.approx(-0.25, abs=1e-12)
    assert tv["ga_pid_robust"]["mean_diff"] == pytest.approx(sum(classic) / 30, rel=1e-12)
    assert tv["ga_pid"]["mean_diff"] == pytest.approx(0.0, abs=0.01)
    assert [tv[t]["beats_classic_pid"] for t in rs.TUNED] == [False, False, True, False]
    assert tv["fuzzy_pid_ga_robust"]["verdict"] == "fuzzy PID + GA (robust) better"
    assert tv["fuzzy_pid_ga"]["verdict"] == tv["ga_pid_robust"]["verdict"] \
        == "classic PID better"
    assert tv["ga_pid"]["verdict"] == "no difference resolved"
    # a label not flown is said so, the others still paired
    part = rs.tuned_vs_classic(samples, ["classic_pid", "fuzzy_pid_ga_robust"])
    assert set(part) == {"fuzzy_pid_ga_robust", "not_flown"}
    assert part["not_flown"] == ["fuzzy_pid_ga", "ga_pid", "ga_pid_robust"]


def test_robust_extras_fly_on_the_same_samples_under_their_labels() -> None:
    """Extras with the calm-air GA controllers' gains, labelled as the robust ones, pair with
    classic_pid exactly as the calm-air ones do (same draws index by index); the fuzzy PID's
    and the PID's differences are not swapped."""
    import dataclasses
    tuned = ROOT / "controllers" / "tuned"
    _, fz = rs.load_extra(f"pitch=x:{tuned / 'pitch_fuzzy_pid.json'}")
    _, pd = rs.load_extra(f"pitch=x:{tuned / 'pitch_pid.json'}")
    extra = {"pitch": [dataclasses.replace(fz, label="fuzzy_pid_ga_robust"),
                       dataclasses.replace(pd, label="ga_pid_robust")]}
    d = rs.robustness_stats(samples=2, seed=5, workers=1, aircraft=("j3cub",),
                            loops=("pitch",), extra=extra,
                            controllers=("fuzzy_pid_ga", "ga_pid", "classic_pid"))
    tv = d["aircraft"]["j3cub"]["loops"]["pitch"]["tuned_vs_classic"]
    assert "not_flown" not in tv
    for calm, robust in (("fuzzy_pid_ga", "fuzzy_pid_ga_robust"), ("ga_pid", "ga_pid_robust")):
        assert tv[robust]["n"] == tv[calm]["n"] == 2
        assert tv[robust]["mean_diff"] == pytest.approx(tv[calm]["mean_diff"], rel=1e-12)
        assert tv[robust]["ci95"] == pytest.approx(tv[calm]["ci95"], rel=1e-12)
    assert abs(tv["fuzzy_pid_ga"]["mean_diff"] - tv["ga_pid"]["mean_diff"]) > 1e-9
    assert d["verdicts"]["j3cub"]["pitch"] == {t: v["verdict"] for t, v in tv.items()}
    # the README block renders the four-way table from it
    from jsbcub import docblocks
    text = docblocks._four_way(d["aircraft"]["j3cub"]["loops"])
    assert all(f"`{t}`" in text for t in rs.TUNED)
    assert "Beats `classic_pid` with a 95 % interval below zero:" in text


def test_robustness_target_flies_each_loops_robust_records() -> None:
    """The robustness target's extras: per loop the robust fuzzy PID and the robust PID,
    each the output of its tune_LOOP_KIND_robust target, under the label its record holds;
    a robust label on a calm-air record or on the other kind is refused."""
    from jsbcub.reproduce import get_target
    argv = get_target("robustness").argv
    extras = [argv[i + 1] for i, a in enumerate(argv) if a == "--extra"]
    want = {(lp, rs.ROBUST_LABELS[kind]): f"controllers/tuned/robust/{lp}_{stem}.json"
            for lp in rs.LOOPS for kind, stem in (("fuzzy-pid", "fuzzy_pid"), ("pid", "pid"))}
    got = {}
    for e in extras:
        lp, rest = e.split("=", 1)
        label, file = rest.split(":", 1)
        got[(lp, label)] = file
    assert got == want
    for (lp, label), file in got.items():
        kind = "pid" if label == "ga_pid_robust" else "fuzzy_pid"
        t = get_target(f"tune_{lp}_{kind}_robust")
        assert file in t.outputs.values() and "--robust" in t.argv
        assert t.name in get_target("robustness").depends
        spec = rs.load_extra(f"{lp}={ROOT / file}")[1]      # the record's own label
        assert spec.label == label and spec.kind == rs.TUNED[label][0]
    with pytest.raises(rs.InputError, match="robust objective"):
        rs.load_extra(
            f"pitch=fuzzy_pid_ga_robust:{ROOT / 'controllers/tuned/pitch_fuzzy_pid.json'}")
    with pytest.raises(rs.InputError, match="a pid record"):
        rs.load_extra(
            f"pitch=ga_pid_robust:{ROOT / 'controllers/tuned/robust/pitch_fuzzy_pid.json'}")
