"""ANFIS (thesis chapter 7): Jang's published example, the analytic premise gradient, the
least-squares forward pass, model selection on a checking set, the file format, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from jsbcub.anfis import ANFIS, MF_PARAMS, NotFittedError, StepSizeRule, ape, rmse
from jsbcub.anfis.plots import plot_mfs, plot_surface, plot_training


def _grid(lo: float, hi: float, n: int) -> np.ndarray:
    g = np.linspace(lo, hi, n)
    return np.array(np.meshgrid(g, g, g, indexing="ij")).reshape(3, -1).T


def _jang(X: np.ndarray) -> np.ndarray:
    """Jang (1993) example 2: y = (1 + x^0.5 + y^-1 + z^-1.5)^2."""
    return (1.0 + X[:, 0] ** 0.5 + X[:, 1] ** -1.0 + X[:, 2] ** -1.5) ** 2


def _perturbed(mf: str, order: int, n_inputs: int = 3, n_mfs: int = 3, seed: int = 0
               ) -> ANFIS:
    """A model over [-1, 1]^n with premises moved off the even grid and random consequents,
    so every term of the gradient is exercised."""
    rng = np.random.default_rng(seed)
    shape = (n_inputs, n_mfs)
    c = np.linspace(-1.0, 1.0, n_mfs)[None, :] + 0.15 * rng.standard_normal(shape)
    if mf == "gauss":
        prem = {"c": c, "sigma": 0.45 * np.exp(0.2 * rng.standard_normal(shape))}
    else:
        prem = {"a": 0.5 * np.exp(0.2 * rng.standard_normal(shape)),
                "b": 2.0 * np.exp(0.2 * rng.standard_normal(shape)), "c": c}
    ncol = n_inputs + 1 if order == 1 else 1
    theta = rng.standard_normal((n_mfs**n_inputs, ncol))
    return ANFIS.from_params(prem, theta, -np.ones(n_inputs), np.ones(n_inputs), mf=mf,
                             order=order)


@pytest.fixture(scope="module")
def small_fit():
    """A 2-input, 8-rule model trained with a checking set (shared by the file tests)."""
    rng = np.random.default_rng(3)
    X = rng.uniform(-1, 1, (300, 2))
    Xc = rng.uniform(-1, 1, (100, 2))

    def f(X):
        return np.sin(2 * X[:, 0]) + X[:, 1] ** 2

    model = ANFIS(2, n_mfs=3, mf="gauss", order=1)
    model.fit(X, f(X), epochs=10, X_check=Xc, y_check=f(Xc))
    return model, X


# ------------------------------------------------------------- Jang's example
def test_jang_three_input_function_checking_ape_within_1p5_percent():
    """Jang (1993): 216 training points on a 6x6x6 grid over [1,6]^3, 125 checking points on
    a 5x5x5 grid over [1.5,5.5]^3, 2 bell MFs per input (8 rules), first order, 200 epochs;
    Jang reports APE 0.043 % (training) and 1.066 % (checking). We train on the training
    set only (no checking-based selection) with the same 200 epochs and the default
    step size: about 0.025 % / 0.17 %. 30 epochs already give about 0.14 % / 0.38 %."""
    X, Xc = _grid(1.0, 6.0, 6), _grid(1.5, 5.5, 5)
    y, yc = _jang(X), _jang(Xc)
    assert X.shape == (216, 3) and Xc.shape == (125, 3)
    model = ANFIS(3, n_mfs=2, mf="gbell", order=1)
    history = model.fit(X, y, epochs=200)
    assert model.n_rules == 8
    train_ape, check_ape = ape(y, model.predict(X)), ape(yc, model.predict(Xc))
    assert check_ape < 1.5
    assert train_ape < 0.1
    # training improved on the least-squares-only start by more than an order of magnitude
    assert history.best_train_rmse < 0.05 * history.train_rmse[0]


# ------------------------------------------------------------- the backward pass
@pytest.mark.parametrize("mf", ["gauss", "gbell"])
@pytest.mark.parametrize("order", [0, 1])
def test_premise_gradient_matches_central_finite_differences(mf, order):
    model = _perturbed(mf, order)
    rng = np.random.default_rng(1)
    X = rng.uniform(-1.2, 1.2, (400, 3))
    y = np.sin(2 * X[:, 0]) * X[:, 1] + X[:, 2] ** 2
    grad = model.error_gradient(X, y)
    prem, theta = model.premise, model.consequent

    def sse(p):
        m = ANFIS.from_params(p, theta, -np.ones(3), np.ones(3), mf=mf, order=order)
        return float(np.sum((y - m.predict(X)) ** 2))

    for k in MF_PARAMS[mf]:
        fd = np.zeros_like(prem[k])
        for idx in np.ndindex(fd.shape):
            h = 1e-6 * max(1.0, abs(prem[k][idx]))
            up = {q: v.copy() for q, v in prem.items()}
            dn = {q: v.copy() for q, v in prem.items()}
            up[k][idx] += h
            dn[k][idx] -= h
            fd[idx] = (sse(up) - sse(dn)) / (2 * h)
        rel = np.linalg.norm(grad[k] - fd) / np.linalg.norm(fd)
        assert rel < 1e-5, f"{mf} order {order} d/d{k}: relative error {rel:.2e}"


def test_step_size_grows_after_four_decreases_and_shrinks_after_two_oscillations():
    rule = StepSizeRule(0.1)
    for e in (5.0, 4.0, 3.0, 2.0):
        assert rule.update(e) == pytest.approx(0.1)
    assert rule.update(1.0) == pytest.approx(0.11)        # 4th consecutive decrease
    rule = StepSizeRule(0.1)
    for e in (1.0, 2.0, 1.5, 2.5):
        assert rule.update(e) == pytest.approx(0.1)
    assert rule.update(2.0) == pytest.approx(0.09)        # up, down, up, down
    rule = StepSizeRule(0.1)
    for e in (1.0, 2.0, 1.5, 1.0, 0.5, 0.6):              # mixed: no change
        assert rule.update(e) == pytest.approx(0.1)


# ------------------------------------------------------------- the forward pass
@pytest.mark.parametrize("order", [0, 1])
def test_least_squares_reproduces_a_sugeno_target_with_the_same_premises(order):
    target = _perturbed("gauss", order, seed=5)
    rng = np.random.default_rng(2)
    X = rng.uniform(-1, 1, (500, 3))
    y = target.predict(X)
    student = ANFIS.from_params(target.premise, np.zeros_like(target.consequent),
                                target.input_min, target.input_max, mf="gauss", order=order)
    history = student.fit(X, y, epochs=0, warm_start=True)
    assert history.train_rmse[0] < 1e-10 * np.std(y)
    np.testing.assert_allclose(student.consequent, target.consequent, rtol=0, atol=1e-8)
    assert np.max(np.abs(student.predict(X) - y)) < 1e-10


def test_default_initialisation_spreads_mfs_evenly_crossing_at_one_half():
    X = np.column_stack([np.linspace(0, 10, 50), np.linspace(-2, 2, 50)])
    model = ANFIS(2, n_mfs=3)
    model.fit(X, X[:, 0] + X[:, 1], epochs=0)
    np.testing.assert_allclose(model.premise["c"], [[0, 5, 10], [-2, 0, 2]])
    mid = model.memberships(np.array([[2.5, -1.0]]))[0]   # halfway between MFs 0 and 1
    np.testing.assert_allclose(mid[:, :2], 0.5)


# ------------------------------------------------------------- model selection
def test_checking_set_selection_returns_the_epoch_of_lowest_checking_rmse():
    # few noisy samples and 16 rules: the model overfits, so the checking error turns up
    rng = np.random.default_rng(7)
    X = rng.uniform(-1, 1, (60, 2))
    Xc = rng.uniform(-1, 1, (400, 2))

    def f(X):
        return np.sin(3 * X[:, 0]) * np.cos(2 * X[:, 1])

    y = f(X) + 0.2 * rng.standard_normal(60)
    model = ANFIS(2, n_mfs=4)
    history = model.fit(X, y, epochs=40, X_check=Xc, y_check=f(Xc), step_size=0.05)
    assert history.selected_by == "check"
    assert len(history.train_rmse) == len(history.check_rmse) == 41
    assert len(history.step_size) == 40
    assert history.best_epoch == int(np.argmin(history.check_rmse))
    assert 0 < history.best_epoch < 40, "the case no longer overfits: selection untested"
    assert rmse(f(Xc), model.predict(Xc)) == pytest.approx(history.check_rmse.min(), rel=1e-12)
    assert rmse(y, model.predict(X)) == pytest.approx(history.best_train_rmse, rel=1e-12)


def test_without_checking_set_the_lowest_training_rmse_is_returned():
    X = _grid(1.0, 6.0, 6)
    y = _jang(X)
    model = ANFIS(3, n_mfs=2, mf="gauss")
    history = model.fit(X, y, epochs=30)
    assert history.check_rmse is None and history.selected_by == "train"
    assert history.best_epoch == int(np.argmin(history.train_rmse))
    assert rmse(y, model.predict(X)) == pytest.approx(history.train_rmse.min(), rel=1e-12)


# ------------------------------------------------------------- files
def test_save_load_round_trip_gives_identical_predictions(small_fit, tmp_path):
    model, X = small_fit
    path = model.save(tmp_path / "m.json", provenance={"data": "unit test", "seed": 3})
    assert [p.name for p in tmp_path.iterdir()] == ["m.json"]    # no temp file left
    loaded = ANFIS.load(path)
    assert np.array_equal(loaded.predict(X), model.predict(X))
    assert (loaded.mf, loaded.order, loaded.n_mfs) == (model.mf, model.order, model.n_mfs)
    assert loaded.history.best_epoch == model.history.best_epoch
    np.testing.assert_array_equal(loaded.history.check_rmse, model.history.check_rmse)
    assert json.loads(path.read_text())["provenance"] == {"data": "unit test", "seed": 3}


def _corrupt(doc, what):
    if what == "missing premise.sigma":
        del doc["premise"]["sigma"]
        return "premise.sigma"
    if what == "missing consequent":
        del doc["consequent"]
        return "consequent"
    if what == "extra top-level field":
        doc["comment"] = "hello"
        return "comment"
    if what == "extra history field":
        doc["history"]["note"] = 1
        return "history.note"
    if what == "wrong consequent shape":
        doc["consequent"] = doc["consequent"][:-1]
        return "consequent"
    if what == "wrong premise shape":
        doc["premise"]["c"][0].append(0.0)
        return "premise.c"
    if what == "unknown mf":
        doc["mf"] = "triangle"
        return "mf"
    if what == "negative width":
        doc["premise"]["sigma"][0][0] = -1.0
        return "premise.sigma"
    if what == "string in array":
        doc["input_min"][0] = "0"
        return "input_min"
    raise AssertionError(what)


@pytest.mark.parametrize("what", [
    "missing premise.sigma", "missing consequent", "extra top-level field",
    "extra history field", "wrong consequent shape", "wrong premise shape", "unknown mf",
    "negative width", "string in array"])
def test_corrupted_file_gives_value_error_naming_the_field(small_fit, tmp_path, what):
    model, _ = small_fit
    doc = json.loads(model.save(tmp_path / "m.json").read_text())
    field = _corrupt(doc, what)
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    with pytest.raises(ValueError, match=f"'{field}'"):
        ANFIS.load(tmp_path / "bad.json")


def test_file_with_nan_is_rejected(small_fit, tmp_path):
    model, _ = small_fit
    text = model.save(tmp_path / "m.json").read_text()
    doc = json.loads(text)
    doc["consequent"][0][0] = float("nan")
    (tmp_path / "bad.json").write_text(json.dumps(doc))          # writes a bare NaN
    with pytest.raises(ValueError, match="NaN"):
        ANFIS.load(tmp_path / "bad.json")


# ------------------------------------------------------------- bad input
def test_bad_inputs_give_clear_errors():
    X = np.random.default_rng(0).uniform(size=(50, 2))
    y = X.sum(axis=1)
    m = ANFIS(2, n_mfs=2)
    with pytest.raises(NotFittedError, match="not trained"):
        m.predict(X)
    with pytest.raises(NotFittedError, match="not trained"):
        m.save("never-written.json")
    with pytest.raises(ValueError, match="50 samples but y has 49"):
        m.fit(X, y[:-1])
    with pytest.raises(ValueError, match="3 columns, the model has 2"):
        m.fit(np.column_stack([X, X[:, 0]]), y)
    with pytest.raises(ValueError, match=r"single output"):
        m.fit(X, np.column_stack([y, y]))
    Xn = X.copy()
    Xn[7, 1] = np.nan
    with pytest.raises(ValueError, match=r"X has a non-finite value .* row 7, column 1"):
        m.fit(Xn, y)
    yi = y.copy()
    yi[3] = np.inf
    with pytest.raises(ValueError, match="y has a non-finite value .* index 3"):
        m.fit(X, yi)
    with pytest.raises(ValueError, match="both X_check and y_check"):
        m.fit(X, y, X_check=X)
    with pytest.raises(ValueError, match="constant"):
        m.fit(np.column_stack([X[:, 0], np.ones(50)]), y)
    with pytest.raises(ValueError, match="underdetermined"):
        ANFIS(2, n_mfs=4).fit(X[:40], y[:40])
    with pytest.raises(ValueError, match="step_size"):
        m.fit(X, y, step_size=0.0)
    m.fit(X, y, epochs=2)
    with pytest.raises(ValueError, match="2-D"):
        m.predict(X[:, 0])


@pytest.mark.parametrize("args, match", [
    ((0,), "n_inputs"), ((2.5,), "n_inputs"), ((2, 0), "n_mfs"), ((True,), "n_inputs"),
    ((2, 3, "triangle"), "mf"), ((2, 3, "gauss", 2), "order"), ((20, 3), "rules")])
def test_invalid_constructor_arguments_are_rejected(args, match):
    with pytest.raises(ValueError, match=match):
        ANFIS(*args)


# ------------------------------------------------------------- figures
def test_figures_are_written(small_fit, tmp_path):
    model, _ = small_fit
    paths = [plot_training(model.history, tmp_path / "curves.png"),
             plot_mfs(model, tmp_path / "mfs.png", input_names=["e", "de"]),
             plot_surface(model, tmp_path / "surface.png", inputs=(1, 0))]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["curves.png", "mfs.png",
                                                          "surface.png"]


def test_file_with_duplicate_field_is_rejected(small_fit, tmp_path):
    model, _ = small_fit
    text = model.save(tmp_path / "m.json").read_text()
    bad = text.replace('"order": 1,', '"order": 1,\n  "order": 0,', 1)
    (tmp_path / "bad.json").write_text(bad)
    with pytest.raises(ValueError, match="duplicate key 'order'"):
        ANFIS.load(tmp_path / "bad.json")
