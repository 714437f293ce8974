"""What the commands write: provenance in every output, units in CSV headers, plain numbers
in history.csv, exactly --out, all-or-none output sets, the umask's file mode, and no
committed file changed without --install."""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from jsbcub.cli import main
from jsbcub.io import output_set, write_text
from jsbcub.provenance import PACKAGES, git_info, provenance
from jsbcub.resources import scenarios_dir

SCEN = scenarios_dir()
REPO = Path(__file__).resolve().parents[1]
PROVENANCE_KEYS = {"jsbcub", "git", "versions", "platform", "command", "date", "scenario",
                   "seeds"}
# keys that change from run to run: allowed only inside a `provenance` object
VOLATILE = {"wall_s", "wall_s_this_session", "date", "git", "versions", "command",
            "platform"}
UNIT_SUFFIXES = ("_s", "_m", "_mps", "_rad", "_radps", "_frac", "_n", "_rpm")


def check_provenance(p: dict) -> None:
    assert PROVENANCE_KEYS <= set(p)
    assert set(p["versions"]) == {"python", *PACKAGES}
    assert p["versions"]["numpy"] and p["versions"]["jsbsim"]
    assert p["git"]["commit"] == "unknown" or re.fullmatch(r"[0-9a-f]{40}",
                                                           p["git"]["commit"])
    assert p["command"]


def volatile_outside_provenance(obj, path: str = "") -> list[str]:
    """Paths of volatile keys anywhere in a JSON document except inside `provenance`."""
    found = []
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k == "provenance":
                continue
            if k in VOLATILE:
                found.append(f"{path}/{k}")
            found += volatile_outside_provenance(v, f"{path}/{k}")
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            found += volatile_outside_provenance(v, f"{path}[{i}]")
    return found


def tree_bytes(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*"))
            if p.is_file()}


# -- provenance() ---------------------------------------------------------------------------
def test_provenance_records_versions_command_scenario_hash_and_seeds(tmp_path):
    sc = SCEN / "pitch_step.toml"
    p = provenance(command=["jsbcub", "fly", "a b"], scenario=sc, seeds={"turbulence": 11},
                   extra={"made_by": "test", "seeds": {"x": 1}})
    check_provenance(p)
    assert p["command"] == "jsbcub fly 'a b'"
    assert p["scenario"] == {"file": str(sc),
                             "sha256": hashlib.sha256(sc.read_bytes()).hexdigest()}
    assert p["seeds"] == {"x": 1} and p["made_by"] == "test"          # extra wins
    assert provenance()["scenario"] is None and provenance()["seeds"] == {}
    assert provenance(scenario=tmp_path / "missing.toml")["scenario"]["sha256"] is None
    json.dumps(p, allow_nan=False)


def test_provenance_never_fails_without_git(monkeypatch):
    monkeypatch.setenv("PATH", "")               # no git executable
    git_info.cache_clear()
    try:
        assert git_info() == {"commit": "unknown", "dirty": None}
        check_provenance(provenance())
    finally:
        git_info.cache_clear()


def test_a_checkout_reports_its_commit():
    if not (REPO / ".git").exists():
        pytest.skip("not a git checkout")
    head = subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], capture_output=True,
                          text=True, check=True).stdout.strip()
    assert git_info()["commit"] == head and git_info()["dirty"] in (True, False)


# -- output sets and modes ------------------------------------------------------------------
def test_output_set_moves_everything_or_nothing(tmp_path):
    out = tmp_path / "run"
    with output_set(out) as stage:
        write_text(stage / "a.csv", "1\n")
        write_text(stage / "sub" / "b.json", "{}\n")
    assert tree_bytes(out) == {"a.csv": b"1\n", "sub/b.json": b"{}\n"}
    with pytest.raises(OSError, match="disk full"):
        with output_set(out) as stage:
            write_text(stage / "a.csv", "2\n")
            write_text(stage / "c.png", "x")
            raise OSError("disk full")           # the last write fails
    assert tree_bytes(out) == {"a.csv": b"1\n", "sub/b.json": b"{}\n"}   # as it was
    with output_set(out) as stage:               # into an existing folder: merged
        write_text(stage / "c.png", "y")
    assert set(tree_bytes(out)) == {"a.csv", "sub/b.json", "c.png"}
    assert [p.name for p in tmp_path.iterdir()] == ["run"]              # no staging left


def test_a_failed_last_write_leaves_no_csv_or_png(tmp_path, monkeypatch):
    import jsbcub.provenance
    from jsbcub.scenario import load_scenario, run_scenario

    def fail(*a, **k):
        raise OSError("no space left on device")
    monkeypatch.setattr(jsbcub.provenance, "write_provenance", fail)
    with pytest.raises(OSError, match="no space"):
        run_scenario(load_scenario(SCEN / "pitch_step.toml"), tmp_path / "fly")
    assert list(tmp_path.iterdir()) == []        # neither flight.csv nor flight.png


