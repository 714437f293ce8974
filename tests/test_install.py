"""Installs anywhere: the wheel, built from this tree, installed with constraints.txt into a
fresh venv, flies from a folder outside the repository with its bundled data.

Slow (~40 s, mostly pip installing the pinned dependencies from its cache) but
part of the default run: a missing package-data file or a path found from the source tree
shows up only here.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[1]
DATA = {"aircraft": "aircraft", "controllers": "controllers", "scripts/scenarios": "scenarios"}
SKIP = {".git", ".venv", "out", "runs", "build", "dist", "__pycache__", ".pytest_cache",
        ".ruff_cache"}


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items()
           if k not in ("JSBCUB_DATA", "PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    return env


def _run(argv: list[str | Path], cwd: Path, timeout: float = 900) -> subprocess.CompletedProcess:
    p = subprocess.run([str(a) for a in argv], cwd=cwd, env=_env(), capture_output=True,
                       text=True, timeout=timeout, check=False)
    assert p.returncode == 0, f"{argv} exit {p.returncode}\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}"
    return p


def _source_files() -> list[str]:
    """The tree as a clone would have it: tracked and untracked-but-not-ignored files (all
    files but caches and outputs where this is not a git checkout)."""
    if (REPO / ".git").exists() and shutil.which("git"):
        out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others",
                              "--exclude-standard"], cwd=REPO, capture_output=True,
                             check=True).stdout.decode()
        return sorted(f for f in out.split("\0") if f and (REPO / f).is_file())
    return sorted(str(p.relative_to(REPO)) for p in REPO.rglob("*")
                  if p.is_file() and not SKIP & set(p.relative_to(REPO).parts))


@pytest.fixture(scope="module")
def install(tmp_path_factory) -> dict[str, Path]:
    base = tmp_path_factory.mktemp("install")
    assert not base.resolve().is_relative_to(REPO)
    # build from a copy: an in-tree build would leave build/ and egg-info in the checkout
    src = base / "src"
    files = _source_files()
    for f in files:
        (src / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / f, src / f)
    _run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", base / "dist", src],
         cwd=base)
    wheel = next((base / "dist").glob("jsbcub-*.whl"))
    venv = base / "venv"
    _run([sys.executable, "-m", "venv", venv], cwd=base)
    py = venv / "bin" / "python"
    _run([py, "-m", "pip", "install", "-q", "-c", REPO / "constraints.txt", wheel], cwd=base)
    work = base / "work"                 # the user's folder: nothing of the repository here
    work.mkdir()
    return {"wheel": wheel, "venv": venv, "py": py, "jsbcub": venv / "bin" / "jsbcub",
            "work": work, "files": files}


def test_the_wheel_holds_every_data_file_and_module(install):
    names = set(zipfile.ZipFile(install["wheel"]).namelist())
    want = []
    for f in install["files"]:
        for folder, packaged in DATA.items():
            if f.startswith(folder + "/"):
                want.append(f"jsbcub/_data/{packaged}/{f[len(folder) + 1:]}")
        if f.startswith("src/jsbcub/") and f.endswith(".py"):
            want.append(f[len("src/"):])
    assert len(want) > 60
    assert sorted(set(want) - names) == []


def test_the_installed_package_uses_its_bundled_data(install):
    out = _run([install["py"], "-c", "import json, jsbcub, jsbcub.resources as r; print(json."
                "dumps([jsbcub.__file__, str(r.data_root()), r.is_source_checkout()]))"],
               cwd=install["work"]).stdout
    module, root, checkout = json.loads(out)
    site = install["venv"].resolve()
    assert Path(module).resolve().is_relative_to(site)
    assert Path(root).resolve().is_relative_to(site) and Path(root).name == "_data"
    assert checkout is False
    assert "usage" in _run([install["py"], "-m", "jsbcub", "--help"], cwd=install["work"]).stdout


def test_trim_json_from_outside_the_repository(install):
    d = json.loads(_run([install["jsbcub"], "trim", "--json"], cwd=install["work"]).stdout)
    assert d["airspeed_mps"] == pytest.approx(15.0, abs=1e-6)
    assert d["altitude_m"] == pytest.approx(150.0, abs=1e-6)
    assert d["theta_rad"] == pytest.approx(d["alpha_rad"], abs=1e-6)    # level: gamma = 0
    assert 0.0 < d["alpha_rad"] < 0.1 and 0.0 < d["throttle"] < 1.0
    assert d["lift_n"] == pytest.approx(53.92, rel=0.02)                 # thesis Table 3.2
    assert max(abs(v) for v in d["residuals"].values()) < 1e-6


def test_fly_a_bundled_scenario_by_name(install):
    work = install["work"]
    d = json.loads(_run([install["jsbcub"], "fly", "pitch_step", "--json"], cwd=work).stdout)
    assert d["scenario"] == "pitch_step" and d["diverged"] is False
    m = d["metrics"]["theta"]
    assert m["settling_time_s"] < 2.0 and m["overshoot_pct"] < 20.0
    csv = work / "out" / "fly" / "pitch_step" / "flight.csv"       # default out/ in the cwd
    header, *rows = csv.read_text().splitlines()
    cols = header.split(",")
    col = "theta_rad" if "theta_rad" in cols else "theta"
    theta = [float(r.split(",")[cols.index(col)]) for r in rows]
    assert theta[-1] - theta[0] == pytest.approx(0.087, abs=0.005)    # the 0.087 rad step


def test_compare_pitch_with_the_bundled_tuned_controllers(install):
    d = json.loads(_run([install["jsbcub"], "compare", "pitch", "--json"],
                        cwd=install["work"]).stdout)
    rows = {r["controller"]: r for r in d["rows"]}
    assert {"fuzzy_pid_ga", "fuzzy_pid", "ga_pid", "classic_pid", "thesis_classic_pid"} \
        <= set(rows)
    assert d["not_tuned"] == []
    for r in rows.values():
        assert r["diverged"] is False
        assert r["settling_min"] < 0.087 < r["settling_max"]
    tuned = json.loads((REPO / "controllers" / "tuned" / "pitch_pid.json").read_text())
    assert rows["ga_pid"]["kp"] == pytest.approx(tuned["controller"]["kp"], rel=1e-12)
