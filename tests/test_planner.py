"""The planner: virtual target, descent behaviour, hand modes, refinement, out-of-reach."""

from __future__ import annotations

import numpy as np
import pytest

from cortical.fields import Context, JointLimitField, ParallelismField, TargetField
from cortical.inverse import refine
from cortical.planner import Planner, PlannerSettings
from cortical.task import TargetSpec
from cortical.virtual_target import VirtualTarget, minimum_jerk


def test_minimum_jerk_profile():
    tau = np.linspace(0, 1, 101)
    s = minimum_jerk(tau)
    assert s[0] == 0 and s[-1] == pytest.approx(1)
    assert np.all(np.diff(s) >= 0)
    # zero velocity and acceleration at both ends (finite differences)
    v = np.gradient(s, tau)
    assert abs(v[0]) < 1e-3 and abs(v[-1]) < 1e-3
    assert minimum_jerk(0.5) == pytest.approx(0.5)


def test_virtual_target_moves_then_holds():
    vt = VirtualTarget(np.zeros(3), np.array([1.0, 0, 0]), duration=2.0)
    assert np.allclose(vt.position(0), 0)
    assert np.allclose(vt.position(1.0), [0.5, 0, 0])
    assert np.allclose(vt.position(2.0), [1, 0, 0])
    assert np.allclose(vt.position(5.0), [1, 0, 0])


@pytest.mark.parametrize("hand", ["sensed", "exact"])
def test_task_already_met_gives_zero_motion(planar3, planar3_map, hand):
    start = planar3.posture("home")
    here = TargetSpec(planar3.hand_position(start))
    p = Planner(planar3, planar3_map, [TargetField(1.0)], PlannerSettings(hand=hand, refine=False))
    res = p.plan(start, [here])
    assert np.abs(res.trajectory.postures - start).max() < 1e-9
    assert res.reached


def test_task_already_met_open_loop(planar3, planar3_map):
    """Open loop: the hand is where the map says, so a target at the map's estimate is met."""
    start = planar3.posture("home")
    here = TargetSpec(planar3_map.forward(start)[:3])
    p = Planner(planar3, planar3_map, [TargetField(1.0)], PlannerSettings(hand="map", refine=False))
    res = p.plan(start, [here])
    assert np.abs(res.trajectory.postures - start).max() < 1e-6


@pytest.mark.parametrize("hand", ["map", "sensed", "exact"])
def test_potential_decreases_with_target_held(planar3, planar3_map, hand):
    start = planar3.posture("home")
    goal = np.array([0.6, 2.0, 0.0])
    fields = [TargetField(1.0), JointLimitField(planar3.lower, planar3.upper, 0.01)]
    p = Planner(planar3, planar3_map, fields, PlannerSettings(hand=hand, refine=False))
    p.gain = 5.0
    p._auto_gain = False
    mu = start.copy()
    ctx = Context(t=0, mu=mu, virtual_target=goal, start=start, hand=hand)
    values = []
    for _ in range(200):
        ctx.mu = mu
        mu, v, _ = p.step(mu, ctx)
        values.append(v)
    values = np.array(values)
    assert values[-1] < 0.05 * values[0]
    assert np.all(np.diff(values) <= 1e-12)


def test_eq6_paper_form_diverges_where_eq7_converges(planar2, planar2_map):
    """Side by side on the paper's planar2 map in open loop: eq. 6 oscillates and drifts away
    (its extra term (mu - mu_bar) e_bar / sigma^2 depends on the field's level); eq. 7 reaches
    the target to within the map's error."""
    start = planar2.posture("home")
    target = TargetSpec(np.array([0.2, 1.6, 0.0]))
    out = {}
    for form in ("exact", "paper"):
        p = Planner(planar2, planar2_map, [TargetField(1.0)],  # eq. 5 as the paper: explicit
                    PlannerSettings(hand="map", gradient=form, refine=False, smooth=False))
        out[form] = p.plan(start, [target]).summary
    assert out["exact"]["final_error"] < 0.2  # a few % of reach: the map's own error
    assert out["paper"]["final_error"] > 2 * out["exact"]["final_error"]
    assert out["paper"]["path_ratio"] > 3 * out["exact"]["path_ratio"]


