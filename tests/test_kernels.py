"""The compiled inner loop (cortical.kernels, cortical.step) against the numpy reference.

The local activation's walk against a fresh KD-tree query, eq. 1 and the forward model's
derivative against numpy and finite differences, and the planner's compiled step against its
numpy step on random maps (to 1e-12)."""

from __future__ import annotations

import numpy as np
import pytest
from numerics import central_difference

from cortical import kernels
from cortical.fields import (
    Context,
    Field,
    JointLimitField,
    ParallelismField,
    PostureField,
    RepulsionField,
    TargetField,
)
from cortical.lateral import competitive_hebbian
from cortical.map import CorticalMap, activation
from cortical.planner import Planner, PlannerSettings


def random_map(robot, M, k, seed, first_order=True, metric=True, S=None):
    """A random map over the robot's box: prototypes uniform, sensory values and Jacobians
    random (nothing to do with the robot: the step's arithmetic is what is compared), lateral
    connections from the competitive Hebbian rule on fresh postures."""
    rng = np.random.default_rng(seed)
    N = robot.nq
    S = S or robot.ns
    motor = rng.uniform(robot.lower, robot.upper, size=(M, N))
    sensory = rng.normal(size=(M, S))
    jac = rng.normal(scale=0.3, size=(M, S, N)) if first_order else None
    w = rng.uniform(0.5, 1.5, size=N) if metric else None
    cmap = CorticalMap(motor, sensory, 0.05, jacobian=jac, neighbours=k, metric=w)
    post = rng.uniform(robot.lower, robot.upper, size=(20 * M, N))
    lat = competitive_hebbian(cmap.scaled, post * (1 if w is None else w))
    return CorticalMap(motor, sensory, 0.05, jacobian=jac, neighbours=k, metric=w,
                       extra={"lateral": lat.edges, "lateral_age": lat.age})


