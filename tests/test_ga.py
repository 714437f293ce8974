"""The GAOT re-implementation: operators against their formulas, reproducibility, checkpoints,
backends, and convergence against known optima and differential evolution."""

from __future__ import annotations

import io
import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from jsbcub.ga import (
    CHECKPOINT_NAME,
    GAOT_DEFAULT_MUTATIONS,
    CheckpointError,
    CheckpointMismatchError,
    GAConfig,
    GAResult,
    GeneticAlgorithm,
    OperatorSpec,
    PIDSurrogate,
    ProcessPoolEvaluator,
    ResponseCost,
    SerialEvaluator,
    ShiftedSphere,
    arith_xover,
    compare_with_de,
    cost_functions,
    get_cost_function,
    iae,
    ise,
    itae,
    load_checkpoint,
    make_evaluator,
    mse,
    mse_overshoot,
    multi_non_unif_mutation,
    non_unif_mutation,
    norm_geom_probabilities,
    norm_geom_select,
    overshoot,
    ranks,
    resume,
    unif_mutation,
)
from jsbcub.ga.costs import OVERSHOOT_PENALTY, THESIS_DEATH_PENALTY


def rng_of(seed: int) -> np.random.Generator:
    return np.random.Generator(np.random.PCG64(seed))


BOUNDS = np.array([[-1.0, 2.0], [0.0, 10.0], [-50.0, -20.0]])
SPHERE = ShiftedSphere()


def assert_same_run(a: GAResult, b: GAResult) -> None:
    """Bit-for-bit equality of two results (arrays compared exactly, inf == inf)."""
    assert np.array_equal(a.x, b.x) and a.cost == b.cost
    assert np.array_equal(a.population, b.population)
    assert np.array_equal(a.costs, b.costs)
    assert a.generation == b.generation and a.n_evaluations == b.n_evaluations
    assert a.rng_state == b.rng_state
    for k in ("generation", "evaluations", "best_cost", "mean_cost", "best_fitness",
              "mean_fitness"):
        assert np.array_equal(getattr(a.history, k), getattr(b.history, k), equal_nan=True), k


def sphere_with_holes(pop: np.ndarray) -> np.ndarray:
    """A batch objective with NaN (-> +inf) regions, to exercise non-finite checkpoints."""
    c = SPHERE.batch(pop)
    return np.where(np.any(pop > 30.0, axis=1), np.nan, c)


# -- operators --------------------------------------------------------------------------


def test_norm_geom_probabilities_follow_the_formula_and_sum_to_one():
    fit = np.array([0.3, -2.0, 5.0, 1.0, 1.0, -7.0])
    q, n = 0.08, 6
    r = ranks(fit)
    # best (5.0) rank 1, worst (-7) rank 6; of the tie the lower index ranks worse (GAOT sort)
    assert r.tolist() == [4, 5, 1, 3, 2, 6]
    p = norm_geom_probabilities(fit, q)
    qn = q / (1 - (1 - q) ** n)
    assert p == pytest.approx(qn * (1 - q) ** (r - 1), rel=1e-15)
    assert p.sum() == pytest.approx(1.0, abs=1e-15)
    with pytest.raises(ValueError, match="q must be in"):
        norm_geom_probabilities(fit, 1.2)


def test_norm_geom_select_frequencies_follow_rank_probabilities():
    n, q, reps = 8, 0.2, 5000
    fit = rng_of(1).permutation(n).astype(float)
    rng = rng_of(2)
    counts = np.zeros(n)
    for _ in range(reps):
        idx = norm_geom_select(fit, q, rng)
        assert np.all(np.diff(idx) >= 0)        # GAOT's roulette returns index order
        counts += np.bincount(idx, minlength=n)
    expected = norm_geom_probabilities(fit, q) * n * reps
    chi2 = float(np.sum((counts - expected) ** 2 / expected))
    assert chi2 < 24.32                          # chi-square, 7 dof, p = 0.001
    by_rank = counts[np.argsort(ranks(fit))]
    assert np.all(np.diff(by_rank) < 0)          # monotone in rank


