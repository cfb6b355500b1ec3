"""The cortical map (eqs. 1-3), its training variants, and its file, against exact Pinocchio."""

from __future__ import annotations

import io
import json
import zipfile

import numpy as np
import pytest
from conftest import ROBOTS

from cortical.accuracy import evaluate, task_region
from cortical.errors import MapError, MapMismatchError, SpecError, UnknownKeyError, UnknownNameError
from cortical.map import CorticalMap, activation, learning_step, reconstruct, softmax_logits
from cortical.robot import Robot
from cortical.sampling import sample_region
from cortical.training import sensitivity_metric, train


# ---------------------------------------------------------------------------- eq. 1
def test_activation_sums_to_one_and_peaks_at_the_prototype(rng):
    P = rng.uniform(-1, 1, size=(50, 3))
    U = activation(P, P, 0.01)  # every prototype as the input
    assert np.allclose(U.sum(1), 1.0)
    assert np.all(U >= 0)
    assert np.array_equal(U.argmax(1), np.arange(50))  # U_i(mu_i) is the largest of row i
    mu = rng.uniform(-1, 1, 3)
    u = activation(mu, P, 0.05)
    assert u.shape == (50,) and u.sum() == pytest.approx(1.0)


def test_activation_is_the_normalized_gaussian():
    P = np.array([[0.0], [1.0], [3.0]])
    mu = np.array([0.5])
    g = np.exp(-((mu - P[:, 0]) ** 2) / (2 * 0.3))
    assert np.allclose(activation(mu, P, 0.3), g / g.sum())


def test_activation_metric_ignores_zero_weight_joints(rng):
    P = rng.uniform(-1, 1, size=(20, 2))
    mu = rng.uniform(-1, 1, 2)
    w = np.array([1.0, 0.0])
    moved = mu + [0.0, 5.0]
    assert np.allclose(activation(mu, P, 0.1, w), activation(moved, P, 0.1, w))
    assert not np.allclose(activation(mu, P, 0.1), activation(moved, P, 0.1))


def test_softmax_never_underflows_to_denormals():
    U = softmax_logits(np.array([[0.0, -1e6, -50.0]]))
    assert np.all(U > 0) and np.all(U[U > 0] > 1e-300)
    assert U.sum() == pytest.approx(1.0)


# ---------------------------------------------------------------------------- eq. 2
def test_learning_step_by_hand():
    motor = np.array([[0.0, 0.0], [1.0, 0.0]])
    sensory = np.array([[0.0], [2.0]])
    mu_k, beta_k = np.array([0.0, 1.0]), np.array([1.0])
    rate, var = 0.5, 0.5
    # |mu_k - mu_0|^2 = 1, |mu_k - mu_1|^2 = 2: G = exp(-1), exp(-2)
    g = np.exp([-1.0, -2.0])
    U = g / g.sum()
    expected_motor = motor + rate * U[:, None] * (mu_k - motor)
    expected_sensory = sensory + rate * U[:, None] * (beta_k - sensory)
    learning_step(mu_k, beta_k, motor, sensory, rate, var)
    assert np.allclose(motor, expected_motor)
    assert np.allclose(sensory, expected_sensory)
    assert motor[0, 1] == pytest.approx(0.5 * U[0])  # 0.5 * 0.731 = 0.366


# ---------------------------------------------------------------------------- eq. 3
def test_reconstruction_is_the_weighted_sum():
    U = np.array([[0.25, 0.75]])
    B = np.array([[0.0, 4.0], [4.0, 0.0]])
    assert np.allclose(reconstruct(U, B), [[3.0, 1.0]])


def test_paper_map_accuracy_planar2(planar2, planar2_map):
    """The paper's settings (M = 200, eq. 2 one posture at a time): about 2.6 % of reach."""
    ev = evaluate(planar2_map, planar2, count=2000, seed=3)
    assert ev["median_pct"] <= 3.0
    assert ev["median_pct"] >= 0.5  # it is an approximation: a zero error would be suspect


