"""ANFIS (thesis chapter 7): first-order Takagi-Sugeno models, grid partition, hybrid
learning, JSON files with provenance, and the chapter's figures; flight controllers that
learn the classical autopilot, their data and their command.

    from jsbcub.anfis import ANFIS
    model = ANFIS(n_inputs=3, n_mfs=3, mf="gauss", order=1)   # 27 rules
    history = model.fit(X, y, epochs=30, X_check=Xc, y_check=yc)
    model.save("controllers/anfis_pitch.json", provenance={"data": "..."})

    from jsbcub.anfis import build_anfis_loop, record_dataset, train_controller
    train_controller("pitch")                 # data -> controllers/anfis/pitch.json
    loop = build_anfis_loop("pitch", trim)    # an autopilot Loop (scenario: "anfis:pitch")

Conventions are stated once, in :mod:`jsbcub.anfis.model` (models),
:mod:`jsbcub.anfis.data` (datasets) and :mod:`jsbcub.anfis.control` (controllers). The
controller and data names load on first use (they import the simulator stack).
"""

from .model import (
    ANFIS,
    FORMAT_VERSION,
    MF_PARAMS,
    NotFittedError,
    StepSizeRule,
    TrainingHistory,
    ape,
    rmse,
)

# controllers and data: imported lazily (PEP 562), they pull in scipy and JSBSim
_LAZY = {
    "ANFISController": "control", "ControllerSpec": "control", "Features": "control",
    "SPECS": "control", "available_controllers": "control", "build_anfis_loop": "control",
    "load_controller": "control", "train_controller": "train", "scenario_dict": "train",
    "trained_controllers": "control",
    "Dataset": "data", "record_dataset": "data",
}

__all__ = [
    "ANFIS",
    "FORMAT_VERSION",
    "MF_PARAMS",
    "NotFittedError",
    "StepSizeRule",
    "TrainingHistory",
    "ape",
    "rmse",
    *_LAZY,
]


def __getattr__(name: str):
    if name in _LAZY:
        import importlib
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value      # resolved once (and then visible to pdoc)
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