def test_arith_xover_children_are_complementary_convex_combinations():
    p1, p2 = np.array([1.0, -3.0, 20.0]), np.array([-5.0, 7.0, 20.0])
    for seed in range(20):
        c1, c2 = arith_xover(p1, p2, rng_of(seed))
        a = rng_of(seed).random()
        np.testing.assert_allclose(c1, a * p1 + (1 - a) * p2, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(c2, (1 - a) * p1 + a * p2, rtol=1e-12, atol=1e-12)
        assert c1 + c2 == pytest.approx(p1 + p2, abs=1e-13)
        lo, hi = np.minimum(p1, p2), np.maximum(p1, p2)
        assert np.all((lo <= c1) & (c1 <= hi) & (lo <= c2) & (c2 <= hi))


def test_unif_mutation_redraws_exactly_one_gene_uniformly_within_bounds():
    x = np.array([0.5, 5.0, -30.0])
    rng = rng_of(3)
    chosen, values = [], [[], [], []]
    for _ in range(3000):
        m = unif_mutation(x, BOUNDS, rng)
        diff = np.flatnonzero(m != x)
        assert diff.size == 1
        i = int(diff[0])
        chosen.append(i)
        values[i].append(m[i])
        assert BOUNDS[i, 0] <= m[i] <= BOUNDS[i, 1]
    assert np.bincount(chosen).tolist() == pytest.approx([1000] * 3, abs=120)
    for i, v in enumerate(values):   # uniform on [lo, hi]: mean mid-range, spread to the ends
        lo, hi = BOUNDS[i]
        assert np.mean(v) == pytest.approx((lo + hi) / 2, abs=0.06 * (hi - lo))
        assert min(v) < lo + 0.01 * (hi - lo) and max(v) > hi - 0.01 * (hi - lo)
    # the draws are (gene index, u), in that order
    r = rng_of(9)
    i, u = r.integers(3), r.random()
    m = unif_mutation(x, BOUNDS, rng_of(9))
    assert m[i] == pytest.approx(BOUNDS[i, 0] + u * (BOUNDS[i, 1] - BOUNDS[i, 0]), rel=1e-12)


def test_non_unif_mutation_matches_delta_formula_and_shrinks_with_generation():
    x = np.array([0.5, 5.0, -30.0])
    gmax, b = 100, 3.0
    for seed in range(30):
        g = seed * 3
        m = non_unif_mutation(x, BOUNDS, g, gmax, b, rng_of(seed))
        r = rng_of(seed)
        i, up, u = r.integers(3), r.random() < 0.5, r.random()
        lo, hi = BOUNDS[i]
        y = hi - x[i] if up else x[i] - lo
        delta = y * (u * (1 - g / gmax)) ** b
        expect = x.copy()
        expect[i] = x[i] + delta if up else x[i] - delta
        np.testing.assert_allclose(m, expect, rtol=1e-12, atol=1e-12)
    mean_step = []
    for g in (0, 50, 90, 100):
        rng = rng_of(4)
        steps = []
        for _ in range(2000):
            m = non_unif_mutation(x, BOUNDS, g, gmax, b, rng)
            assert np.all((BOUNDS[:, 0] <= m) & (m <= BOUNDS[:, 1]))
            d = np.abs(m - x)
            rel = d / (BOUNDS[:, 1] - BOUNDS[:, 0])
            assert np.all(rel <= (1 - g / gmax) ** b + 1e-15)
            steps.append(rel.sum())
        mean_step.append(np.mean(steps))
    assert mean_step[0] > mean_step[1] > mean_step[2] > 0
    assert mean_step[3] == pytest.approx(0.0, abs=1e-15)


def test_multi_non_unif_mutation_moves_every_gene_within_bounds():
    x = np.array([0.5, 5.0, -30.0])
    m = multi_non_unif_mutation(x, BOUNDS, 10, 100, 3.0, rng_of(5))
    r = rng_of(5)
    expect = x.copy()
    for i in range(3):
        up, u = r.random() < 0.5, r.random()
        lo, hi = BOUNDS[i]
        delta = (hi - x[i] if up else x[i] - lo) * (u * 0.9) ** 3
        expect[i] = x[i] + delta if up else x[i] - delta
    np.testing.assert_allclose(m, expect, rtol=1e-12, atol=1e-12)
    rng = rng_of(6)
    for _ in range(500):
        m = multi_non_unif_mutation(x, BOUNDS, 10, 100, 3.0, rng)
        assert np.all(m != x)
        assert np.all((BOUNDS[:, 0] <= m) & (m <= BOUNDS[:, 1]))


# -- cost functions ---------------------------------------------------------------------


def test_cost_functions_match_the_analytic_integrals_of_an_exponential_error():
    t = np.linspace(0.0, 5.0, 50001)
    e = np.exp(-t)
    y = 1.0 - e
    assert iae(t, e, y) == pytest.approx(1 - math.exp(-5), rel=1e-7)
    assert ise(t, e, y) == pytest.approx((1 - math.exp(-10)) / 2, rel=1e-7)
    assert itae(t, e, y) == pytest.approx(1 - 6 * math.exp(-5), rel=1e-7)
    assert itae(t + 7.0, e, y) == pytest.approx(itae(t, e, y), rel=1e-12)  # from t[0]
    assert mse(t, e, y) == pytest.approx(np.mean(e * e), rel=1e-14)
    assert overshoot(t, e, y) == pytest.approx(0.0, abs=1e-12)
    assert itae(t, np.where(t > 1, np.nan, e), y) == math.inf
    assert set(cost_functions) == {"itae", "iae", "ise", "mse", "mse_overshoot"}
    assert get_cost_function("itae") is itae
    with pytest.raises(ValueError, match="unknown objective 'itea'; valid objectives: "
                                         "iae, ise, itae, mse, mse_overshoot"):
        get_cost_function("itea")


def test_mse_overshoot_penalises_only_beyond_5_percent():
    t = np.linspace(0, 2, 201)
    r = 0.087
    for peak, penalised in ((0.04, False), (0.05, False), (0.08, True)):
        y = r * (1 - np.exp(-20 * t)) + r * peak * np.exp(-((t - 1) / 0.1) ** 2)
        e = r - y
        assert overshoot(t, e, y) == pytest.approx(peak, rel=1e-6)
        cost = mse_overshoot(t, e, y)
        m = mse(t, e, y)
        if penalised:
            mp = overshoot(t, e, y)
            assert cost == pytest.approx(m + OVERSHOOT_PENALTY * (1 + mp - 0.05), rel=1e-12)
            assert mse_overshoot(t, e, y, death=True) == THESIS_DEATH_PENALTY
        else:
            assert cost == pytest.approx(m, rel=1e-12)
    # a negative step overshoots downwards
    y = -r * (1 - np.exp(-20 * t)) - r * 0.1 * np.exp(-((t - 1) / 0.1) ** 2)
    assert overshoot(t, -r - y, y) == pytest.approx(0.1, rel=1e-6)


def _overshooting_step(x: np.ndarray):
    """Step response with x[0] overshoot (fraction), or None (diverged) for x[0] < 0."""
    if x[0] < 0:
        return None
    t = np.linspace(0, 2, 201)
    y = 1 - np.exp(-20 * t) + x[0] * np.exp(-((t - 1) / 0.1) ** 2)
    return t, 1 - y, y


def test_response_cost_applies_the_named_objective_with_its_options():
    t, e, y = _overshooting_step(np.array([0.1]))
    assert ResponseCost(_overshooting_step, "iae")(np.array([0.1])) == pytest.approx(iae(t, e, y),
                                                                         rel=1e-12)
    loose = ResponseCost(_overshooting_step, "mse_overshoot", {"limit": 0.2})
    assert loose(np.array([0.1])) == pytest.approx(mse(t, e, y), rel=1e-12)
    assert ResponseCost(_overshooting_step, "mse_overshoot")(np.array([0.1])) > 1e6
    assert loose(np.array([-1.0])) == math.inf
    with pytest.raises(ValueError, match="unknown objective 'ITAE'"):
        ResponseCost(_overshooting_step, "ITAE")


# -- the GA loop ------------------------------------------------------------------------


def test_one_generation_replays_gaot_order_by_hand():
    cfg = GAConfig(bounds=((-5, 5), (-5, 5)), init_bounds=((0, 2), (0, 2)), pop_size=6,
                   generations=4, crossovers=(OperatorSpec("arithXover", 2),),
                   mutations=(OperatorSpec("multiNonUnifMutation", 1, b=2.0),
                              OperatorSpec("nonUnifMutation", 1),
                              OperatorSpec("unifMutation", 2)), seed=5)
    sphere = ShiftedSphere((1.0, -1.0))
    res = GeneticAlgorithm(cfg, sphere.batch, progress=False).run(stop_after=1)

    b = np.array(cfg.bounds)
    rng = rng_of(5)
    pop = 0.0 + rng.random((6, 2)) * 2.0
    costs = sphere.batch(pop)
    ib = int(np.argmax(-costs))
    best_x, best_c = pop[ib].copy(), costs[ib]
    sel = norm_geom_select(-costs, 0.08, rng)
    pop, costs = pop[sel], costs[sel]
    before = pop.copy()
    for _ in range(2):
        i, j = rng.integers(6), rng.integers(6)
        pop[i], pop[j] = arith_xover(pop[i], pop[j], rng)
    i = rng.integers(6)
    pop[i] = multi_non_unif_mutation(pop[i], b, 1, 4, 2.0, rng)
    i = rng.integers(6)
    pop[i] = non_unif_mutation(pop[i], b, 1, 4, 3.0, rng)
    for _ in range(2):
        i = rng.integers(6)
        pop[i] = unif_mutation(pop[i], b, rng)
    changed = np.any(pop != before, axis=1)
    costs[changed] = sphere.batch(pop[changed])
    iw = int(np.argmin(-costs))
    pop[iw], costs[iw] = best_x, best_c

    assert np.array_equal(res.population, pop) and np.array_equal(res.costs, costs)
    assert res.n_evaluations == 6 + int(changed.sum())
    assert res.rng_state == rng.bit_generator.state


def test_same_seed_gives_a_bit_identical_run_and_another_seed_differs():
    cfg = GAConfig(pop_size=30, generations=40, seed=3)
    a = GeneticAlgorithm(cfg, SPHERE.batch, progress=False).run()
    b = GeneticAlgorithm(cfg, SPHERE.batch, progress=False).run()
    assert_same_run(a, b)
    c = GeneticAlgorithm(GAConfig(pop_size=30, generations=40, seed=4), SPHERE.batch,
                         progress=False).run()
    assert not np.array_equal(a.population, c.population)
    # fitness 1/(1+cost) (the thesis's) ranks like -cost: the same run
    d = GeneticAlgorithm(GAConfig(pop_size=30, generations=40, seed=3, fitness="inv"),
                         SPHERE.batch, progress=False).run()
    assert np.array_equal(a.population, d.population)


def test_elitism_keeps_best_cost_monotone_and_genes_stay_in_bounds():
    # optimum outside the box: the GA must press against the bounds without crossing them
    cfg = GAConfig(bounds=((-1, 1), (-2, 2), (0, 3)), init_bounds=((0, 1), (0, 1), (0, 1)),
                   pop_size=40, generations=150, mutations=GAOT_DEFAULT_MUTATIONS, seed=1)
    sphere = ShiftedSphere((5.0, -5.0, 1.5))
    res = GeneticAlgorithm(cfg, sphere.batch, progress=False).run()
    assert np.all(np.diff(res.history.best_cost) <= 0)
    b = np.array(cfg.bounds)
    assert np.all((b[:, 0] <= res.population) & (res.population <= b[:, 1]))
    assert res.x == pytest.approx([1.0, -2.0, 1.5], abs=1e-2)


@pytest.mark.parametrize("mutations, tol", [((OperatorSpec("unifMutation", 8),), 1.0),
                                            (GAOT_DEFAULT_MUTATIONS, 1e-2)],
                         ids=["thesis_ops", "gaot_default_mutations"])
def test_ga_finds_the_shifted_sphere_minimum(mutations, tol):
    """Centre (12.5, -37, 61) lies outside the initial box [0, 40]^3: the search must leave
    it. 220 generations of 80 (~1900-3400 evaluations); thesis operators to within 1.0 (0.5 %
    of the search range), GAOT's default mutations to within 0.01, on 3 seeds each."""
    for seed in range(3):
        res = GeneticAlgorithm(GAConfig(seed=seed, mutations=mutations), SPHERE.batch,
                               progress=False).run()
        assert res.completed and res.generation == 220
        assert np.max(np.abs(res.x - np.array(SPHERE.center))) < tol


def test_ga_within_5_percent_of_differential_evolution_on_pid_surrogate(tmp_path):
    """Budget: the GA's own count, ~10 400 evaluations (80 x 700 generations, GAOT default
    mutations); DE (45 individuals, no polish) gets ceil(budget / 45) generations and is
    scored on its first `budget` evaluations. DE's optimum is ITAE 1.855e-3."""
    cfg = GAConfig(generations=700, mutations=GAOT_DEFAULT_MUTATIONS, seed=0,
                   objective="itae")
    cmp = compare_with_de(PIDSurrogate().batch, cfg)
    assert cmp.ga_trace.size == cmp.budget == cmp.ga.n_evaluations
    assert cmp.budget <= cmp.de_evaluations < cmp.budget + cmp.de_population
    assert 9000 < cmp.budget < 12000
    assert cmp.de_best_cost == pytest.approx(1.855e-3, rel=2e-3)
    assert cmp.ga_best_cost <= 1.05 * cmp.de_best_cost
    assert cmp.ga_best_cost == pytest.approx(np.min(cmp.ga_trace))
    png = cmp.plot(tmp_path / "ga_vs_de.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# -- checkpoints ------------------------------------------------------------------------


def test_killed_and_resumed_run_is_bit_identical(tmp_path):
    cfg = GAConfig(pop_size=30, generations=60, seed=11)
    full = GeneticAlgorithm(cfg, sphere_with_holes, progress=False).run()
    part = GeneticAlgorithm(cfg, sphere_with_holes, checkpoint_dir=tmp_path,
                            progress=False).run(stop_after=17)
    assert part.generation == 17 and not part.completed
    cp = load_checkpoint(tmp_path)
    assert cp["generation"] == 17 and "inf" in cp["costs"]
    fresh = GeneticAlgorithm(cfg, sphere_with_holes, checkpoint_dir=tmp_path, progress=False)
    assert_same_run(fresh.resume(), full)
    # resuming a finished run evaluates nothing and returns the same result
    assert_same_run(resume(tmp_path, sphere_with_holes, progress=False), full)


def test_checkpoint_is_plain_json_with_the_generator_state(tmp_path):
    cfg = GAConfig(pop_size=10, generations=3, seed=2)
    res = GeneticAlgorithm(cfg, sphere_with_holes, checkpoint_dir=tmp_path,
                           progress=False).run()

    def no_constants(name: str) -> None:
        raise AssertionError(f"non-standard JSON constant {name}")

    data = json.loads((tmp_path / CHECKPOINT_NAME).read_text(), parse_constant=no_constants)
    assert {"format", "version", "config", "generation", "n_evaluations", "rng_state",
            "population", "costs", "fitness", "history", "best"} <= set(data)
    assert data["config"] == cfg.to_dict() and data["generation"] == 3
    assert len(data["history"]["best_cost"]) == 4
    g = np.random.Generator(np.random.PCG64())
    g.bit_generator.state = data["rng_state"]
    assert g.bit_generator.state == res.rng_state
    assert [p.name for p in tmp_path.iterdir()] == [CHECKPOINT_NAME]   # no temp files left


def test_checkpoints_are_written_in_order_off_the_main_thread(tmp_path, monkeypatch):
    """Each generation's checkpoint is written by the background writer while the next
    generation is evaluated, in generation order; run() returns only once the last one has
    landed, and the run is the same as without a checkpoint."""
    import threading

    from jsbcub.ga import engine
    written: list[tuple[str, int, int]] = []
    real = engine.write_json

    def record(path, data):
        written.append((threading.current_thread().name, data["generation"],
                        len(data["history"]["generation"])))
        return real(path, data)

    monkeypatch.setattr(engine, "write_json", record)
    cfg = GAConfig(pop_size=12, generations=8, seed=4)
    res = GeneticAlgorithm(cfg, sphere_with_holes, checkpoint_dir=tmp_path,
                           progress=False).run()
    assert [(g, n) for _, g, n in written] == [(g, g + 1) for g in range(9)]
    assert all(t.startswith("jsbcub-ga-checkpoint") for t, _, _ in written)
    assert load_checkpoint(tmp_path)["generation"] == 8
    assert_same_run(res, GeneticAlgorithm(cfg, sphere_with_holes, progress=False).run())


def test_a_failing_checkpoint_write_stops_the_run(tmp_path, monkeypatch):
    """The writer's error is raised by run() (at the next generation's end), and the
    checkpoint on disk is the last one written whole."""
    from jsbcub.ga import engine
    real = engine.write_json

    def full_disk(path, data):
        if data["generation"] == 3:
            raise OSError(28, "No space left on device")
        return real(path, data)

    monkeypatch.setattr(engine, "write_json", full_disk)
    cfg = GAConfig(pop_size=12, generations=8, seed=4)
    with pytest.raises(OSError, match="No space left"):
        GeneticAlgorithm(cfg, sphere_with_holes, checkpoint_dir=tmp_path,
                         progress=False).run()
    assert load_checkpoint(tmp_path)["generation"] == 2


def test_sigkilled_run_resumes_to_the_uninterrupted_result(tmp_path):
    cfg = GAConfig(pop_size=30, generations=300, seed=21, mutations=GAOT_DEFAULT_MUTATIONS)
    child = textwrap.dedent(f"""
        from jsbcub.ga import GAConfig, GeneticAlgorithm, PaddedObjective, ShiftedSphere
        cfg = GAConfig.from_dict({cfg.to_dict()!r})
        slow = PaddedObjective(ShiftedSphere(), 0.001)
        GeneticAlgorithm(cfg, slow.batch, checkpoint_dir={str(tmp_path)!r},
                         progress=False).run()
    """)
    proc = subprocess.Popen([sys.executable, "-c", child])
    try:
        deadline = time.monotonic() + 30
        gen = -1
        while gen < 20:
            assert proc.poll() is None, "the run ended before it could be killed"
            assert time.monotonic() < deadline
            time.sleep(0.02)
            try:
                gen = load_checkpoint(tmp_path)["generation"]
            except Exception:   # not written yet, or written by nobody so far
                gen = -1
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    killed_at = load_checkpoint(tmp_path)["generation"]
    assert 20 <= killed_at < 300
    resumed = resume(tmp_path, SPHERE.batch, cfg, progress=False)
    full = GeneticAlgorithm(cfg, SPHERE.batch, progress=False).run()
    assert_same_run(resumed, full)


# -- backends ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def pool():
    with ProcessPoolEvaluator(PIDSurrogate(), workers=2) as p:
        yield p


def test_process_pool_gives_the_same_run_as_in_process(pool):
    serial = make_evaluator(PIDSurrogate(), "serial")
    pop = rng_of(0).uniform(0, 40, (37, 3))
    assert np.array_equal(pool(pop), serial(pop))
    cfg = GAConfig(pop_size=24, generations=15, seed=7, objective="itae")
    a = GeneticAlgorithm(cfg, serial, progress=False).run()
    b = GeneticAlgorithm(cfg, pool, progress=False).run()
    assert_same_run(a, b)


def test_kill_and_resume_with_the_process_pool_is_bit_identical(pool, tmp_path):
    cfg = GAConfig(pop_size=24, generations=15, seed=8)
    full = GeneticAlgorithm(cfg, SerialEvaluator(PIDSurrogate()), progress=False).run()
    GeneticAlgorithm(cfg, pool, checkpoint_dir=tmp_path, progress=False).run(stop_after=6)
    assert_same_run(resume(tmp_path, pool, cfg, progress=False), full)


def _pid_and_square(x: float) -> tuple[int, float]:
    return os.getpid(), x * x


def test_map_runs_another_function_on_the_same_workers(pool):
    """map(items, fn=...) (jsbcub tune's verification flights): fn on the pool's workers,
    results in order, the same as in this process; map without fn still applies the
    evaluator's own function."""
    items = [float(v) for v in rng_of(1).uniform(0, 40, 7)]
    here = SerialEvaluator(PIDSurrogate()).map(items, fn=_pid_and_square)
    there = pool.map(items, fn=_pid_and_square)
    assert [v for _, v in there] == [v for _, v in here] == [x * x for x in items]
    assert {p for p, _ in here} == {os.getpid()}
    assert os.getpid() not in {p for p, _ in there}
    pop = rng_of(2).uniform(0, 40, (5, 3))
    assert pool.map(list(pop)) == [PIDSurrogate()(x) for x in pop]


def test_pool_refuses_an_unpicklable_objective():
    with pytest.raises(ValueError, match="cannot be pickled"):
        ProcessPoolEvaluator(lambda x: 0.0, workers=1)
    with pytest.raises(ValueError,
                       match="unknown evaluation backend 'mpi'; valid: dask, process, serial"):
        make_evaluator(SPHERE, "mpi")


# -- bad input --------------------------------------------------------------------------


def _wrong_shape(pop: np.ndarray) -> np.ndarray:
    return np.zeros(len(pop) + 1)


BAD = {
    "low_above_high": (dict(bounds=((0, 1), (5, 1), (0, 1)), init_bounds=((0, 1),) * 3),
                       None, r"bounds\[1\]: low 5.0 > high 1.0"),
    "population_below_2": (dict(pop_size=1), None, "pop_size must be an integer >= 2"),
    "unknown_objective": (dict(objective="itea"), None,
                          "unknown objective 'itea'; valid objectives: iae, ise, itae"),
    "bounds_length_mismatch": (dict(init_bounds=((0, 40),) * 2), None,
                               "init_bounds has 2 genes but bounds has 3"),
    "init_outside_search": (dict(init_bounds=((0, 400),) * 3), None,
                            r"init_bounds\[0\] \(0.0, 400.0\) lies outside bounds\[0\]"),
    "unknown_operator": (dict(mutations=(("gaussMutation", 3),)), None,
                         "unknown GA operator 'gaussMutation'"),
    "crossover_as_mutation": (dict(mutations=(("arithXover", 3),)), None,
                              "arithXover is not a mutation"),
    "evaluator_shape": (dict(), _wrong_shape, r"evaluate returned shape \(11,\)"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_raises_a_clear_error_and_leaves_the_checkpoint_intact(case, tmp_path):
    base = dict(pop_size=10, generations=2, seed=1)
    GeneticAlgorithm(GAConfig(**base), SPHERE.batch, checkpoint_dir=tmp_path,
                     progress=False).run()
    before = (tmp_path / CHECKPOINT_NAME).read_bytes()
    overrides, evaluate, message = BAD[case]
    with pytest.raises(ValueError, match=message):
        cfg = GAConfig(**{**base, **overrides})
        GeneticAlgorithm(cfg, evaluate or SPHERE.batch, checkpoint_dir=tmp_path,
                         progress=False).run(overwrite=True)
    assert (tmp_path / CHECKPOINT_NAME).read_bytes() == before


def test_a_fresh_run_does_not_overwrite_a_checkpoint_unless_told(tmp_path):
    cfg = GAConfig(pop_size=10, generations=3, seed=1)
    ga = GeneticAlgorithm(cfg, SPHERE.batch, checkpoint_dir=tmp_path, progress=False)
    ga.run(stop_after=1)
    before = (tmp_path / CHECKPOINT_NAME).read_bytes()
    with pytest.raises(CheckpointError, match="exists: resume"):
        ga.run()
    assert (tmp_path / CHECKPOINT_NAME).read_bytes() == before
    assert ga.run(overwrite=True).completed
    assert load_checkpoint(tmp_path)["generation"] == 3


def test_resume_with_another_config_is_refused_and_the_checkpoint_left_intact(tmp_path):
    cfg = GAConfig(pop_size=10, generations=5, seed=1)
    GeneticAlgorithm(cfg, SPHERE.batch, checkpoint_dir=tmp_path,
                     progress=False).run(stop_after=2)
    before = (tmp_path / CHECKPOINT_NAME).read_bytes()
    other = GAConfig(pop_size=12, generations=5, seed=2)
    with pytest.raises(CheckpointMismatchError,
                       match="pop_size: checkpoint 10, requested 12; seed: checkpoint 1"):
        resume(tmp_path, SPHERE.batch, other, progress=False)
    assert (tmp_path / CHECKPOINT_NAME).read_bytes() == before
    with pytest.raises(ValueError, match="unknown objective 'foo'"):
        PIDSurrogate(objective="foo")


# -- progress and figures ---------------------------------------------------------------


def test_progress_bar_goes_to_stderr_and_can_be_disabled(capsys, tmp_path):
    cfg = GAConfig(pop_size=10, generations=5, seed=1)
    res = GeneticAlgorithm(cfg, SPHERE.batch).run()
    err = capsys.readouterr().err
    assert "GA gen    5/5 [####################] best" in err
    assert res.history.best_cost.size == res.history.mean_cost.size == 6
    GeneticAlgorithm(cfg, SPHERE.batch, progress=False).run()
    assert capsys.readouterr().err == ""
    buf = io.StringIO()
    GeneticAlgorithm(cfg, SPHERE.batch, progress=buf).run()
    assert "evals" in buf.getvalue()
    png = res.plot(tmp_path / "history.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["history.png"]
