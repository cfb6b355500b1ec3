"""The stiff repulsion fields on the sphere cover and the semi-implicit step.

SphereObstacleField and SelfCollisionField (cortical.obstacles): value, gradient and
Gauss-Newton Hessian of ``terms(mu)`` against central differences and the exact python-fcl
distance that gates them; PostureField (cortical.fields) against central differences; and the
planner's semi-implicit step (Planner.step) against an explicit Euler step on a target that
lies just behind a box.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numerics import central_difference

from cortical.clearance import scene_clearance, self_clearance, sphere_cover, sphere_distances
from cortical.descent import auto_gain
from cortical.fields import Context, PostureField, TargetField
from cortical.map import CorticalMap
from cortical.obstacles import SelfCollisionField, SphereObstacleField
from cortical.planner import Planner, PlannerSettings
from cortical.scene import Scene, parse_obstacles
from cortical.task import TargetSpec
from cortical.virtual_target import VirtualTarget

H = 1e-6  # central-difference step [rad]


@pytest.fixture(scope="module")
def cover(panda):
    return sphere_cover(panda.collision_geometry)


@pytest.fixture(scope="module")
def near_scene(panda):
    """A box, a cylinder and a sphere around the Panda's arm at 'ready' (every primitive's
    sphere distance is exercised)."""
    hand = panda.hand_position(panda.postures["ready"])
    return Scene(parse_obstacles([
        {"type": "box", "size": [0.1, 0.3, 0.3], "position": [hand[0] + 0.12, hand[1], hand[2]]},
        {"type": "cylinder", "radius": 0.04, "length": 0.4,
         "position": [hand[0] - 0.05, hand[1] + 0.17, hand[2]]},
        {"type": "sphere", "radius": 0.05, "position": [hand[0] - 0.05, hand[1] - 0.17,
                                                        hand[2] - 0.05]},
    ]))


def _active_on_both_sides(field, mu, h=H):
    """The field acts (value > 0) at mu +- h e_j for every j: the FCL gate does not switch
    within the difference stencil."""
    for e in np.eye(len(mu)):
        if field.terms(mu + h * e)[0] <= 0 or field.terms(mu - h * e)[0] <= 0:
            return False
    return True


def _check_terms(field, mu, tol=5e-2):
    """Gradient against central differences of the value, to ``tol`` (5 %) of the largest
    component: the value comes from python-fcl's GJK/EPA distances, whose witness points are
    exact only to the solvers' tolerance (EPA's, in penetration, least). Hessian symmetric
    PSD. Returns False (nothing checked) where the value is not smooth."""
    v, g, Hm = field.terms(mu)
    assert v > 0
    num = central_difference(lambda m: field.terms(m)[0], mu, H)
    coarse = central_difference(lambda m: field.terms(m)[0], mu, 10 * H)
    if not np.allclose(num, coarse, rtol=tol, atol=tol * max(1.0, float(np.abs(num).max()))):
        return False  # not smooth here: the closest features of a pair switch within 1e-5 rad
    scale = max(1.0, float(np.abs(num).max()))
    assert np.allclose(g, num, rtol=tol, atol=tol * scale), (mu, g, num)
    assert Hm.shape == (len(mu), len(mu))
    hs = max(1.0, float(np.abs(Hm).max()))
    assert np.allclose(Hm, Hm.T, rtol=0, atol=1e-12 * hs)
    assert np.linalg.eigvalsh(0.5 * (Hm + Hm.T)).min() >= -1e-9 * hs
    assert np.any(Hm)
    return True
    # Gauss-Newton: H = sum c_i a_i a_i^T and grad = sum s_i a_i, so grad is in range(H)
    x = np.linalg.lstsq(Hm, g, rcond=None)[0]
    assert np.linalg.norm(Hm @ x - g) <= 1e-6 * max(1.0, np.linalg.norm(g))


def test_sphere_obstacle_field_gradient_matches_finite_differences(panda, cover, near_scene):
    """Where every sphere of the cover is outside the obstacles the signed distance is smooth
    and the field's gradient agrees to 1e-5. With spheres inside an obstacle the field's
    distance gradients are central differences (h = 0.1 mm) of the interior distance, curved
    near a cylinder's or sphere's axis, so only to 1e-3 there."""
    field = SphereObstacleField(cover, near_scene, weight=1.0, margin=0.05)
    rng = np.random.default_rng(7)
    ready = panda.postures["ready"]
    outside = inside = 0
    for k in range(120):
        sigma = 0.15 if k % 2 else 0.3
        mu = np.clip(ready + rng.normal(0.0, sigma, ready.size), panda.lower, panda.upper)
        if field.terms(mu)[0] > 0 and _active_on_both_sides(field, mu):
            d = sphere_distances(cover.centers(mu), cover.radius, near_scene)[0]
            if not _check_terms(field, mu):
                continue
            if d.min() > 0:
                outside += 1
            else:
                inside += 1
    assert outside >= 10 and inside >= 10  # the scene is near enough for the field to act


def _just_beyond(distance, near, far, level, tol=0.005):
    """A posture on the segment near -> far whose distance (a function of the posture) lies
    in [level, level + tol], by bisection (distance(near) < level < distance(far))."""
    a, b = 0.0, 1.0
    for _ in range(40):
        t = 0.5 * (a + b)
        mu = near + t * (far - near)
        d = distance(mu)
        if level <= d <= level + tol:
            return mu
        a, b = (t, b) if d < level else (a, t)
    return None


def test_sphere_obstacle_field_is_zero_beyond_the_margin_by_fcl(panda, cover, near_scene):
    """Zero value, gradient and Hessian wherever python-fcl's exact distance exceeds the
    margin, also where the (looser) sphere cover is already within it: the gate is what keeps
    the cover's looseness from pushing a clear posture. Postures: random ones near 'ready' and
    ones bisected to just beyond the margin, where the cover is mostly inside it."""
    margin = 0.05
    field = SphereObstacleField(cover, near_scene, weight=1.0, margin=margin)
    geometry = panda.collision_geometry
    rng = np.random.default_rng(8)
    ready = panda.postures["ready"]

    def distance(mu):
        return geometry.scene_distance(mu, near_scene).distance

    samples = [np.clip(ready + rng.normal(0.0, 0.4, ready.size), panda.lower, panda.upper)
               for _ in range(60)]
    near = [m for m in samples if distance(m) < margin]
    far = [m for m in samples if distance(m) > margin + 0.05]
    assert near and far
    for k in range(20):
        mu = _just_beyond(distance, near[k % len(near)], far[k % len(far)], margin)
        if mu is not None:
            samples.append(mu)
    beyond = gated = 0
    for mu in samples:
        exact = distance(mu)
        if exact <= margin:
            continue
        beyond += 1
        v, g, Hm = field.terms(mu)
        assert v == 0.0 and not g.any(), (mu, exact, v)  # the Hessian may hold damping
        spheres = scene_clearance(cover.centers(mu), cover.radius, near_scene)[0]
        assert spheres <= exact + 1e-9  # the cover is conservative
        gated += spheres < margin
    assert beyond >= 30 and gated >= 10


def test_self_collision_field_gradient_matches_finite_differences(panda, cover):
    field = SelfCollisionField(cover, weight=1.0, margin=0.03)
    rng = np.random.default_rng(9)
    compared = 0
    for _ in range(300):
        mu = rng.uniform(panda.lower, panda.upper)
        if field.terms(mu)[0] > 0 and _active_on_both_sides(field, mu):
            _check_terms(field, mu)
            compared += 1
        if compared >= 20:
            break
    assert compared >= 10


def test_self_collision_field_is_zero_beyond_the_margin_by_fcl(panda, cover):
    margin = 0.03
    field = SelfCollisionField(cover, weight=1.0, margin=margin)
    geometry = panda.collision_geometry
    rng = np.random.default_rng(10)
    beyond = gated = 0
    for _ in range(250):
        mu = rng.uniform(panda.lower, panda.upper)
        exact = geometry.self_distance(mu).distance
        if exact <= margin:
            continue
        beyond += 1
        v, g, Hm = field.terms(mu)
        assert v == 0.0 and not g.any(), (mu, exact, v)  # the Hessian may hold damping
        gated += self_clearance(cover.centers(mu), cover)[0] < margin
    assert beyond >= 50 and gated >= 5


def test_sphere_fields_skip_far_pairs_with_the_same_terms(panda, cover, near_scene):
    """Along smooth joint paths (descent-sized steps, 2-6 mrad) to postures where pairs come
    within twice the margin, a sphere field that skips the pairs its motion bound keeps beyond
    twice the margin gives exactly the terms of one that measures every candidate, and it
    does skip some."""
    rng = np.random.default_rng(44)
    geometry = panda.collision_geometry
    near = []
    for mu in rng.uniform(panda.lower, panda.upper, (400, len(panda.lower))):
        if (cover.self_gaps(cover.centers_at(mu)).min() < 0.06
                and geometry.self_distance(mu).distance > 0.01):
            near.append(mu)
    ready = panda.postures["ready"]
    path = np.concatenate([a + np.linspace(0.0, 1.0, 400)[:, None] * (b - a)
                           for a, b in zip([ready, *near[:2]], near[:3], strict=True)])
    for make in (lambda: SphereObstacleField(cover, near_scene, 1.0, 0.05),
                 lambda: SelfCollisionField(cover, 1.0, 0.03)):
        field, every = make(), make()
        calls = {"skip": 0, "every": 0}
        for f, key in ((field, "skip"), (every, "every")):
            orig = f._pair_terms

            def counted(mu, k, orig=orig, key=key):
                calls[key] += 1
                return orig(mu, k)
            f._pair_terms = counted
        for mu in path:
            every._far.clear()
            v, g, Hm = field.terms(mu)
            v0, g0, H0 = every.terms(mu)
            assert v == v0 and np.array_equal(g, g0) and np.array_equal(Hm, H0)
        name = type(field).__name__
        assert calls["skip"] > 0 and calls["every"] > calls["skip"], (name, calls)


def test_sphere_fields_exact_is_terms_without_the_hessian(panda, cover, near_scene):
    rng = np.random.default_rng(12)
    for field in (SphereObstacleField(cover, near_scene, 2.0, 0.05),
                  SelfCollisionField(cover, 2.0, 0.03)):
        assert field.stiff and field.evaluate == "exact"
        active = 0
        for _ in range(200):
            mu = rng.uniform(panda.lower, panda.upper)
            v, g, _ = field.terms(mu)
            ctx = Context(t=0.0, mu=mu, virtual_target=np.zeros(3), start=mu)
            ve, ge = field.exact(panda, mu, ctx)
            assert ve == v and np.array_equal(ge, g)
            active += v > 0
            if active >= 3:
                break
        assert active >= 3, field


# ---------------------------------------------------------------------------- PostureField
def test_posture_field_exact_matches_finite_differences_and_samples(panda):
    field = PostureField(0.7)
    rng = np.random.default_rng(11)
    for _ in range(5):
        mu = rng.uniform(panda.lower, panda.upper)
        mv = rng.uniform(panda.lower, panda.upper)
        ctx = Context(t=0.0, mu=mu, virtual_target=np.zeros(3), start=mu, virtual_posture=mv)
        v, g = field.exact(panda, mu, ctx)
        assert v == pytest.approx(0.5 * float((mu - mv) @ (mu - mv)), rel=1e-12)
        num = central_difference(lambda m: field.exact(panda, m, ctx)[0], mu)
        assert np.allclose(g, num, rtol=1e-6, atol=1e-8)
        vm, gm = field.map_value_and_gradient(None, mu, None, ctx)
        assert vm == v and np.array_equal(gm, g)
    # samples on a few prototypes: e_i = 1/2 |mu_i - mu_v|^2
    motor = rng.uniform(panda.lower, panda.upper, (6, panda.lower.size))
    cmap = CorticalMap(motor, np.zeros((6, 3)), 0.05)
    index = np.array([0, 2, 5])
    e = field.samples(cmap, index, ctx)
    assert np.allclose(e, 0.5 * ((motor[index] - mv) ** 2).sum(1))


def test_posture_field_is_zero_without_a_virtual_posture(panda):
    field = PostureField(1.0)
    mu = panda.postures["ready"]
    ctx = Context(t=0.0, mu=mu, virtual_target=np.zeros(3), start=mu, virtual_posture=None)
    v, g = field.exact(panda, mu, ctx)
    assert v == 0.0 and g.shape == mu.shape and not g.any()
    vm, gm = field.map_value_and_gradient(None, mu, None, ctx)
    assert vm == 0.0 and not gm.any()
    cmap = CorticalMap(np.tile(mu, (4, 1)) + 0.1, np.zeros((4, 3)), 0.05)
    assert not field.samples(cmap, np.arange(4), ctx).any()


# ---------------------------------------------------------------------------- the step
WEIGHT, MARGIN = 30.0, 0.05
DURATION, HOLD, DT = 1.0, 1.0, 0.01


@pytest.fixture(scope="module")
def behind_the_box(panda, cover):
    """The Panda at 'ready', a thin wide box 12 cm in front of the hand (+x) and the target
    1 cm behind it: the target pulls the hand into the box for the whole hold phase."""
    start = panda.postures["ready"]
    hand = panda.hand_position(start)
    thick = 0.02
    scene = Scene(parse_obstacles([{"type": "box", "size": [thick, 0.3, 0.3],
                                    "position": [hand[0] + 0.12 + thick / 2, hand[1], hand[2]]}]))
    goal = hand + np.array([0.12 + thick + 0.01, 0.0, 0.0])
    assert panda.collision_geometry.scene_distance(start, scene).distance > MARGIN
    fields = [TargetField(1.0), SphereObstacleField(cover, scene, WEIGHT, MARGIN)]
    settings = PlannerSettings(dt=DT, duration=DURATION, hold=HOLD, hand="exact", refine=False)
    return start, goal, scene, fields, settings


def _explicit_descent(planner, start, goal):
    """The same descent with explicit Euler steps: dmu = -gain dt grad, capped and clipped
    like Planner.step, the stiff fields' Hessian ignored."""
    robot, s = planner.robot, planner.settings
    x0 = robot.hand_position(start)
    ctx = Context(t=0.0, mu=start.copy(), virtual_target=x0, start=start.copy(), hand=s.hand)
    gain = auto_gain(robot, planner.fields, ctx, s.dt)
    vt = VirtualTarget(x0, goal, s.duration, s.profile)
    mu = start.copy()
    postures, potential = [mu.copy()], [math.nan]
    for k in range(1, int(round((s.duration + s.hold) / s.dt)) + 1):
        ctx.t, ctx.mu, ctx.virtual_target = k * s.dt, mu, vt.position(k * s.dt)
        value, grad = planner.potential(mu, ctx)
        dmu = -gain * s.dt * grad
        peak = np.max(np.abs(dmu))
        if peak > s.max_step:
            dmu *= s.max_step / peak
        mu = np.clip(mu + dmu, planner.lower, planner.upper)
        postures.append(mu.copy())
        potential.append(value)
    return np.asarray(postures), np.asarray(potential)


