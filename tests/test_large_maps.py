"""Large-map machinery on Panda-sized maps: the warm-started K = 1 search, the cached affine
models, the cost benchmark helpers, regional and metric maps. No timing asserts."""

from __future__ import annotations

import numpy as np
import pytest

from cortical.accuracy import evaluate
from cortical.bench import (
    exact_cost,
    plain_step,
    plot_error_vs_elements,
    plot_step_time,
    smooth_path,
    step_cost,
)
from cortical.map import CorticalMap
from cortical.training import train

W = np.array([1.2, 1.3, 1.0, 1.1, 0.3, 0.4, 0.0])


@pytest.fixture(scope="module")
def big_map(panda):
    """20,000 elements uniform in the Panda's joint box, random first-order values (the
    search and the products do not depend on the values)."""
    rng = np.random.default_rng(7)
    M = 20_000
    motor = rng.uniform(panda.lower, panda.upper, size=(M, 7))
    return CorticalMap(motor, rng.normal(size=(M, 12)), 0.05, rng.normal(size=(M, 12, 7)),
                       {"neighbours": 32}, metric=W)


def test_warm_search_is_exact_and_rarely_requeries(panda, big_map):
    path = smooth_path(panda, 600, seed=1)
    ref = CorticalMap(big_map.motor, big_map.sensory, big_map.variance, big_map.jacobian,
                      {"neighbours": 32}, metric=W)
    big_map._warm = None
    requery = 0
    for i, mu in enumerate(path):
        before = big_map._warm
        code = big_map.population_code(mu)
        requery += big_map._warm is not before
        if i % 25 == 0:
            d2 = (((mu - ref.motor) * W) ** 2).sum(1)
            assert set(code.index[0]) == set(np.argsort(d2)[:32])
    assert requery / len(path) < 0.25


def test_fast_step_equals_the_plain_numpy_step(panda, big_map):
    for mu in smooth_path(panda, 50, seed=2)[::10]:
        beta, J = big_map.forward_jacobian(mu)
        beta0, J0 = plain_step(big_map, mu)
        assert np.allclose(beta, beta0, atol=1e-9)
        assert np.allclose(J, J0, atol=1e-8)


def test_memory_accounting(panda, big_map):
    big_map.forward_jacobian(panda.postures["ready"])
    nb = big_map.nbytes()
    M = big_map.size
    assert nb["jacobian"] == M * 12 * 7 * 8
    assert nb["affine"] == M * 12 * 8 * 8
    assert nb["tree"] > 0


def test_cost_helpers(panda, big_map):
    path = smooth_path(panda, 50, seed=3)
    st = step_cost(big_map, path, repeats=1)
    # the warm start reuses the last search along a smooth path; far-apart postures cannot
    jumps = panda.sample(50, np.random.default_rng(5))
    cold = step_cost(big_map, jumps, repeats=1)
    assert st["requery_fraction"] < 0.8 * cold["requery_fraction"]
    assert cold["requery_fraction"] > 0.9
    ex = exact_cost(panda, path, repeats=1)
    assert set(ex) == {"fk", "fk_jac", "observe_jacobian"} and all(v > 0 for v in ex.values())


def test_plots_are_written(tmp_path):
    p = plot_error_vs_elements({"a": [(1000, 0.05), (5000, 0.03)], "b": [(1000, 0.04)]},
                               tmp_path / "e.png")
    q = plot_step_time([{"M": 1000, "step": 4e-5, "plain": 9e-5, "fk_jac": 2e-6},
                        {"M": 10000, "step": 4.5e-5, "plain": 1e-4, "fk_jac": 2e-6}],
                       tmp_path / "s.png")
    for f in (p, q):
        assert f.read_bytes()[:4] == b"\x89PNG"
    assert not list(tmp_path.glob(".*.tmp"))


def _small(panda, M, **extra):
    upd = {"elements": M, "postures": 10 * M, "epochs": 2, "batch": 1024, "neighbours": 16,
           "order": 1}
    upd.update(extra)
    return panda.map_settings.model_copy(update=upd)


def test_position_metric_map_ignores_the_last_joint(panda):
    cmap = train(panda, _small(panda, 800), metric="position")
    assert cmap.metric[6] == 0.0 and cmap.meta["variant"]["metric"] == "position"
    mu = panda.postures["ready"]
    other = mu.copy()
    other[6] += 1.0
    assert np.allclose(cmap.forward(mu)[:3], cmap.forward(other)[:3], atol=1e-9)


def test_regional_map_is_accurate(panda):
    """A joint box of +-0.3 rad around 'ready': a small first-order map is within mm."""
    ready = panda.postures["ready"]
    cmap = train(panda, _small(panda, 1500), metric="pose", fit="lstsq", select_variance=True,
                 lower=ready - 0.3, upper=ready + 0.3)
    assert cmap.meta["range"]["lower"] == pytest.approx((ready - 0.3).tolist())
    ev = evaluate(cmap, panda, 500, seed=3)
    assert np.all(ev["postures"] >= ready - 0.3 - 1e-12)
    assert ev["median"] < 0.004
    variant = cmap.meta["variant"]
    assert variant["fit"] == "lstsq" and len(variant["heldout_median"]) >= 2