def test_first_order_map_accuracy_planar2(planar2, planar2_map1):
    ev = evaluate(planar2_map1, planar2, count=2000, seed=3)
    assert ev["median_pct"] <= 0.3


def test_forward_against_exact_fk_at_prototypes(planar2, planar2_map1):
    """At its own prototypes a first-order map is close to the body."""
    mu = planar2_map1.motor[::20]
    err = np.linalg.norm(planar2_map1.forward(mu)[:, :3] - planar2.hand_position(mu), axis=1)
    assert np.median(err) < 0.003


# ---------------------------------------------------------------------------- k nearest
def _random_map(rng, M=3000, N=7, S=12, k=16, metric=None, first_order=True):
    motor = rng.uniform(-2, 2, size=(M, N))
    sensory = rng.normal(size=(M, S))
    jac = rng.normal(size=(M, S, N)) if first_order else None
    return CorticalMap(motor, sensory, 0.3, jac, {"neighbours": k}, metric=metric)


def test_k_nearest_activation_matches_the_full_one(planar3, rng):
    s = planar3.map_settings.model_copy(update={"elements": 300, "postures": 3000, "epochs": 2,
                                                "batch": 256, "order": 0})
    full = train(planar3, s)
    knn = CorticalMap(full.motor, full.sensory, full.variance, None, {}, neighbours=40)
    mu = planar3.sample(200, rng)
    a, b = full.forward(mu), knn.forward(mu)
    assert np.max(np.abs(a - b)) < 1e-3
    d2 = ((mu[:, None, :] - full.motor[None]) ** 2).sum(-1)
    code = knn.population_code(mu)
    top = np.sort(np.argsort(d2, axis=1)[:, :40], axis=1)
    assert np.array_equal(np.sort(code.index, axis=1), top)


@pytest.mark.parametrize("metric", [None, np.array([1.0, 0.8, 0.6, 0.5, 0.3, 0.2, 0.0])])
def test_warm_started_single_query_is_exact(rng, metric):
    """Along a smooth path the K = 1 code equals a fresh tree query at every step."""
    cmap = _random_map(rng, metric=metric)
    ref = CorticalMap(cmap.motor, cmap.sensory, cmap.variance, cmap.jacobian, {},
                      neighbours=16, metric=metric)
    mu = rng.uniform(-1, 1, 7)
    requeries = 0
    for i in range(300):
        mu = mu + 0.01 * np.sin(0.05 * i + np.arange(7))
        before = cmap._warm
        one = cmap.population_code(mu)
        requeries += cmap._warm is not before
        many = ref.population_code(np.vstack([mu, mu]))  # the batch path: a plain tree query
        order = np.argsort(one.index[0])
        order_ref = np.argsort(many.index[0])
        assert np.array_equal(one.index[0][order], many.index[0][order_ref])
        assert np.allclose(one.weights[0][order], many.weights[0][order_ref])
        assert np.allclose(one.mean_motor[0], many.mean_motor[0])
    assert requeries < 150  # the candidate set is reused on most steps


@pytest.mark.parametrize("first_order", [True, False])
def test_forward_jacobian_matches_finite_differences(rng, first_order):
    metric = np.array([1.0, 0.8, 0.6, 1.2, 0.3, 0.2, 0.0])
    cmap = _random_map(rng, M=400, k=400, metric=metric, first_order=first_order)
    mu = rng.uniform(-1, 1, 7)
    beta, J = cmap.forward_jacobian(mu)
    assert np.allclose(beta, cmap.forward(mu[None])[0])
    h = 1e-6
    num = np.column_stack([(cmap.forward(mu + h * e) - cmap.forward(mu - h * e)) / (2 * h)
                           for e in np.eye(7)])
    assert np.allclose(J, num, atol=1e-5 * (1 + np.abs(num).max()))
    if not first_order:
        assert np.allclose(J[:, 6], 0.0)  # a zero-weight joint does not move a zero-order map


