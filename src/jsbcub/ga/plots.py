"""Convergence figures of the GA (matplotlib Agg, PNG written atomically).

matplotlib is imported on first use, so evaluation workers that import the package stay light.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from .engine import GAResult
    from .versus_de import Comparison

__all__ = ["plot_comparison", "plot_history"]


def _logy_if_positive(ax: Any, *series: np.ndarray) -> None:
    v = np.concatenate([np.asarray(s, dtype=float) for s in series])
    v = v[np.isfinite(v)]
    if v.size and np.all(v > 0):
        ax.set_yscale("log")


def plot_history(result: GAResult, path: Path | str, title: str = "") -> Path:
    """Left: best and mean cost vs generation; right: best cost vs evaluations."""
    from ..plots import plt, save_figure

    h = result.history
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    a1.plot(h.generation, h.best_cost, label="best")
    a1.plot(h.generation, h.mean_cost, label="mean (finite)", alpha=0.7)
    a1.set_xlabel("generation")
    a1.set_ylabel("cost")
    _logy_if_positive(a1, h.best_cost, h.mean_cost)
    a1.legend(fontsize=8)
    a2.step(h.evaluations, h.best_cost, where="post")
    a2.set_xlabel("evaluations")
    a2.set_ylabel("best cost")
    _logy_if_positive(a2, h.best_cost)
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
    fig.suptitle(title or f"GA (N={result.config.pop_size}, seed {result.config.seed}): "
                 f"best cost {result.cost:.6g}")
    fig.tight_layout()
    return save_figure(fig, path)


def plot_comparison(cmp: Comparison, path: Path | str, title: str = "") -> Path:
    """Best cost so far vs evaluations, GA and DE, with the budget marked."""
    from ..plots import plt, save_figure

    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(np.arange(1, cmp.ga_trace.size + 1), cmp.ga_trace, label="GA (GAOT)")
    ax.plot(np.arange(1, cmp.de_trace.size + 1), cmp.de_trace, label="differential_evolution")
    ax.axvline(cmp.budget, color="k", ls=":", lw=1, label=f"budget {cmp.budget}")
    ax.set_xlabel("evaluations")
    ax.set_ylabel("best cost so far")
    _logy_if_positive(ax, cmp.ga_trace, cmp.de_trace)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or f"GA {cmp.ga_best_cost:.6g} vs DE {cmp.de_best_cost:.6g} "
                 f"at {cmp.budget} evaluations")
    fig.tight_layout()
    return save_figure(fig, path)