def test_sensed_hand_and_refinement_reach_planar_target(planar3, planar3_map):
    start = planar3.posture("home")
    target = TargetSpec(np.array([0.2, 2.0, 0.0]))
    res = Planner(planar3, planar3_map, [TargetField(1.0)], PlannerSettings()).plan(start, [target])
    assert res.reached and res.summary["final_error"] < 1e-3
    assert res.summary["path_ratio"] < 1.1  # a nearly straight hand path
    assert res.trajectory.meta["status"] == "reached"


def test_parallelism_reduces_orientation_drift(planar3, planar3_map):
    """Figure 4: the same reach with a parallelism field changes the hand orientation less."""
    start = planar3.posture("home")
    target = TargetSpec(np.array([0.2, 2.0, 0.0]))
    drift = {}
    for w in (0.0, 1.0):
        fields = [TargetField(1.0)] + ([ParallelismField(w)] if w else [])
        res = Planner(planar3, planar3_map, fields, PlannerSettings()).plan(start, [target])
        assert res.reached
        drift[w] = res.summary["orientation_drift"]
    assert drift[1.0] < 0.5 * drift[0.0]


def test_out_of_reach_slides_to_closest_boundary_point(planar2, planar2_map):
    """Section 5: a target outside the workspace ends at the closest reachable point."""
    target = np.array([2.2, 1.2, 0.0])
    g = np.stack(np.meshgrid(np.linspace(planar2.lower[0], planar2.upper[0], 400),
                             np.linspace(planar2.lower[1], planar2.upper[1], 400)), -1)
    X = planar2.hand_position(g.reshape(-1, 2))
    d = np.linalg.norm(X - target, axis=1)
    closest = X[d.argmin()]
    res = Planner(planar2, planar2_map, [TargetField(1.0)], PlannerSettings()).plan(
        planar2.posture("home"), [TargetSpec(target)])
    assert not res.reached
    assert res.summary["final_error"] == pytest.approx(d.min(), abs=2e-3)
    assert np.linalg.norm(res.trajectory.hand[-1] - closest) < 0.05  # flat along the arc
    assert len(res.planned) < 1000  # the descent stops; no endless loop


def test_waypoints_followed_in_order(planar3, planar3_map):
    start = planar3.posture("home")
    wps = [TargetSpec(np.array([0.6, 2.0, 0.0])), TargetSpec(np.array([1.6, 1.2, 0.0]))]
    res = Planner(planar3, planar3_map, [TargetField(1.0)],
                  PlannerSettings(duration=1.5)).plan(start, wps)
    hand = res.trajectory.hand
    d0 = np.linalg.norm(hand - wps[0].position, axis=1)
    d1 = np.linalg.norm(hand - wps[1].position, axis=1)
    assert d0.min() < 0.02
    assert d0.argmin() < d1.argmin()
    assert res.reached


def test_refine_reaches_panda_poses_with_map_seeds(panda, panda_map):
    """Full poses: damped least squares from 'ready', restarted from the map's candidate
    postures (the map as inverse model) when it stalls."""
    from cortical.inverse import candidate_postures

    rng = np.random.default_rng(0)
    for goal in panda.sample(6, rng):
        M = panda.hand_pose(goal)
        target = TargetSpec(M.translation.copy(), M.rotation.copy())
        seeds = candidate_postures(panda_map, target.position, target.rotation, k=8)
        q, info = refine(panda, panda.posture("ready"), target, panda.lower, panda.upper,
                         seeds=seeds, restarts=8, seed=1)
        M2 = panda.hand_pose(q)
        assert info["converged"]
        assert np.linalg.norm(M2.translation - target.position) < 1e-5
        assert panda.within_limits(q)


def test_candidate_postures_are_the_nearest_elements(panda, panda_map):
    """The lookup returns the motor prototypes of the elements whose sensory prototypes lie
    nearest to the goal, nearest first."""
    from cortical.inverse import candidate_postures

    goal = panda_map.sensory[17, :3] + 0.001
    cands = candidate_postures(panda_map, goal, None, k=4)
    nearest = np.argsort(np.linalg.norm(panda_map.sensory[:, :3] - goal, axis=1))[:4]
    assert nearest[0] == 17
    assert np.array_equal(cands, panda_map.motor[nearest])