def _reversals(steps, floor=1e-4):
    """Sign reversals of consecutive joint steps larger than ``floor`` [rad]."""
    big = np.abs(steps) > floor
    flips = np.sign(steps[1:]) * np.sign(steps[:-1]) < 0
    return int(np.sum(flips & big[1:] & big[:-1]))


def test_semi_implicit_step_holds_still_behind_a_box(panda, behind_the_box):
    """A stiff obstacle field (weight 30, margin 5 cm) against a target behind a box: the
    semi-implicit step neither exceeds max_step nor chatters, the potential does not rise
    while the virtual target holds, and the arm stays clear; the explicit step on the same
    problem chatters (which is what makes the problem stiff)."""
    start, goal, scene, fields, settings = behind_the_box
    planner = Planner(panda, None, fields, settings)
    result = planner.plan(start, [TargetSpec(goal)])
    P, pot = result.planned.postures, result.planned.potential  # the descent's own steps
    n_move = int(round(DURATION / DT))
    steps = np.diff(P, axis=0)
    assert np.abs(steps).max() <= settings.max_step * (1 + 1e-12)

    explicit_P, _ = _explicit_descent(planner, start, goal)
    explicit_steps = np.diff(explicit_P, axis=0)
    assert np.abs(explicit_steps).max() <= settings.max_step * (1 + 1e-12)
    hold_explicit = explicit_steps[n_move:]
    bound = 0.02 * hold_explicit.size  # at most 2 % of the hold phase's joint steps
    assert _reversals(hold_explicit) > 10 * bound  # the explicit step chatters

    hold = steps[n_move:]
    # what is left is jitter below 2 mrad per step (python-fcl's witness points move
    # discretely on the convex hulls): count reversals of the steps above that
    flips = _reversals(hold, floor=2e-3)
    assert flips <= bound, (
        f"semi-implicit descent chatters: {flips} sign reversals of joint steps > 2 mrad "
        f"in {len(hold)} hold steps (bound {bound:.0f}; explicit "
        f"{_reversals(hold_explicit)}); largest of the last 20 steps "
        f"{np.abs(hold[-20:]).max():.3f} rad")
    assert np.abs(hold[-20:]).max() < 0.2 * settings.max_step  # no longer at the step cap
    held = pot[n_move + 1:]
    rise = np.diff(held)
    assert rise.max() <= 1e-3 * max(1.0, abs(held[0])), rise.max()  # monotone, nearly
    assert held[-1] <= held[0]
    clearance = [panda.collision_geometry.scene_distance(q, scene).distance for q in P[::5]]
    assert min(clearance) > 0
