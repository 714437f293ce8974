"""The checkpoint file of a GA run: its format, reading and checking it.

Checkpoint (JSON, one file ``ga_checkpoint.json`` in ``checkpoint_dir``, rewritten atomically
after generation 0 and after every generation): format tag and version, the config, the
generation, the evaluation count, the full generator state (``bit_generator.state``), the
population, its costs and fitness, the history, the best individual, library versions and a
UTC time stamp, and optionally what the run optimises (``run``: e.g. the loop, controller
kind and objective of ``jsbcub tune``), checked on resume like the config. Non-finite
floats are stored as the strings "inf", "-inf", "nan"; finite floats use Python's round-trip
repr, so a resumed run continues bit for bit. ``GeneticAlgorithm.run()`` does not replace
an existing checkpoint unless told to (``overwrite=True``); ``resume()`` refuses a
checkpoint of another config or run, and one that does not match the declared schema
(:class:`jsbcub.schema.CheckpointFile`). Every input error is raised before the
checkpoint is touched: a refused resume leaves it byte-identical.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .config import GAConfig

__all__ = [
    "CHECKPOINT_NAME",
    "CheckpointError",
    "CheckpointMismatchError",
    "load_checkpoint",
    "verify_checkpoint",
]

CHECKPOINT_NAME = "ga_checkpoint.json"
FORMAT = "jsbcub.ga.checkpoint"
VERSION = 1


class CheckpointError(InputError):
    """A checkpoint that cannot be used: missing, corrupt, of another format, or (in
    :class:`CheckpointMismatchError`) of another run (exit 2)."""


class CheckpointMismatchError(CheckpointError):
    """The checkpoint was written by a run with a different configuration."""



def encode_float(v: float) -> float | str:
    v = float(v)
    if math.isfinite(v):
        return v
    return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")


def decode_float(v: float | str) -> float:
    if isinstance(v, str):
        if v not in ("inf", "-inf", "nan"):
            raise CheckpointError(f"bad float {v!r} in checkpoint")
        return float(v)
    return float(v)


def encode_floats(a: Iterable[float]) -> list[float | str]:
    return [encode_float(v) for v in a]


def decode_floats(a: Iterable[float | str]) -> np.ndarray:
    return np.array([decode_float(v) for v in a], dtype=float)



def load_checkpoint(checkpoint_dir: Path | str) -> dict[str, Any]:
    """The checkpoint in `checkpoint_dir` as a dict (plain JSON, nothing executed), checked
    against :class:`jsbcub.schema.CheckpointFile`."""
    from ..schema import CheckpointFile, read_json, validate
    path = Path(checkpoint_dir) / CHECKPOINT_NAME
    if not path.is_file():
        raise CheckpointError(f"{path}: no GA checkpoint there; valid: the folder of an "
                              f"interrupted run (it holds {CHECKPOINT_NAME})")
    try:
        data = read_json(path, "GA checkpoint")
    except InputError as exc:
        raise CheckpointError(str(exc)) from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise CheckpointError(f"{path}: format: not a {FORMAT} file; valid: a checkpoint "
                              f"written by jsbcub.ga")
    if data.get("version") != VERSION:
        raise CheckpointError(f"{path}: version: checkpoint version {data.get('version')!r}; "
                              f"valid: {VERSION} (the version this code reads)")
    try:
        validate(CheckpointFile, data, path)
    except InputError as exc:
        raise CheckpointError(str(exc)) from None
    return data


def _mismatch(path: Path | None, what: str, want: Mapping[str, Any],
              have: Mapping[str, Any]) -> CheckpointMismatchError:
    keys = sorted(set(want) | set(have), key=lambda k: (k not in want, k))
    diff = "; ".join(f"{k}: checkpoint {have.get(k)!r}, requested {want.get(k)!r}"
                     for k in keys if want.get(k) != have.get(k))
    return CheckpointMismatchError(f"{path}: {what}: the checkpoint is of another run "
                                   f"({diff}); valid: resume with the options it was started "
                                   f"with, or a fresh run in another folder")


def verify_checkpoint(checkpoint_dir: Path | str, config: GAConfig,
                      run: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The checkpoint of `checkpoint_dir` if it continues the run of `config` (and, if
    given, of `run`: what the run optimises); CheckpointError or CheckpointMismatchError
    otherwise. Reads only: nothing is written."""
    data = load_checkpoint(checkpoint_dir)
    path = Path(checkpoint_dir) / CHECKPOINT_NAME
    if run is not None:            # what it optimises first: the clearest difference
        got = data.get("run")
        if not isinstance(got, dict):
            raise CheckpointMismatchError(
                f"{path}: run: the checkpoint does not say what it optimises (written before "
                f"jsbcub recorded it); valid: a checkpoint that records {', '.join(run)}, or "
                f"a fresh run in another folder")
        if dict(run) != got:
            raise _mismatch(path, "run", dict(run), got)
    try:
        stored = GAConfig.from_dict(data["config"])
    except (KeyError, TypeError, ValueError) as exc:
        raise CheckpointError(f"{path}: config: unreadable ({exc}); valid: a GAConfig "
                              f"dict") from None
    want, have = config.to_dict(), stored.to_dict()
    if want != have:
        raise _mismatch(path, "config", want, have)
    return data