def test_same_posture_twice_reuses_the_code(rng):
    cmap = _random_map(rng)
    mu = rng.uniform(-1, 1, 7)
    assert cmap.population_code(mu) is cmap.population_code(mu.copy())


# ---------------------------------------------------------------------------- variants
def test_sensitivity_metric_drops_the_panda_last_joint(panda):
    w = sensitivity_metric(panda, "position", count=50)
    assert w[6] == 0.0 and np.all(w[:6] > 0)
    assert w[0] > w[5]  # the base joint moves the hand more than the wrist
    wp = sensitivity_metric(panda, "pose", count=50)
    assert wp[6] > 0


def test_least_squares_fit_beats_running_averages(planar2):
    s = planar2.map_settings.model_copy(update={"epochs": 3})
    avg = train(planar2, s)
    ls = train(planar2, s, fit="lstsq", fit_postures=4000, holdout=500)
    e_avg = evaluate(avg, planar2, 1000, seed=4)["median"]
    e_ls = evaluate(ls, planar2, 1000, seed=4)["median"]
    assert e_ls < 0.8 * e_avg
    assert ls.meta["variant"]["fit"] == "lstsq"


def test_variance_chosen_on_held_out_postures(planar2):
    s = planar2.map_settings.model_copy(update={"epochs": 3})
    cmap = train(planar2, s, select_variance=[0.001, 0.004, 0.05, 0.5], holdout=500)
    scores = cmap.meta["variant"]["heldout_median"]
    assert len(scores) == 4
    best = min(scores, key=scores.get)
    assert cmap.variance == pytest.approx(float(best))
    assert cmap.variance != 0.5  # far too smooth for 200 elements


def test_error_driven_placement_adds_elements_where_error_is_large(planar2):
    s = planar2.map_settings.model_copy(update={"epochs": 3, "order": 1})
    cmap = train(planar2, s, refine=0.25, fit_postures=3000)
    assert cmap.size == s.elements
    assert cmap.meta["variant"]["placement"] == "eq2+error"
    assert cmap.meta["variant"]["refine_threshold"] > 0


def test_unknown_training_option(planar2):
    with pytest.raises(UnknownKeyError, match="did you mean 'refine'"):
        train(planar2, planar2.map_settings, refin=0.2)


def test_workspace_region_samples_and_map(planar2, rng):
    x0 = planar2.hand_position(planar2.postures["home"])
    box = (x0 - 0.3, x0 + 0.3)
    mu = sample_region(planar2, 500, rng, workspace=box)
    x = planar2.hand_position(mu)
    assert np.all((x >= box[0]) & (x <= box[1]))
    s = planar2.map_settings.model_copy(update={"epochs": 3, "order": 1, "elements": 100})
    cmap = train(planar2, s, workspace=[box[0].tolist(), box[1].tolist()])
    assert cmap.meta["region"]["workspace"][0] == pytest.approx(box[0].tolist())
    ev = evaluate(cmap, planar2, 300, seed=2)
    assert np.all((ev["exact"] >= box[0] - 1e-9) & (ev["exact"] <= box[1] + 1e-9))
    with pytest.raises(SpecError, match="workspace"):
        sample_region(planar2, 10, rng, workspace=([5.0, 5.0, -1.0], [6.0, 6.0, 1.0]))


def test_task_region_spans_start_and_targets(planar2):
    start = planar2.postures["home"]
    targets = np.array([[1.2, 0.8, 0.0], [0.4, 1.5, 0.0]])
    opts = task_region(planar2, start, targets, margin=0.05, half_width=0.4)
    lo, hi = np.array(opts["workspace"][0]), np.array(opts["workspace"][1])
    for x in [*targets, planar2.hand_position(start)]:
        assert np.all(x >= lo + 0.05 - 1e-12) and np.all(x <= hi - 0.05 + 1e-12)
    assert np.all(np.array(opts["lower"]) >= planar2.limits_lower)
    assert np.allclose(np.array(opts["upper"]) - np.array(opts["lower"]), 0.8)


