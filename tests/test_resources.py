"""The data resolver: source checkout, JSBCUB_DATA override, scenario names."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from jsbcub import resources
from jsbcub.cli import main
from jsbcub.resources import (
    ENV_VAR,
    DataNotFoundError,
    aircraft_dir,
    controllers_dir,
    data_root,
    is_source_checkout,
    resolve_scenario,
    scenarios_dir,
)

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def _no_override(monkeypatch):
    monkeypatch.delenv(ENV_VAR, raising=False)


def test_a_source_checkout_reads_the_work_tree():
    assert data_root() == REPO
    assert aircraft_dir() == REPO / "aircraft"
    assert controllers_dir() == REPO / "controllers"
    assert scenarios_dir() == REPO / "scripts" / "scenarios"
    assert (aircraft_dir() / "j3cub" / "j3cub.xml").is_file()
    assert is_source_checkout() is ((REPO / ".git").exists())


def test_module_constants_come_from_the_resolver():
    from jsbcub.airframe import AIRCRAFT_DIR
    from jsbcub.anfis.control import MODELS_DIR
    from jsbcub.fuzzy import CONTROLLERS_DIR
    from jsbcub.tuning import TUNED_DIR
    assert AIRCRAFT_DIR == aircraft_dir()
    assert CONTROLLERS_DIR == controllers_dir()
    assert TUNED_DIR == controllers_dir() / "tuned"
    assert MODELS_DIR == controllers_dir() / "anfis"


def _data_copy(root: Path, scenarios: str = "scenarios") -> Path:
    shutil.copytree(REPO / "aircraft", root / "aircraft")
    (root / "controllers").mkdir(parents=True)
    sc = root / scenarios
    sc.mkdir(parents=True)
    (sc / "mine.toml").write_text((REPO / "scripts" / "scenarios" / "pitch_step.toml")
                                  .read_text())
    return root


def test_the_env_var_overrides_the_data_root_at_call_time(tmp_path, monkeypatch):
    root = _data_copy(tmp_path / "data")
    monkeypatch.setenv(ENV_VAR, str(root))
    assert data_root() == root.resolve()
    assert scenarios_dir() == root.resolve() / "scenarios"
    assert resolve_scenario("mine") == root.resolve() / "scenarios" / "mine.toml"
    assert resources.bundled_scenarios() == ["mine"]
    assert is_source_checkout() is False
    with pytest.raises(DataNotFoundError, match="bundled scenarios .*: mine$"):
        resolve_scenario("pitch_step")
    from jsbcub.sim import Simulator
    sim = Simulator()                       # the aircraft of the override
    assert sim.model_dir == root.resolve() / "aircraft" / "j3cub"


def test_the_env_var_accepts_a_source_tree_layout(tmp_path, monkeypatch):
    root = _data_copy(tmp_path / "clone", scenarios="scripts/scenarios")
    monkeypatch.setenv(ENV_VAR, str(root))
    assert scenarios_dir() == root.resolve() / "scripts" / "scenarios"


def test_a_missing_env_folder_is_an_error_naming_the_variable(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv(ENV_VAR, str(tmp_path / "nope"))
    with pytest.raises(DataNotFoundError, match=f"^{ENV_VAR}=.*nope' is not an existing"):
        data_root()
    assert main(["trim", "--json"]) == 2
    err = capsys.readouterr().err
    assert ENV_VAR in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_scenario_names_and_paths(tmp_path, monkeypatch):
    bundled = scenarios_dir() / "pitch_step.toml"
    assert resolve_scenario("pitch_step") == bundled
    assert resolve_scenario("pitch_step.toml") == bundled
    assert resolve_scenario(bundled) == bundled
    monkeypatch.chdir(tmp_path)
    (tmp_path / "pitch_step.toml").write_text("x")    # an existing file is used as it is
    assert resolve_scenario("pitch_step.toml") == Path("pitch_step.toml")
    assert resolve_scenario("pitch_step") == bundled


@pytest.mark.parametrize("name, why", [
    ("no_such", r"scenario 'no_such' not found: no file .*no_such and no bundled no_such\.toml"),
    ("sub/pitch_step.toml", "scenario file not found: .*sub/pitch_step.toml"),
    ("", "empty scenario name"),
    ("..", "is a folder"),
])
def test_an_unknown_scenario_names_what_was_looked_for_and_the_bundled_ones(name, why):
    with pytest.raises(DataNotFoundError, match=why) as e:
        resolve_scenario(name)
    assert "pitch_step, " in str(e.value) and "heading_90" in str(e.value)


def test_fly_with_an_unknown_name_exits_2_with_the_bundled_names(capsys):
    assert main(["fly", "no_such_scenario"]) == 2
    err = capsys.readouterr().err
    assert "no_such_scenario" in err and "pitch_step" in err and "Traceback" not in err