def path_through(robot, steps, seed):
    """A smooth posture path (steps, N) inside the box, at most ~0.02 rad per joint per step."""
    rng = np.random.default_rng(seed)
    lo, hi = robot.lower, robot.upper
    way = rng.uniform(lo + 0.2 * (hi - lo), hi - 0.2 * (hi - lo), size=(4, robot.nq))
    s = np.linspace(0, 1, steps // 3)[:, None]
    return np.concatenate([a + s * (b - a) for a, b in zip(way[:-1], way[1:], strict=True)])


def test_walk_finds_the_kd_tree_neighbours_along_a_path(panda):
    """The walk over the lateral connections gives the KD-tree's k nearest on (nearly) every
    step of a smooth path, and exactly the k nearest when started from them."""
    cmap = random_map(panda, 3000, 16, seed=1)
    same = 0
    path = path_through(panda, 600, seed=2)
    for mu in path:
        code = cmap.population_code(mu)
        ref, _ = cmap.nearest_exact(mu * cmap.metric)
        same += set(code.index[0].tolist()) == set(ref.tolist())
    assert cmap.activation_stats["walk"] >= 0.9 * len(path)  # walked, not tree queries
    assert same >= 0.97 * len(path)
    z = path[10] * cmap.metric
    ref, d2 = cmap.nearest_exact(z)
    indptr, indices = cmap.lateral_graph
    mark = np.full(cmap.size, -1, np.int64)
    idx, dd, visited = kernels.walk_nearest(z, cmap.scaled, indptr, indices, ref, 16, 32, mark,
                                            1)
    assert np.array_equal(np.sort(idx), np.sort(ref))
    assert np.allclose(np.sort(dd), np.sort(d2), rtol=1e-12)
    assert visited > 16  # it looked at the neighbours before confirming


def test_walk_reaches_an_element_without_lateral_connections(panda, monkeypatch):
    """An element that never won a lateral connection (degree 0) is linked to its nearest
    prototypes in the walk's graph, so walks along a path over its prototype find it; without
    those links (WALK_MIN_DEGREE = 0) no walk can."""
    import cortical.map as map_module

    base = random_map(panda, 2000, 16, seed=11)
    z = base.scaled
    e = int(np.argmin(((z - z.mean(0)) ** 2).sum(1)))  # an element in the middle of the box
    edges = base.extra["lateral"]
    keep = (edges[:, 0] != e) & (edges[:, 1] != e)
    mu_e = base.motor[e]
    # from far off to mu_e itself (where e is the nearest element), ~0.01 rad per step: the
    # first step's KD-tree query does not hold e, the walks must find it
    far = np.clip(mu_e + 0.3 * (panda.upper - panda.lower), panda.lower, panda.upper)
    path = far + np.linspace(0, 1, 120)[:, None] * (mu_e - far)
    found = {}
    for degree in (0, map_module.WALK_MIN_DEGREE):
        monkeypatch.setattr(map_module, "WALK_MIN_DEGREE", degree)
        cmap = CorticalMap(base.motor, base.sensory, base.variance, jacobian=base.jacobian,
                           neighbours=16, metric=base.metric,
                           extra={"lateral": edges[keep], "lateral_age": base.extra[
                               "lateral_age"][keep]})
        assert np.diff(cmap.lateral_graph[0])[e] == 0
        hits = 0
        for mu in path:
            code = cmap.population_code(mu)
            hits += e in code.index[0].tolist()
        assert cmap.activation_stats["walk"] >= 0.8 * len(path)  # walked, not tree queries
        found[degree] = hits
    assert found[0] == 0 < found[map_module.WALK_MIN_DEGREE]
    cmap.reset_activation()
    assert e in cmap.population_code(mu_e).index[0].tolist()


def test_walk_falls_back_to_the_tree_after_a_jump(panda):
    cmap = random_map(panda, 2000, 16, seed=3)
    a, b = path_through(panda, 30, seed=4)[[0, -1]]
    cmap.population_code(a)
    before = dict(cmap.activation_stats)
    code = cmap.population_code(b)  # far beyond the bubble
    assert cmap.activation_stats["tree"] == before["tree"] + 1
    ref, _ = cmap.nearest_exact(b * cmap.metric)
    assert set(code.index[0].tolist()) == set(ref.tolist())


def test_lateral_graph_is_the_file_array(planar3):
    cmap = random_map(planar3, 400, 8, seed=5)
    indptr, indices = cmap.lateral_graph
    edges = {tuple(e) for e in cmap.extra["lateral"].tolist()}
    for i in range(cmap.size):
        for j in indices[indptr[i]:indptr[i + 1]]:
            assert (min(i, j), max(i, j)) in edges
    assert len(indices) == 2 * len(edges)


def test_population_code_kernel_is_eq1(planar3, rng):
    cmap = random_map(planar3, 500, 10, seed=6)
    mu = planar3.sample(1, rng)[0]
    idx, d2 = cmap.nearest_exact(mu * cmap.metric)
    U, mbar = kernels.population_code(np.asarray(idx, np.int64), d2, cmap.motor, cmap.variance)
    ref = activation(mu, cmap.motor[idx], cmap.variance, cmap.metric)
    assert np.allclose(U, ref, rtol=0, atol=1e-12)
    assert np.allclose(mbar, ref @ cmap.motor[idx], atol=1e-12)


@pytest.mark.parametrize("first_order", [True, False])
def test_forward_jacobian_kernel_equals_numpy_and_finite_differences(panda, first_order):
    cmap = random_map(panda, 1500, 16, seed=7, first_order=first_order)
    rng = np.random.default_rng(8)
    for mu in rng.uniform(panda.lower, panda.upper, size=(5, panda.nq)):
        cmap.activation = "tree"
        code = cmap.population_code(mu)
        b1, J1 = cmap.forward_jacobian(mu, code)
        b2, J2 = cmap.forward_jacobian(mu, code, compiled=False)
        assert np.allclose(b1, b2, rtol=0, atol=1e-12)
        assert np.allclose(J1, J2, rtol=0, atol=1e-12 * max(1.0, np.abs(J2).max()))
        # the derivative of eq. 3 with the active elements held (the k nearest do not change
        # within the finite difference's step)
        idx = code.index[0]

        def forward(m, idx=idx):
            z = m * cmap.metric
            d2 = ((cmap.scaled[idx] - z) ** 2).sum(-1)
            U, mb = kernels.population_code(np.asarray(idx, np.int64), d2, cmap.motor,
                                            cmap.variance)
            A = cmap.affine if first_order else np.zeros((0, 0))
            return kernels.forward_jacobian(m, np.asarray(idx, np.int64), U, mb, cmap.motor, A,
                                            cmap.sensory, first_order,
                                            cmap.metric_sq / cmap.variance)[0]

        num = np.stack([central_difference(lambda m, s=s: forward(m)[s], mu)
                        for s in range(cmap.sensory.shape[1])])
        assert np.allclose(J1, num, rtol=1e-5, atol=1e-6 * max(1.0, np.abs(num).max()))


def test_hand_observables_kernel_is_the_rotation_derivative(panda, rng):
    """The orientation rows d vec(R) / d mu against finite differences of the exact body."""
    mu = panda.sample(1, rng)[0]
    beta, J = panda.observe_jacobian(mu)
    num = np.stack([central_difference(lambda m, s=s: panda.observe(m)[s], mu)
                    for s in range(panda.ns)])
    assert np.allclose(J, num, atol=1e-6)
    assert np.allclose(beta, panda.observe(mu), atol=1e-14)


def test_hand_frame_is_the_hand_jacobian_and_leaves_data_alone(panda, rng):
    """Robot.hand_frame (one computeFrameJacobian on its own data) gives the placement and
    world-aligned Jacobian of hand_jacobian, and the kernel's observables from it are
    observe_jacobian's; the robot's ``data`` is not touched."""
    mu0, mu = panda.sample(2, rng)
    panda.hand_pose(mu0)
    before = panda.data.oMf[panda.frame_id].homogeneous.copy()
    J6, H = panda.hand_frame(mu)
    M, J = panda.hand_jacobian(mu)
    assert np.allclose(H, M.homogeneous, atol=1e-14)
    assert np.allclose(J6, J, atol=1e-14)
    panda.hand_pose(mu0)
    panda.hand_frame(mu)
    assert np.array_equal(panda.data.oMf[panda.frame_id].homogeneous, before)
    # into the descent's buffers: the same, at every call (views on the frame's placement)
    bufs = (np.full((6, panda.nq), np.nan), np.full((4, 4), np.nan))
    for m in (mu0, mu, mu0):
        assert panda.hand_frame(m, bufs) is bufs
        J6m, Hm = panda.hand_frame(m)
        assert np.array_equal(bufs[0], J6m) and np.array_equal(bufs[1], Hm)
    beta, Jb = np.zeros(panda.ns), np.zeros((panda.ns, panda.nq))
    kernels.hand_into(J6, H, beta, Jb)
    ref_beta, ref_J = panda.observe_jacobian(mu)
    assert np.array_equal(beta, ref_beta) and np.array_equal(Jb, ref_J)


class _Static(Field):
    """A static sampled field with given samples per element (like the obstacle clearance
    sampled once per scene)."""

    name = "static"

    def __init__(self, values, weight=1.0):
        super().__init__(weight)
        self.values = np.asarray(values, float)

    def samples(self, cmap, index, ctx):
        return self.values[index]

    def exact(self, robot, mu, ctx):
        raise NotImplementedError

    def pack(self, pack, cmap, hand, smooth):
        pack.add_static(self.weight * self.values)
        return True


def _fields(robot, cmap, rng, rotation):
    lo, hi = robot.lower, robot.upper
    return [TargetField(1.0, 0.05 if rotation else 0.0), ParallelismField(0.3),
            JointLimitField(lo, hi, 0.5, margin=0.3),
            RepulsionField(rng.uniform(lo, hi), 0.2, width=0.4), PostureField(0.7),
            _Static(rng.uniform(0, 1, cmap.size), 0.4)]


@pytest.mark.parametrize("hand", ["sensed", "map"])
@pytest.mark.parametrize("gradient", ["exact", "paper"])
@pytest.mark.parametrize("smooth", [True, False])
def test_compiled_step_equals_numpy_step(panda, hand, gradient, smooth):
    """Planner.step compiled (one numba call) and numpy give the same step to 1e-12, with
    every compiled field on, on random first-order maps with per-joint metrics."""
    rng = np.random.default_rng(9)
    cmap = random_map(panda, 1500, 16, seed=10)
    fields = _fields(panda, cmap, rng, rotation=True)
    plans = {}
    for compiled in (True, False):
        s = PlannerSettings(hand=hand, gradient=gradient, smooth=smooth, compiled=compiled,
                            gain=20.0)
        plans[compiled] = Planner(panda, cmap, fields, s)
    assert plans[True]._compiled is not None and not plans[True]._compiled.python_fields
    # the sensed hand's observables are made in the kernel from the hand frame
    assert plans[True]._compiled._frame == (hand == "sensed")
    assert plans[False]._compiled is None
    start = panda.posture("ready")
    R0 = panda.hand_pose(start).rotation
    for trial in range(6):
        mu = rng.uniform(panda.lower + 0.05, panda.upper - 0.05)
        if trial % 2:  # inside the joint-limit band
            mu[trial % panda.nq] = panda.lower[trial % panda.nq] + 0.01
        out = {}
        for compiled, planner in plans.items():
            cmap.activation = "tree"  # the same k nearest for both
            ctx = Context(t=0.1, mu=mu, virtual_target=np.array([0.4, 0.1, 0.5]),
                          start=start, start_rotation=R0,
                          target_rotation=np.eye(3), hand=hand,
                          virtual_posture=start + 0.1)
            planner._damping, planner._previous = 0.7, np.full(panda.nq, 0.01 * (-1) ** trial)
            out[compiled] = planner.step(mu, ctx) + (planner._damping,)
        new_c, val_c, app_c, damp_c = out[True]
        new_n, val_n, app_n, damp_n = out[False]
        assert np.allclose(new_c, new_n, rtol=0, atol=1e-12)
        assert np.allclose(app_c, app_n, rtol=0, atol=1e-12)
        assert val_c == pytest.approx(val_n, rel=1e-12, abs=1e-12)
        assert damp_c == damp_n


def test_compiled_plan_equals_numpy_plan(planar3, planar3_map):
    """A whole plan (descent, refinement, record) is the same with the compiled step."""
    from cortical.task import TargetSpec

    start = planar3.posture("home") if "home" in planar3.postures else planar3.lower * 0
    target = TargetSpec(planar3.hand_position(start) + np.array([0.2, -0.3, 0.0]), None)
    lo, hi = planar3.lower, planar3.upper
    res = {}
    for compiled in (True, False):
        cmap = CorticalMap(planar3_map.motor, planar3_map.sensory, planar3_map.variance,
                           jacobian=planar3_map.jacobian, neighbours=16,
                           extra=planar3_map.extra)
        fields = [TargetField(1.0), ParallelismField(0.1), JointLimitField(lo, hi, 1.0, 0.1)]
        p = Planner(planar3, cmap, fields, PlannerSettings(compiled=compiled))
        res[compiled] = p.plan(start, [target])
    a, b = res[True].planned.postures, res[False].planned.postures
    assert a.shape == b.shape
    assert np.allclose(a, b, rtol=0, atol=1e-9)
    assert res[True].status == res[False].status


def test_step_buffer_names_are_their_parts(panda, panda_map):
    """The named indices of the step's buffer (kernels._MU ...) are the order of
    kernels.STEP_BUFFERS, and the descent run's views (kernels.StepViews) are those parts of
    the buffer."""
    names = [name for name, _ in kernels.STEP_BUFFERS]
    for i, name in enumerate(names):
        assert getattr(kernels, "_" + name.upper()) == i, name
    pl = Planner(panda, panda_map, [TargetField(1.0)], PlannerSettings())
    step = pl._compiled
    buf, layout = step.buffer, step.layout
    for name in kernels.StepViews._fields:
        i = names.index(name)
        view = getattr(step._views, name)
        assert np.shares_memory(view, buf) and view.size == layout[i + 1] - layout[i]
        assert view.__array_interface__["data"][0] == buf[layout[i]:].__array_interface__["data"][0]