def test_task_region_default_half_width_is_the_documented_one(planar2):
    """The library's default region is the one ``cortical train --region`` documents (0.3)."""
    from cortical.cli.train import HALF_WIDTH

    start = planar2.postures["home"]
    opts = task_region(planar2, start, np.array([[1.2, 0.8, 0.0]]))
    want_lo = np.maximum(planar2.limits_lower, start - HALF_WIDTH)
    assert HALF_WIDTH == 0.3 and np.allclose(opts["lower"], want_lo)


def test_batched_knn_training_does_not_lose_accuracy(planar2):
    """Mini-batches with k-nearest updates against the paper's one-posture-at-a-time rule."""
    seq = train(planar2)  # the paper's settings
    bat = train(planar2, planar2.map_settings.model_copy(update={"batch": 64, "neighbours": 24}))
    e_seq = evaluate(seq, planar2, 1000, seed=5)["median"]
    e_bat = evaluate(bat, planar2, 1000, seed=5)["median"]
    assert e_bat <= 1.25 * e_seq


# ---------------------------------------------------------------------------- files
def test_save_load_round_trip(tmp_path, planar2, planar2_map1, rng):
    cmap = CorticalMap(planar2_map1.motor, planar2_map1.sensory, planar2_map1.variance,
                       planar2_map1.jacobian, planar2_map1.meta, metric=np.array([1.0, 0.5]))
    path = cmap.save(tmp_path / "m.npz")
    back = CorticalMap.load(path, robot=planar2)
    for name in ("motor", "sensory", "jacobian", "metric"):
        assert np.array_equal(getattr(back, name), getattr(cmap, name))
    assert back.variance == cmap.variance
    mu = planar2.sample(20, rng)
    assert np.array_equal(back.forward(mu), cmap.forward(mu))
    assert not list(tmp_path.glob(".*tmp"))  # the atomic write left no temporary file


def test_map_of_another_robot(tmp_path, planar2_map, planar3):
    path = planar2_map.save(tmp_path / "m.npz")
    with pytest.raises(MapMismatchError) as err:
        CorticalMap.load(path, robot=planar3)
    assert "joints" in err.value.differences


def test_unknown_joint_in_robot_file(tmp_path):
    text = (ROBOTS / "planar2.yaml").read_text().replace("[joint1, joint2]", "[joint1, jiont2]")
    (tmp_path / "urdf").mkdir()
    (tmp_path / "urdf" / "planar2.urdf").write_text((ROBOTS / "urdf" / "planar2.urdf").read_text())
    (tmp_path / "bad.yaml").write_text(text)
    with pytest.raises(UnknownNameError, match="jiont2.*did you mean 'joint2'"):
        Robot.from_file(tmp_path / "bad.yaml")


def _rewrite(path, drop=(), replace=None):
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files if k not in drop}
    arrays.update(replace or {})
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    path.write_bytes(buf.getvalue())


@pytest.mark.parametrize("case", ["truncated", "missing_motor", "missing_meta", "motor_1d",
                                  "sensory_rows", "jacobian_shape", "variance_vector",
                                  "metric_length", "meta_not_json", "not_zip"])