@pytest.mark.parametrize("hand", ["map", "sensed", "exact"])
def test_panda_reaches_random_targets_with_refinement(panda, panda_map, hand):
    rng = np.random.default_rng(7)
    start = panda.posture("ready")
    fields = [TargetField(1.0), JointLimitField(panda.lower, panda.upper, 0.01)]
    for goal in panda.sample(3, rng):
        target = TargetSpec(panda.hand_position(goal))
        res = Planner(panda, panda_map, fields, PlannerSettings(hand=hand)).plan(start, [target])
        assert res.summary["final_error"] < 1e-3
        assert res.summary["within_limits"]


@pytest.mark.parametrize("changes", [{"hand": "mapp"}, {"gradient": "papr"}, {"dt": 0.0},
                                     {"duration": float("nan")}])
def test_programming_errors_raise_value_error_not_bad_input(changes):
    """Settings built in code are the programmer's: a ValueError, not the CLI's SpecError
    (exit 2, 'bad input')."""
    from cortical.errors import CorticalError

    with pytest.raises(ValueError) as e:
        PlannerSettings(**changes)
    assert not isinstance(e.value, CorticalError)


def test_unknown_gradient_form_is_refused_not_read_as_eq6(planar3, planar3_map):
    from cortical.fields import sampled_gradient

    mu = planar3.postures["home"]
    code = planar3_map.population_code(mu)
    samples = np.ones(len(code.index[0]))
    sampled_gradient(samples, planar3_map, mu, code, "paper")
    with pytest.raises(ValueError, match="form must be"):
        sampled_gradient(samples, planar3_map, mu, code, "Exact")



@pytest.mark.parametrize("profile", ["minimum_jerk", "linear"])
def test_virtual_target_track_is_position_and_rotation_at_each_time(panda, profile):
    """VirtualTarget.track (the descent's whole virtual target at once) gives what position
    and rotation give at each time, before, during and after the move."""
    rng = np.random.default_rng(4)
    a, b = panda.sample(2, rng)
    Ra, Rb = panda.hand_pose(a).rotation, panda.hand_pose(b).rotation
    times = np.r_[0.0, np.linspace(0.01, 2.5, 250)]
    for R0, RT in ((Ra, Rb), (None, Rb), (None, None)):
        vt = VirtualTarget(panda.hand_position(a), panda.hand_position(b), 2.0, profile, R0, RT)
        positions, rotations, postures = vt.track(times)
        assert postures is None
        assert np.abs(positions - np.array([vt.position(t) for t in times])).max() < 1e-15
        if RT is None:
            assert rotations is None
        else:
            ref = np.array([vt.rotation(t) for t in times])
            assert np.abs(np.asarray(rotations) - ref).max() < 1e-12


def test_route_target_track_is_its_posture_position_and_rotation(panda):
    from cortical.virtual_target import RouteTarget

    rng = np.random.default_rng(5)
    route = panda.sample(4, rng)
    R = panda.hand_pose(route[-1]).rotation
    vt = RouteTarget(panda, route, 1.5, R)
    times = np.linspace(0.0, 2.0, 37)
    positions, rotations, postures = vt.track(times)
    for k, t in enumerate(times):
        assert np.array_equal(postures[k], vt.posture(t))
        assert np.allclose(positions[k], vt.position(t), atol=1e-15)
        assert np.allclose(rotations[k], vt.rotation(t), atol=1e-15)


def test_auto_gain_gauss_newton_is_the_steps_own_curvature(panda):
    """The semi-implicit step's default gain: factor / (dt lambda_max) of the fields'
    Gauss-Newton curvature with the exact Jacobian. At the start the position residual is
    zero, so it is the Hessian's gain; with a rotation target it is J_r^T J_r's (computed
    here by hand); a field without a curvature (repulsion) adds its finite-difference
    Hessian."""
    from cortical.descent import _hessian, auto_gain
    from cortical.fields import RepulsionField

    rng = np.random.default_rng(6)
    mu, other = panda.sample(2, rng)
    hand = panda.hand_position(mu)
    ctx = Context(t=0.0, mu=mu, virtual_target=hand, start=mu,
                  start_rotation=panda.hand_pose(mu).rotation)
    position = [TargetField(1.0)]
    g_h = auto_gain(panda, position, ctx, 0.01, 3.0)
    g_gn = auto_gain(panda, position, ctx, 0.01, 3.0, gauss_newton=True)
    assert g_gn == pytest.approx(g_h, rel=1e-6)

    ctx.target_rotation = panda.hand_pose(other).rotation
    pose = [TargetField(1.0, 0.05)]
    _, J = panda.observe_jacobian(mu)
    Jr = J[:12] * pose[0]._scale(ctx)
    lam = np.linalg.eigvalsh(Jr.T @ Jr).max()
    assert auto_gain(panda, pose, ctx, 0.01, 3.0, True) == pytest.approx(3.0 / (0.01 * lam),
                                                                        rel=1e-12)
    rep = RepulsionField(other + 0.1, weight=0.5, width=0.4)
    H = Jr.T @ Jr + _hessian(panda, [rep], ctx)
    lam2 = np.abs(np.linalg.eigvalsh(0.5 * (H + H.T))).max()
    assert auto_gain(panda, pose + [rep], ctx, 0.01, 3.0, True) == pytest.approx(
        3.0 / (0.01 * lam2), rel=1e-12)


