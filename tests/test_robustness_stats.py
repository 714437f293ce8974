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