def test_damaged_map_file(tmp_path, planar2_map1, case):
    path = planar2_map1.save(tmp_path / "m.npz")
    M = planar2_map1.size
    meta = dict(planar2_map1.meta)
    if case == "truncated":
        raw = path.read_bytes()
        path.write_bytes(raw[: len(raw) // 2])
    elif case == "missing_motor":
        _rewrite(path, drop=("motor",))
    elif case == "missing_meta":
        _rewrite(path, drop=("meta",))
    elif case == "motor_1d":
        _rewrite(path, replace={"motor": np.zeros(M)})
    elif case == "sensory_rows":
        _rewrite(path, replace={"sensory": np.zeros((M - 1, 2))})
    elif case == "jacobian_shape":
        _rewrite(path, replace={"jacobian": np.zeros((M, 2, 3))})
    elif case == "variance_vector":
        _rewrite(path, replace={"variance": np.ones(2)})
    elif case == "metric_length":
        meta["metric"] = [1.0, 1.0, 1.0]
        _rewrite(path, replace={"meta": np.array(json.dumps(meta))})
    elif case == "meta_not_json":
        _rewrite(path, replace={"meta": np.array("{not json")})
    elif case == "not_zip":
        path.write_bytes(b"hello")
    with pytest.raises(MapError) as err:
        CorticalMap.load(path)
    assert str(path) in str(err.value)


def test_missing_map_file(tmp_path):
    with pytest.raises(MapError, match="not found"):
        CorticalMap.load(tmp_path / "none.npz")


def test_zip_without_npy_members(tmp_path):
    path = tmp_path / "m.npz"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("readme.txt", "hi")
    with pytest.raises(MapError, match="lacks arrays"):
        CorticalMap.load(path)


def test_tiny_maps_train_or_fail_clearly(planar2):
    """Two elements with a refinement fraction that rounds to none added, and three with the
    least-squares fit (whose long solve diverged there, 1e11 mm): a map comes out; one is a
    SpecError naming the robot file's map.elements."""
    s = planar2.map_settings.model_copy(update={"elements": 2, "postures": 200, "epochs": 1})
    cmap = train(planar2, s, refine=0.2)
    assert cmap.size == 2
    s3 = s.model_copy(update={"elements": 3})
    ls = train(planar2, s3, fit="lstsq", select_variance=True, refine=0.3, metric="pose")
    err = evaluate(ls, planar2, 500, seed=1)["median"]
    assert err < 2.0  # [m]: a two-element map is coarse, not diverged (reach 2 m)
    with pytest.raises(SpecError, match=r"planar2.yaml: map.elements: expected at least 2"):
        train(planar2, s.model_copy(update={"elements": 1}))


def test_region_goal_is_collision_free_among_obstacles(panda):
    """``cortical train TASK --region`` centres the region on a solution of each target; with
    obstacles, a collision-free one: here the solution from the start has its elbow in a box,
    and the region's goal is another one, clear, on the target (exact FK)."""
    import pinocchio as pin

    from cortical.cli.train import _region_goal
    from cortical.inverse import refine
    from cortical.scene import Scene, parse_obstacles
    from cortical.task import TargetSpec

    start = panda.posture("ready")
    M = panda.hand_pose(np.array([0.6, 0.4, 0.1, -1.9, 0.0, 2.2, 0.8]))
    target = TargetSpec(M.translation.copy(), None)
    first, info = refine(panda, start, target, panda.limits_lower, panda.limits_upper)
    assert info["converged"]
    data = panda.model.createData()
    pin.forwardKinematics(panda.model, data, panda.configuration(first))
    elbow = data.oMi[panda.model.getJointId("panda_joint4")].translation
    assert np.linalg.norm(elbow - target.position) > 0.2
    scene = Scene(parse_obstacles([{"type": "box", "size": [0.12, 0.12, 0.12],
                                    "position": elbow.tolist()}]))
    geom = panda.collision_geometry
    assert geom.collides(first, scene)
    goal, got = _region_goal(panda, start, target, scene)
    assert got["converged"] and not got.get("colliding")
    assert geom.collides(goal, scene) == []
    assert np.linalg.norm(panda.hand_position(goal) - target.position) < 1e-4
    same, _ = _region_goal(panda, start, target, None)  # no obstacles: the first solution
    np.testing.assert_allclose(same, first)