def test_hold_ends_on_the_target_with_the_refinement_to_finish(panda, panda_map):
    """With the refinement on (hand sensed), the hold ends at the first step whose exact hand
    is within the tolerance, or where its error stalls (came down by less than one tolerance
    over the last STALL_STEPS steps); without it, the descent holds until
    the posture settles (or the hold's time is up)."""
    from cortical.descent import STALL_STEPS

    rng = np.random.default_rng(7)
    start = panda.posture("ready")
    goal = panda.hand_position(panda.sample(1, rng)[0] * 0.3 + start * 0.7)
    s = PlannerSettings(hand="sensed", refine=True)
    p = Planner(panda, panda_map, [TargetField(1.0)], s)
    d = p.descend(start, [TargetSpec(goal)])
    n_move = int(round(s.duration / s.dt))
    n_max = n_move + int(round(s.hold / s.dt))
    assert n_move < d.steps < n_max
    errors = np.linalg.norm(panda.hand_position(np.asarray(d.postures)) - goal, axis=1)
    hold = errors[n_move + 1:] / s.tolerance  # the hold's steps
    stalled = [k >= STALL_STEPS and hold[k] > hold[k - STALL_STEPS] - 1.0
               for k in range(len(hold))]
    ends = [e <= 1.0 or st for e, st in zip(hold, stalled, strict=True)]
    assert ends[-1] and not any(ends[:-1])  # the first step where it may end

    off = Planner(panda, panda_map, [TargetField(1.0)],
                  PlannerSettings(hand="sensed", refine=False))
    d2 = off.descend(start, [TargetSpec(goal)])
    assert d2.steps > d.steps
    steps = np.abs(np.diff(np.asarray(d2.postures), axis=0)).max(axis=1)
    assert d2.steps == n_max or steps[-1] < s.settle
    assert np.all(steps[n_move:-1] >= s.settle)  # no earlier settled step in the hold


def test_refine_keeps_the_best_of_all_attempts_when_none_converges(planar2):
    """Out of reach no attempt converges: the refinement returns the closest posture of all
    its attempts (the start's and the restarts'), not only of the first."""
    target = TargetSpec(np.array([2.2, 1.2, 0.0]))
    lower, upper = planar2.lower, planar2.upper
    start = np.array([0.374, 0.2745])  # a local closest point, 11 mm short of the best
    q1, info1 = refine(planar2, start, target, lower, upper)
    q, info = refine(planar2, start, target, lower, upper, restarts=8, seed=0)
    assert not info1["converged"] and not info["converged"] and info["restarts_used"] == 8
    err = np.linalg.norm(planar2.hand_position(q) - target.position)
    assert err == pytest.approx(info["error"])
    assert err < info1["error"] - 5e-3
    rng = np.random.default_rng(0)
    draws = rng.uniform(lower, upper, size=(8, 2))
    errs = [refine(planar2, d, target, lower, upper)[1]["error"] for d in draws]
    assert err <= min(errs) + 1e-12