def test_output_set_refuses_a_file_as_folder(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(NotADirectoryError, match="not a folder"), output_set(tmp_path / "f"):
        pass


@pytest.mark.parametrize("umask, file_mode, dir_mode", [(0o022, 0o644, 0o755),
                                                       (0o077, 0o600, 0o700)])
def test_written_files_get_the_umask_mode(tmp_path, umask, file_mode, dir_mode):
    code = (f"import os; os.umask({umask:#o}); "
            "from pathlib import Path; from jsbcub.io import output_set, write_json; "
            f"write_json(Path({str(tmp_path)!r}) / 'one.json', {{}}); "
            f"s = output_set(Path({str(tmp_path)!r}) / 'set'); d = s.__enter__(); "
            "write_json(d / 'two.json', {}); s.__exit__(None, None, None)")
    subprocess.run([sys.executable, "-c", code], check=True)
    assert (tmp_path / "one.json").stat().st_mode & 0o777 == file_mode
    assert (tmp_path / "set" / "two.json").stat().st_mode & 0o777 == file_mode
    assert (tmp_path / "set").stat().st_mode & 0o777 == dir_mode


# -- CSV headers ----------------------------------------------------------------------------
def test_flight_csv_header_carries_units_and_reads_back(tmp_path):
    assert main(["fly", str(SCEN / "pitch_step.toml"), "--out", str(tmp_path)]) == 0
    with open(tmp_path / "flight.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header[0] == "t_s"
    for col in ("u_mps", "q_radps", "theta_rad", "x_n_m", "cmd_elevator_delta_rad",
                "cmd_throttle_delta_frac", "pos_elevator_rad", "pos_throttle_frac",
                "wind_n_mps", "gust_q_radps", "ref_theta_rad", "ref_altitude_m",
                "ref_airspeed_mps", "propeller_rpm", "thrust_n"):
        assert col in header
    assert all(c.endswith(UNIT_SUFFIXES) for c in header), header
    assert all(math.isfinite(float(v)) for v in rows[1])
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    check_provenance(metrics["provenance"])
    assert metrics["provenance"]["scenario"]["sha256"] == hashlib.sha256(
        (SCEN / "pitch_step.toml").read_bytes()).hexdigest()
    assert volatile_outside_provenance(metrics) == []
    prov = json.loads((tmp_path / "provenance.json").read_text())["provenance"]
    assert prov == metrics["provenance"]


def test_flight_log_signals_by_column_or_short_name(fresh_sim):
    from jsbcub.flight import fly
    from jsbcub.trim import trim
    trim(fresh_sim, airspeed=15.0, altitude=150.0)
    log = fly(fresh_sim, 0.2)
    for col, short in (("theta_rad", "theta"), ("q_radps", "q"), ("t_s", "time_s"),
                       ("cmd_elevator_delta_rad", "cmd_elevator"),
                       ("pos_throttle_frac", "pos_throttle"), ("propeller_rpm", "rpm"),
                       ("wind_n_mps", "wind_north_mps")):
        assert np.array_equal(log.signal(col), log.signal(short))
    with pytest.raises(KeyError, match="theta_rad"):
        log.signal("nosuch")


# -- tune: history, --out, no overwrite without --install -----------------------------------
def test_tune_writes_its_run_folder_only_and_installs_only_when_asked(tmp_path, capsys,
                                                                     monkeypatch):
    import jsbcub.tuning
    committed = jsbcub.tuning.installed_tuned_dir()
    before = tree_bytes(committed)
    out = tmp_path / "run"
    argv = ["tune", "pitch", "--pop", "4", "--gens", "1", "--workers", "1", "--seed", "2",
            "--quiet", "--out", str(out)]
    assert main([*argv, "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    check_provenance(rec["provenance"])
    assert rec["provenance"]["ga_config"]["pop_size"] == 4
    assert volatile_outside_provenance(rec) == []
    assert tree_bytes(committed) == before                         # nothing committed moved
    assert {p.name for p in out.iterdir()} >= {"pitch_pid.json", "history.csv",
                                              "history.png", "provenance.json",
                                              "ga_checkpoint.json"}
    assert json.loads((out / "pitch_pid.json").read_text()) == rec
    text = (out / "history.csv").read_text()
    assert "np." not in text
    rows = list(csv.DictReader(text.splitlines()))
    assert [int(r["generation"]) for r in rows] == [0, 1]
    for r in rows:
        assert float(r["best_cost"]) <= float(r["mean_cost"])
    assert float(rows[-1]["best_cost"]) == pytest.approx(rec["best_cost"], rel=1e-15)
    # --install: the same record replaces the installed file (here a stand-in folder)
    monkeypatch.setattr(jsbcub.tuning, "installed_tuned_dir", lambda: tmp_path / "inst")
    assert main([*argv[:-1], str(tmp_path / "run2"), "--install"]) == 0
    assert "installed" in capsys.readouterr().out
    inst = json.loads((tmp_path / "inst" / "pitch_pid.json").read_text())
    assert inst["controller"] == rec["controller"]
    assert tree_bytes(committed) == before


# -- build-aircraft -------------------------------------------------------------------------
def test_build_aircraft_writes_out_only(tmp_path, capsys):
    from jsbcub.cli.aircraft import installed_aircraft_dir
    installed = installed_aircraft_dir()
    before = tree_bytes(installed)
    assert main(["build-aircraft", "--out", str(tmp_path)]) == 0
    assert {p.name for p in tmp_path.iterdir()} == {"j3cub.xml", "README.md", "Systems",
                                                   "provenance.json"}
    assert {p.name for p in (tmp_path / "Systems").iterdir()} == {"jsbcub_autopilot.xml"}
    assert tree_bytes(installed) == before
    for f in ("j3cub.xml", "Systems/jsbcub_autopilot.xml"):
        assert (tmp_path / f).read_bytes() == (installed / f).read_bytes()
    check_provenance(json.loads((tmp_path / "provenance.json").read_text())["provenance"])


# -- anfis fly --out exactly ----------------------------------------------------------------
def test_anfis_fly_writes_exactly_out_with_provenance(tmp_path, capsys):
    assert main(["anfis", "fly", "pitch", "--out", str(tmp_path), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    check_provenance(d["provenance"])
    assert d["provenance"]["seeds"]["turbulence"] is None
    assert {p.name for p in tmp_path.iterdir()} == {"flight.csv", "flight.png",
                                                   "metrics.json", "provenance.json"}


def test_no_staging_folder_is_left_after_a_command(tmp_path):
    assert main(["fly", str(SCEN / "pitch_step.toml"), "--out", str(tmp_path / "a")]) == 0
    assert [p.name for p in tmp_path.iterdir()] == ["a"]
    assert os.listdir(tmp_path / "a")


# -- anfis train: --out, --install ----------------------------------------------------------
def test_anfis_train_writes_out_and_installs_only_when_asked(tmp_path, capsys):
    from jsbcub.anfis.control import MODELS_DIR, models_dir
    before = tree_bytes(MODELS_DIR)
    out, inst = tmp_path / "run", tmp_path / "installed"
    argv = ["anfis", "train", "pitch", "--epochs", "1", "--flights", "2", "--duration", "3",
            "--no-plots", "--out", str(out), "--json"]
    assert main(argv) == 0
    res = json.loads(capsys.readouterr().out)
    check_provenance(res["provenance"])
    assert res["provenance"]["wall_s"] > 0 and volatile_outside_provenance(res) == []
    files = {"pitch.json", "data/pitch.npz", "data/pitch.json", "summary.json",
             "provenance.json"}
    assert set(tree_bytes(out)) == files
    doc = json.loads((out / "pitch.json").read_text())
    check_provenance(doc["provenance"])
    assert doc["provenance"]["data"] == "data/pitch.npz"         # relative: the same anywhere
    data = json.loads((out / "data" / "pitch.json").read_text())
    check_provenance(data["provenance"])
    assert volatile_outside_provenance(doc) == volatile_outside_provenance(data) == []
    assert tree_bytes(MODELS_DIR) == before
    with models_dir(inst):                       # a stand-in for controllers/anfis
        assert main([*argv[:-1], "--install"]) == 0
    assert "installed" in capsys.readouterr().out
    got = tree_bytes(inst)
    assert set(got) == {"pitch.json", "data/pitch.npz", "data/pitch.json"}
    assert got["data/pitch.npz"] == (out / "data" / "pitch.npz").read_bytes()   # reused
    assert tree_bytes(MODELS_DIR) == before


def test_unwritable_out_fails_before_the_flight_naming_out(
        capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    """A folder nobody can write in (/proc, even for root) is refused up front, before any
    simulator is built: one line naming --out, exit 2."""
    import jsbcub.sim

    def no_work(*a: object, **k: object) -> None:
        raise AssertionError("a simulator was built before --out was checked")
    monkeypatch.setattr(jsbcub.sim.Simulator, "__init__", no_work)
    assert main(["fly", "pitch_step", "--out", "/proc/jsbcub-out/x"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "/proc/jsbcub-out/x" in err and "cannot write" in err
