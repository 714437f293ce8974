"""The robust GA objective (issue 14 item 4): AxisCost.turbulence_seeds and
`jsbcub tune --robust K`."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbcub.errors import InputError
from jsbcub.tuning import (
    AXES,
    AxisCost,
    default_fuzzy_scaling,
    genes_from_gains,
    load_tuned,
    robust_seeds,
    run_tuning,
)


def test_robust_seeds_deterministic() -> None:
    a = robust_seeds(1, 3)
    assert a == robust_seeds(1, 3) and len(a) == 3 and len(set(a)) == 3
    assert all(1 <= s < 2**31 - 1 for s in a)
    assert robust_seeds(2, 3) != a
    assert robust_seeds(1, 5)[:3] == a          # K seeds are the first K of a longer run
    assert robust_seeds(7, 0) == ()
    with pytest.raises(InputError, match="valid: an integer in 0..100"):
        robust_seeds(1, -1)


@pytest.mark.parametrize("kind", ["pid", "fuzzy-pid"])
def test_robust_cost_is_the_mean_of_the_conditions(kind: str) -> None:
    k1, k2 = default_fuzzy_scaling(AXES["pitch"]) if kind == "fuzzy-pid" else (None, None)
    x = genes_from_gains(load_tuned("pitch", kind)[0])
    seeds = robust_seeds(1, 2)
    calm = AxisCost("pitch", kind, k1=k1, k2=k2)
    robust = AxisCost("pitch", kind, k1=k1, k2=k2, turbulence_seeds=seeds)
    singles = [calm.cost_in(x, None)] + [calm.cost_in(x, s) for s in seeds]
    assert robust(x) == pytest.approx(math.fsum(singles) / 3, rel=1e-12)
    # the default objective is calm air alone, as before the option
    assert calm(x) == pytest.approx(singles[0], rel=1e-12)
    # gusts make the step harder to track: every turbulent condition costs more than calm
    assert all(c > singles[0] for c in singles[1:])
    assert robust(x) > calm(x)


def test_robust_diverged_is_inf(monkeypatch: pytest.MonkeyPatch) -> None:
    """A condition that diverges (single-condition cost +inf) makes the robust cost +inf."""
    calls: list[int | None] = []

    def fake(self, x, turbulence_seed=None):
        calls.append(turbulence_seed)
        return math.inf if turbulence_seed == 5 else 1.0
    monkeypatch.setattr(AxisCost, "cost_in", fake)
    assert AxisCost("pitch", turbulence_seeds=(3, 5, 7))(np.zeros(3)) == math.inf
    assert calls == [None, 3, 5]             # stops at the first diverged condition
    assert AxisCost("pitch", turbulence_seeds=(3, 7))(np.zeros(3)) == pytest.approx(1.0,
                                                                                    rel=1e-12)


def test_turbulence_seeds_checked() -> None:
    with pytest.raises(ValueError, match="turbulence_seeds"):
        AxisCost("pitch", turbulence_seeds=(-1,))
    assert AxisCost("pitch", turbulence_seeds=[3, np.int64(4)]).turbulence_seeds == (3, 4)


def test_robust_ga_same_on_serial_and_process(tmp_path) -> None:
    kw = dict(pop=6, gens=2, seed=4, robust=2, progress=False)
    a = run_tuning("pitch", "pid", backend="serial", workers=1, run_dir=tmp_path / "a", **kw)
    b = run_tuning("pitch", "pid", backend="process", workers=2, run_dir=tmp_path / "b", **kw)
    assert a["best_cost"] == pytest.approx(b["best_cost"], rel=1e-12)
    for k in ("kp", "ki", "kd"):
        assert a["controller"][k] == pytest.approx(b["controller"][k], rel=1e-12)
    assert a["controller"]["label"] == "ga_pid_robust"
    assert a["provenance"]["turbulence_seeds"] == list(robust_seeds(4, 2))
    # the record's cost is the robust objective at its genes
    cost = AxisCost("pitch", "pid", turbulence_seeds=robust_seeds(4, 2))
    x = genes_from_gains(load_tuned("pitch", "pid", tmp_path / "a")[0])
    assert cost(x) == pytest.approx(a["best_cost"], rel=1e-12)


def test_robust_refuses_install(tmp_path) -> None:
    with pytest.raises(InputError, match="--install with --robust"):
        run_tuning("pitch", "pid", pop=4, gens=1, robust=1, install=True,
                   run_dir=tmp_path / "r", progress=False)
    assert not (tmp_path / "r").exists()


def test_cli_robust_option(tmp_path, capsys) -> None:
    from jsbcub.cli import main
    with pytest.raises(SystemExit) as e:
        main(["tune", "pitch", "--robust", "101", "--out", str(tmp_path / "x")])
    assert e.value.code == 2
    assert "0..100" in capsys.readouterr().err