def test_hold_ends_where_the_error_stalls(panda, panda_map):
    """A target out of reach: the hand never gets within the tolerance; with the refinement
    on the hold ends at the first step whose error came down by less than one tolerance over
    the last STALL_STEPS steps (before the hold's time is up)."""
    from cortical.descent import STALL_STEPS

    start = panda.posture("ready")
    goal = np.array([1.6, 0.3, 0.4])  # beyond the Panda's reach
    s = PlannerSettings(hand="sensed", refine=True)
    d = Planner(panda, panda_map, [TargetField(1.0)], s).descend(start, [TargetSpec(goal)])
    n_move = int(round(s.duration / s.dt))
    n_max = n_move + int(round(s.hold / s.dt))
    errors = np.linalg.norm(panda.hand_position(np.asarray(d.postures)) - goal, axis=1)
    hold = errors[n_move + 1:] / s.tolerance
    assert hold.min() > 1.0 and n_move + STALL_STEPS < d.steps < n_max
    stalled = [k >= STALL_STEPS and hold[k] > hold[k - STALL_STEPS] - 1.0
               for k in range(len(hold))]
    assert stalled[-1] and not any(stalled[:-1])


def test_visits_pass_points_in_order():
    """The waypoint check's samples: in order, each waypoint where the path first passes it
    within its tolerance (the least error of that pass), else its closest approach; a point
    visited twice (out and back) is matched to the visit its order allows."""
    from cortical.record import _position_scores, _visits

    t = np.linspace(0.0, 1.0, 101)
    hand = np.c_[np.r_[t, 1.0 - t], np.zeros(202), np.zeros(202)]  # 0 -> 1 -> 0 along x
    x = [np.array([v, 0.0, 0.0]) for v in (0.0, 1.0, 0.5)]

    def visits(points, tol=1e-3):
        return _visits(_position_scores(hand, points, tol))

    assert visits(x[:2]) == [0, 100]
    assert visits([x[1], x[0]]) == [100, 201]
    assert visits(x) == [0, 100, 151]  # 0.5 on the way back, after the far end
    assert visits([np.array([0.5, 0.3, 0.0])]) == [50]  # never within: the closest approach
    assert visits([x[2]], tol=0.2) == [50]  # within from 0.3 to 0.7: that pass's closest
    # a waypoint out of reach (its closest approach early, at 0.2) after one the path passes
    # late (1.0) does not pull the first one's sample back: the first is passed, exactly
    off = np.array([0.2, 0.5, 0.0])
    assert visits([x[1], off]) == [100, 181]  # 0.2 on the way back
    assert visits([off, x[1]]) == [20, 100]


def test_missed_waypoint_is_not_reached(planar3, planar3_map):
    """A plan that ends on its last target but never comes near an earlier waypoint (out of
    reach) is not reached, and the summary says which waypoint and by how much."""
    start = planar3.posture("home")
    wps = [TargetSpec(np.array([0.0, 3.6, 0.0])), TargetSpec(np.array([1.6, 1.2, 0.0]))]
    res = Planner(planar3, planar3_map, [TargetField(1.0)],
                  PlannerSettings(duration=1.5)).plan(start, wps)
    s = res.summary
    assert s["final_error"] <= s["tolerance"]
    (w,) = s["waypoint_errors"]
    assert not w["reached"] and w["position"] > 0.5
    d = np.linalg.norm(res.trajectory.hand - wps[0].position, axis=1)
    assert w["position"] == pytest.approx(d.min(), abs=1e-3)
    assert not res.reached


def test_a_waypoint_held_off_by_a_field_is_finished_by_the_refinement(planar3, planar3_map):
    """The parallelism field holds the hand off the first waypoint (its hold stalls there):
    with the refinement on, the exact body finishes the waypoint before the next target, so
    the plan passes both; without it the summary reports the waypoint missed."""
    from cortical.fields import ParallelismField

    start = planar3.posture("home")
    wps = [TargetSpec(planar3.hand_position(np.array([0.5, 1.2, 1.0]))),
           TargetSpec(planar3.hand_position(np.array([1.2, 0.8, 1.5])))]
    out = {}
    for finish in (True, False):
        fields = [TargetField(1.0), ParallelismField(1.0)]
        out[finish] = Planner(planar3, planar3_map, fields,
                              PlannerSettings(refine=finish)).plan(start, wps)
    (w_off,) = out[False].summary["waypoint_errors"]
    assert not w_off["reached"] and w_off["position"] > 2 * out[False].summary["tolerance"]
    (w_on,) = out[True].summary["waypoint_errors"]
    assert w_on["reached"] and out[True].reached
