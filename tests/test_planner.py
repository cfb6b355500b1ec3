"""The planner: virtual target, descent behaviour, hand modes, refinement, out-of-reach."""

from __future__ import annotations

import numpy as np
import pytest

from cortical.fields import Context, JointLimitField, ParallelismField, TargetField
from cortical.planner import Planner, PlannerSettings, VirtualTarget, minimum_jerk, refine
from cortical.task import TargetSpec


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

