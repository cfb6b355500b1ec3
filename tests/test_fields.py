"""Fields (eq. 4) and their gradients (eqs. 6-7): finite differences, behaviour."""

from __future__ import annotations

import numpy as np
import pytest
from numerics import central_difference

from cortical.fields import (
    Context,
    JointLimitField,
    ParallelismField,
    RepulsionField,
    TargetField,
    sampled_gradient,
)
from cortical.map import CorticalMap


def reconstructed(field, cmap, mu, ctx):
    """eps(mu) = sum_i e_i U_i(mu), evaluated directly from eq. 1 and eq. 4."""
    code = cmap.population_code(mu)
    return float(field.samples(cmap, code.index[0], ctx) @ code.weights[0])


def context(robot, mu, cmap=None, hand="map"):
    start = robot.posture("home") if "home" in robot.postures else mu.copy()
    ctx = Context(t=0.0, mu=mu, virtual_target=np.array([0.3, 1.2, 0.0]), start=start, hand=hand)
    return ctx


def all_fields(robot):
    return [
        TargetField(1.0),
        ParallelismField(1.0),
        JointLimitField(robot.lower, robot.upper, 1.0, margin=0.3),
        RepulsionField(robot.posture("home"), 1.0, width=0.4),
    ]


@pytest.mark.parametrize("index", range(4))
def test_sampled_gradient_matches_finite_differences(planar2, planar2_map, index):
    """Eq. 7 (first form, with mu_bar) is the exact gradient of sum_i e_i U_i."""
    field = all_fields(planar2)[index]
    cmap = CorticalMap(planar2_map.motor, planar2_map.sensory, 0.02)  # smooth enough for FD
    rng = np.random.default_rng(index)
    for mu in planar2.sample(5, rng):
        ctx = context(planar2, mu)
        code = cmap.population_code(mu)
        v, g = sampled_gradient(field.samples(cmap, code.index[0], ctx), cmap, mu, code, "exact")
        assert v == pytest.approx(reconstructed(field, cmap, mu, ctx), rel=1e-12)
        num = central_difference(lambda m: reconstructed(field, cmap, m, ctx), mu)
        assert np.allclose(g, num, rtol=1e-4, atol=1e-7 * max(1, np.abs(num).max()))


def test_paper_form_is_eq6(planar2, planar2_map):
    """form='paper' computes eq. 6: mu_dot/gamma = sum_i (mu - mu_i) e_i U_i / sigma^2 = -grad."""
    field = TargetField(1.0)
    cmap = planar2_map
    mu = np.array([0.4, 1.2])
    ctx = context(planar2, mu)
    code = cmap.population_code(mu)
    e = field.samples(cmap, code.index[0], ctx)
    U = code.weights[0]
    _, g = sampled_gradient(e, cmap, mu, code, "paper")
    eq6 = ((mu - cmap.motor) * (e * U)[:, None]).sum(0) / cmap.variance
    assert np.allclose(-g, eq6)
    # and it differs from the exact form by (mu - mu_bar) e_bar / sigma^2
    _, g_exact = sampled_gradient(e, cmap, mu, code, "exact")
    ebar = (e * U).sum()
    assert np.allclose(g - g_exact, -(mu - code.mean_motor[0]) * ebar / cmap.variance)


@pytest.mark.parametrize("index", range(4))
def test_exact_gradient_matches_finite_differences(planar3, index):
    field = all_fields(planar3)[index]
    rng = np.random.default_rng(10 + index)
    for mu in planar3.sample(4, rng):
        ctx = context(planar3, mu, hand="exact")
        v, g = field.exact(planar3, mu, ctx)
        def value(m):
            return field.exact(planar3, m, context(planar3, m, hand="exact"))[0]

        num = central_difference(value, mu)
        assert np.allclose(g, num, rtol=1e-5, atol=1e-7)


def test_panda_orientation_fields_gradients(panda):
    """3-D parallelism (rotation) and the target's orientation term, against FD."""
    rng = np.random.default_rng(3)
    mu0 = panda.posture("ready")
    R0 = panda.hand_pose(mu0).rotation
    target_R = panda.hand_pose(panda.sample(1, rng)[0]).rotation
    for field in (ParallelismField(1.0), TargetField(1.0, orientation_weight=0.3)):
        for mu in panda.sample(3, rng):
            def ctx_at(m):
                return Context(t=0, mu=m, virtual_target=np.array([0.4, 0.1, 0.5]), start=mu0,
                               start_rotation=R0, target_rotation=target_R, hand="exact")
            v, g = field.exact(panda, mu, ctx_at(mu))
            num = central_difference(lambda m: field.exact(panda, m, ctx_at(m))[0], mu)
            assert np.allclose(g, num, rtol=1e-5, atol=1e-7)


def test_first_order_target_gradient(planar3, planar3_map):
    """With a first-order map the target gradient is that of 1/2|x_hat(mu) - x_v|^2."""
    field = TargetField(1.0)
    rng = np.random.default_rng(5)
    for mu in planar3.sample(4, rng):
        ctx = context(planar3, mu, hand="map")
        code = planar3_map.population_code(mu)
        v, g = field.map_value_and_gradient(planar3_map, mu, code, ctx)

        def f(m):
            return 0.5 * float(((planar3_map.forward(m)[:3] - ctx.virtual_target) ** 2).sum())

        assert v == pytest.approx(f(mu))
        assert np.allclose(g, central_difference(f, mu, 1e-7), rtol=1e-3, atol=1e-6)


def test_joint_limit_field_zero_inside_and_repels(planar2):
    f = JointLimitField(planar2.lower, planar2.upper, 1.0, margin=0.1)
    mid = 0.5 * (planar2.lower + planar2.upper)
    v, g = f.value_at(mid)
    assert v == 0 and np.all(g == 0)
    near_low = planar2.lower + 0.02
    v, g = f.value_at(near_low)
    assert v > 0 and np.all(g < 0)  # descent (-g) moves away from the lower limit


def test_repulsion_decreases_with_distance(planar2):
    home = planar2.posture("home")
    f = RepulsionField(home, 1.0, width=0.3)
    vals = [f.value_at(home + np.array([d, 0.0]))[0] for d in (0.0, 0.1, 0.3, 0.6)]
    assert all(a > b for a, b in zip(vals, vals[1:], strict=False))
    _, g = f.value_at(home + np.array([0.1, 0.0]))
    assert g[0] < 0  # -g points away from mu_hat


def test_target_field_samples_are_half_squared_distances(planar2, planar2_map):
    ctx = context(planar2, planar2.posture("home"))
    idx = np.arange(planar2_map.size)
    e = TargetField(1.0).samples(planar2_map, idx, ctx)
    expected = 0.5 * ((planar2_map.sensory[:, :3] - ctx.virtual_target) ** 2).sum(1)
    assert np.allclose(e, expected)


def test_sampled_gradient_on_weighted_metric_map(planar3, planar3_map):
    """With per-joint weights w in eq. 1's norm, the gradient carries w^2 (FD check)."""
    w = np.array([1.0, 0.7, 0.2])
    cmap = CorticalMap(planar3_map.motor, planar3_map.sensory, 0.05, metric=w)
    field = TargetField(1.0)
    rng = np.random.default_rng(4)
    for mu in planar3.sample(4, rng):
        ctx = context(planar3, mu)
        code = cmap.population_code(mu)
        _, g = sampled_gradient(field.samples(cmap, code.index[0], ctx), cmap, mu, code)
        num = central_difference(lambda m: reconstructed(field, cmap, m, ctx), mu)
        assert np.allclose(g, num, rtol=1e-4, atol=1e-8)
