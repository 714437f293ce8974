"""A real-coded genetic algorithm faithful to GAOT (the thesis's Matlab GA toolbox, ch. 6).

Conventions, stated once for the package:

- an individual is a 1-D float vector of genes (thesis: Kp, Ki, Kd), each within the
  [low, high] row of the search ``bounds``; the initial population is uniform in
  ``init_bounds`` (thesis [0 40], search [-100 100]);
- the user minimises a *cost*; like GAOT the GA maximises a *fitness*, a strictly decreasing
  transform of the cost (-cost by default, 1/(1+cost) as in the thesis): selection and
  elitism use ranks only (:mod:`.costs`);
- costs come from a batch evaluator ``evaluate(pop (n, genes)) -> (n,) costs`` in row order
  (in-process, process-pool and Dask backends in :mod:`.evaluators`, identical results);
- one seed -> one bit-identical run, also across a checkpoint/resume (:mod:`.engine`).

Defaults are the thesis's settings: population 80 (250 for plain PID), normGeomSelect 0.08,
arithXover 4, unifMutation 8, 220 generations (Appendix C: 70, MSE with an overshoot
penalty, ``objective="mse_overshoot"``).

Modules: :mod:`.operators` (GAOT operators), :mod:`.costs` (ITAE, IAE, ISE, MSE+overshoot,
fitness transforms), :mod:`.evaluators` (backends), :mod:`.config` (GAConfig, operator
specs, bounds), :mod:`.engine` (the loop), :mod:`.checkpoint` (the checkpoint file),
:mod:`.versus_de` (vs differential evolution), :mod:`.surrogate` (cheap test
objectives); :mod:`.plots` (convergence figures) is the presentation layer,
imported on its own (``from jsbcub.ga.plots import plot_history``), so that the GA
does not import matplotlib.
"""

from .costs import (
    ResponseCost,
    cost_functions,
    cost_to_fitness,
    fitness_transforms,
    get_cost_function,
    iae,
    ise,
    itae,
    mse,
    mse_overshoot,
    overshoot,
)
from .engine import (
    CHECKPOINT_NAME,
    GAOT_DEFAULT_MUTATIONS,
    THESIS_BOUNDS,
    THESIS_INIT_BOUNDS,
    CheckpointError,
    CheckpointMismatchError,
    GAConfig,
    GAHistory,
    GAResult,
    GeneticAlgorithm,
    OperatorSpec,
    load_checkpoint,
    resume,
    verify_checkpoint,
)
from .evaluators import (
    EVALUATOR_BACKENDS,
    DaskEvaluator,
    Evaluator,
    ProcessPoolEvaluator,
    SchedulerAddressError,
    SchedulerConnectionError,
    SerialEvaluator,
    make_evaluator,
)
from .operators import (
    arith_xover,
    multi_non_unif_mutation,
    non_unif_delta,
    non_unif_mutation,
    norm_geom_probabilities,
    norm_geom_select,
    ranks,
    unif_mutation,
)
from .surrogate import PaddedObjective, PIDSurrogate, ShiftedSphere
from .versus_de import Comparison, compare_with_de

__all__ = [
    "CHECKPOINT_NAME",
    "CheckpointError",
    "CheckpointMismatchError",
    "Comparison",
    "DaskEvaluator",
    "EVALUATOR_BACKENDS",
    "Evaluator",
    "GAConfig",
    "GAHistory",
    "GAOT_DEFAULT_MUTATIONS",
    "GAResult",
    "GeneticAlgorithm",
    "OperatorSpec",
    "PIDSurrogate",
    "PaddedObjective",
    "ProcessPoolEvaluator",
    "ResponseCost",
    "SchedulerAddressError",
    "SchedulerConnectionError",
    "SerialEvaluator",
    "ShiftedSphere",
    "THESIS_BOUNDS",
    "THESIS_INIT_BOUNDS",
    "arith_xover",
    "compare_with_de",
    "cost_functions",
    "cost_to_fitness",
    "fitness_transforms",
    "get_cost_function",
    "iae",
    "ise",
    "itae",
    "load_checkpoint",
    "verify_checkpoint",
    "make_evaluator",
    "mse",
    "mse_overshoot",
    "multi_non_unif_mutation",
    "non_unif_delta",
    "non_unif_mutation",
    "norm_geom_probabilities",
    "norm_geom_select",
    "overshoot",
    "ranks",
    "resume",
    "unif_mutation",
]
