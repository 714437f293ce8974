"""Figures of a Monte Carlo run (jsbcub.montecarlo): histograms of its metrics.

The presentation layer: jsbcub.montecarlo imports this only when it writes its outputs.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["plot_metric_histograms", "MAX_PANELS"]

MAX_PANELS = 12


def _numeric_metrics(metrics: Any, prefix: str = "") -> dict[str, float]:
    """The finite numbers of a (nested) metrics dict by dotted path."""
    out: dict[str, float] = {}
    for k, v in metrics.items():
        if isinstance(v, dict):
            out |= _numeric_metrics(v, f"{prefix}{k}.")
        elif isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v):
            out[f"{prefix}{k}"] = float(v)
    return out


def _values(runs: list[dict[str, Any]], key: str) -> np.ndarray:
    return np.array([v for r in runs if not (r.get("diverged") or r.get("failed"))
                     for k, v in _numeric_metrics(r.get("metrics") or {}).items() if k == key])


def _hist_range(v: Any) -> tuple[float, float] | None:
    """None (numpy's own range) unless the values are (nearly) all equal: then a window
    about them, since numpy cannot split a span of a few ulps into bins."""
    lo, hi = float(v.min()), float(v.max())
    scale = max(abs(lo), abs(hi), 1e-12)
    if hi - lo > 1e-9 * scale:
        return None
    return lo - 1e-3 * scale, hi + 1e-3 * scale


def plot_metric_histograms(mc: Any, path: Path | str, title: str = "") -> Path:
    """One histogram per numeric metric (at most :data:`MAX_PANELS`) of the samples that
    flew (diverged and failed-trim samples left out, their count in the title); for a
    comparison loop the controllers overlaid. `mc`: a jsbcub.montecarlo.MonteCarlo."""
    from .plots import plt, save_figure
    samples = mc.samples
    if samples and "controllers" in samples[0]:
        groups = {c: [s["controllers"][c] for s in samples] for c in samples[0]["controllers"]}
    else:
        groups = {"": list(samples)}
    keys: list[str] = []
    for runs in groups.values():
        for r in runs:
            for k in _numeric_metrics(r.get("metrics") or {}):
                if k not in keys:
                    keys.append(k)
    keys = keys[:MAX_PANELS] or ["(no metrics)"]
    cols = min(3, len(keys))
    rows = math.ceil(len(keys) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.0 * rows), squeeze=False)
    for ax, key in zip(axes.flat, keys, strict=False):
        for label, runs in groups.items():
            v = _values(runs, key)
            if v.size:
                ax.hist(v, bins=min(30, max(5, int(math.sqrt(v.size)))), alpha=0.55,
                        label=label or None, range=_hist_range(v))
        ax.set_xlabel(key)
        ax.set_ylabel("samples")
        if len(groups) > 1:
            ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(keys):]:
        ax.set_visible(False)
    s = mc.summary
    fig.suptitle(title or f"{mc.run.get('target', '')}: {s['samples']} samples "
                 f"(seed {mc.run.get('seed')}, uncertainty {mc.run.get('uncertainty')}), "
                 f"{s.get('diverged', 0)} diverged", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)
