"""Property-based tests (hypothesis).

Loaders: random mutations of valid robot files, task files, URDFs and map files (keys deleted,
renamed or added, values replaced by random types, strings, NaN, lists of the wrong length,
the text itself corrupted) either load or raise the toolkit's own errors
(:class:`cortical.errors.CorticalError`), always with a one-line message; never anything else.

Fields: on random small maps and postures, the gradient of every sampled field
(:func:`cortical.fields.sampled_gradient`, eq. 7 first form) matches central finite differences
of eps(mu) = sum_i e_i U_i(mu); so does the first-order map's forward Jacobian.

Examples are derandomized (the same ones every run, no example database written), 50 per
property. To explore further, set ``CORTICAL_PROPERTY_EXAMPLES=2000``: random examples, that
many per property.
"""

from __future__ import annotations

import copy
import dataclasses
import io
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numerics import central_difference

from cortical.errors import CorticalError
from cortical.fields import (
    Context,
    JointLimitField,
    ParallelismField,
    RepulsionField,
    TargetField,
    sampled_gradient,
)
from cortical.map import CorticalMap
from cortical.robot import Robot
from cortical.task import load_task

ROOT = Path(__file__).resolve().parents[1]
_EXPLORE = int(os.environ.get("CORTICAL_PROPERTY_EXAMPLES", "0") or 0)
FAST = settings(max_examples=_EXPLORE or 50, deadline=None, derandomize=not _EXPLORE,
                database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


# ---------------------------------------------------------------------------- mutations
SPECIAL = st.sampled_from([
    "home", "hand", "joint1", "joint2", "nan", ".nan", "-.inf", "", "~", "yes", "0x10",
    "example-robot-data:nothing.urdf", "../robots/planar3.yaml", "urdf/planar2.urdf",
    "position:link1", "orientation", "geometric", "exact", "paper", "box", "mesh", "a\x00b",
])
SCALARS = (st.none() | st.booleans() | st.integers(-10**9, 10**9)
           | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=10) | SPECIAL)
VALUES = st.recursive(
    SCALARS,
    lambda kids: st.lists(kids, max_size=4) | st.dictionaries(
        st.text(max_size=8) | SPECIAL, kids, max_size=3),
    max_leaves=8,
) | st.lists(st.floats(-5, 5), max_size=8)  # numeric vectors of any length
NASTY = st.text(alphabet=st.sampled_from(list(":{}[]-#&*!|>'\"%@`,?\t\n \x00\x07\ufeff\u2028ab1.")),
                min_size=1, max_size=6)


def paths(obj, prefix=()):
    """Every key path into nested dicts and lists."""
    out = []
    if isinstance(obj, dict):
        for k, v in obj.items():
            out.append(prefix + (k,))
            out += paths(v, prefix + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out.append(prefix + (i,))
            out += paths(v, prefix + (i,))
    return out


def containers(obj, prefix=()):
    """Paths of the mappings (the top one included)."""
    out = [prefix] if isinstance(obj, dict) else []
    if isinstance(obj, dict):
        for k, v in obj.items():
            out += containers(v, prefix + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out += containers(v, prefix + (i,))
    return out


def get(obj, path):
    for p in path:
        obj = obj[p]
    return obj


@st.composite
def mutated_text(draw, base: dict) -> str:
    """YAML text of ``base`` after 1-3 random mutations (data or text level)."""
    data = copy.deepcopy(base)
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["delete", "replace", "replace", "add", "rename",
                                     "shorten"]))
        ps = paths(data)
        if kind == "add" or not ps:
            where = get(data, draw(st.sampled_from(containers(data))))
            where[draw(st.text(max_size=10) | SPECIAL)] = draw(VALUES)
            continue
        path = draw(st.sampled_from(ps))
        parent, last = get(data, path[:-1]), path[-1]
        if kind == "delete":
            del parent[last]
        elif kind == "replace":
            parent[last] = draw(VALUES)
        elif kind == "rename" and isinstance(parent, dict):
            new = draw(st.text(min_size=1, max_size=3))
            parent[str(last)[:-1] + new] = parent.pop(last)
        elif kind == "shorten" and isinstance(parent[last], list) and parent[last]:
            parent[last] = parent[last][: draw(st.integers(0, len(parent[last]) - 1))]
        else:
            parent[last] = draw(VALUES)
    text = yaml.safe_dump(data, sort_keys=False, allow_unicode=True)
    if draw(st.integers(0, 3)) == 0:  # corrupt the text itself
        at = draw(st.integers(0, len(text)))
        if draw(st.booleans()):
            text = text[:at] + draw(NASTY) + text[at:]
        else:
            text = text[:at]
    return text


def check_error(exc: BaseException) -> None:
    """The only acceptable failure: a CorticalError with a one-line message."""
    if not isinstance(exc, CorticalError):
        raise AssertionError(f"{type(exc).__name__} escaped the loader: {exc}") from exc
    text = str(exc)
    assert text and "\n" not in text and "\r" not in text, repr(text)
    for p in getattr(exc, "problems", None) or []:
        assert isinstance(p, CorticalError) and "\n" not in str(p)


@pytest.fixture(scope="module")
def scratch():
    folder = Path(tempfile.mkdtemp(prefix="cortical-props-"))
    shutil.copytree(ROOT / "robots", folder / "robots")
    (folder / "tasks").mkdir()
    (folder / "maps").mkdir()
    yield folder
    shutil.rmtree(folder, ignore_errors=True)


def _robot_bases():
    p2 = yaml.safe_load((ROOT / "robots/planar2.yaml").read_text())
    p3 = yaml.safe_load((ROOT / "robots/planar3.yaml").read_text())
    around = {**p3, "range": {"around": "home", "half_width": [0.3, 0.2, 0.4]},
              "sensors": ["position", "position:link2"], "locked": {}}
    panda = yaml.safe_load((ROOT / "robots/panda.yaml").read_text())
    return [p2, p3, around, panda]


ROBOT_BASES = _robot_bases()


@FAST
@given(data=st.data())
def test_robot_loader_raises_only_its_own_errors(scratch, data):
    base = data.draw(st.sampled_from(ROBOT_BASES))
    path = scratch / "robots" / "mutant.yaml"
    path.write_text(data.draw(mutated_text(base)), encoding="utf-8")
    try:
        robot = Robot.from_file(path)
        robot.observe(robot.sample(3, np.random.default_rng(0)))
    except Exception as exc:  # noqa: BLE001 - the property under test
        check_error(exc)


TASK_BASES = [
    {"robot": "../robots/planar2.yaml", "map": "../maps/planar2.npz", "start": "home",
     "target": {"position": [0.2, 1.6, 0.0]}, "duration": 2.0, "dt": 0.01},
    {"robot": "../robots/planar3.yaml", "map": "../maps/planar3.npz", "start": [0.0, 1.0, 1.0],
     "waypoints": [{"position": [0.2, 2.0, 0.0]},
                   {"position": [1.0, 1.0, 0.0], "orientation": {"rpy": [0.0, 0.0, 0.5]}}],
     "duration": 1.0, "hold": 0.5, "dt": 0.02, "gain": 5.0, "hand": "map", "gradient": "paper",
     "fields": {"target": {"weight": 1.0, "orientation_weight": 0.1},
                "parallelism": {"weight": 0.5}, "joint_limits": {"weight": 1, "margin": 0.2},
                "repulsion": {"posture": "home", "weight": 0.3, "width": 0.2},
                "obstacles": {"weight": 1.0, "margin": 0.1, "evaluate": "map", "lazy": True,
                              "order": 1, "variance": "auto"}},
     "obstacles": [{"type": "box", "size": [0.2, 0.2, 0.2], "position": [1.0, 1.0, 0.0]},
                   {"type": "sphere", "radius": 0.1, "position": [0.5, 1.5, 0.0],
                    "rpy": [0, 0, 1]},
                   {"type": "capsule", "radius": 0.05, "length": 0.3,
                    "quaternion": [0, 0, 0, 1]}],
     "seed": 3},
]


@FAST
@given(data=st.data())
def test_task_loader_raises_only_its_own_errors(scratch, data):
    from cortical.assemble import build_fields, settings_from_task
    from cortical.planner import Planner

    base = data.draw(st.sampled_from(TASK_BASES))
    path = scratch / "tasks" / "mutant.yaml"
    path.write_text(data.draw(mutated_text(base)), encoding="utf-8")
    try:
        task = load_task(path)
        # what plan_task does with the task before planning: robot, start, fields, settings
        robot = Robot.from_file(task.robot_file)
        start = robot.posture(task.start if isinstance(task.start, str) else list(task.start),
                              key="start")
        robot.check_limits(start, key="start", file=task.file)
        fields = [f for f in build_fields(robot, None, task) if f.name != "obstacles"]
        Planner(robot, None, fields, dataclasses.replace(settings_from_task(task), hand="exact"))
    except Exception as exc:  # noqa: BLE001
        check_error(exc)


URDF = (ROOT / "robots/urdf/planar2.urdf").read_text()
URDF_EDITS = st.sampled_from([
    ('type="revolute"', 'type="spherical"'), ('type="revolute"', 'type="bogus"'),
    ('lower="-3.14159"', 'lower="abc"'), ('upper="3.14159"', 'upper="nan"'),
    ('<parent link="link1"/>', '<parent link="nolink"/>'), ('name="link2"', 'name="link1"'),
    ('<axis xyz="0 0 1"/>', '<axis xyz="0 0"/>'), ('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>'),
    ('xyz="1.0 0 0"', 'xyz="1.0 0"'), ("</robot>", ""), ('<robot name="planar2">', "<robot>"),
    ('<box size="1.0 0.08 0.08"/>', '<mesh filename="nothere.stl"/>'),
    ('<box size="1.0 0.08 0.08"/>', '<mesh/>'), ('<mass value="1"/>', '<mass value="-1"/>'),
    ('name="hand"', 'name="base"'),
])


@FAST
@given(data=st.data())
def test_urdf_mutations_raise_robot_errors(scratch, data):
    text = URDF
    for _ in range(data.draw(st.integers(1, 2))):
        if data.draw(st.booleans()):
            old, new = data.draw(URDF_EDITS)
            text = text.replace(old, new, 1)
        else:
            at = data.draw(st.integers(0, len(text)))
            text = text[:at] + data.draw(NASTY) + text[at + data.draw(st.integers(0, 20)):]
    urdf = scratch / "mutant.urdf"
    urdf.write_text(text, encoding="utf-8")
    try:
        robot = Robot(urdf, ["joint1", "joint2"], "hand",
                      joint_range={"joint1": (-0.5, 2.0), "joint2": (0.2, 2.6)})
        robot.hand_position(np.array([0.1, 0.2]))
    except Exception as exc:  # noqa: BLE001
        check_error(exc)


@pytest.fixture(scope="module")
def map_bytes(planar2):
    from cortical.training import train

    cmap = train(planar2, planar2.map_settings.model_copy(
        update={"elements": 20, "postures": 100, "epochs": 1}))
    buf = io.BytesIO()
    path = Path(tempfile.mkdtemp(prefix="cortical-map-")) / "m.npz"
    cmap.save(path)
    buf.write(path.read_bytes())
    shutil.rmtree(path.parent)
    return buf.getvalue()


@FAST
@given(data=st.data())
def test_damaged_map_files_raise_map_errors(scratch, map_bytes, planar2, data):
    raw = bytearray(map_bytes)
    kind = data.draw(st.sampled_from(["truncate", "flip", "splice"]))
    at = data.draw(st.integers(0, len(raw) - 1))
    if kind == "truncate":
        raw = raw[:at]
    elif kind == "flip":
        for k in range(data.draw(st.integers(1, 8))):
            raw[(at + k) % len(raw)] ^= data.draw(st.integers(1, 255))
    else:
        raw[at:at] = data.draw(st.binary(min_size=1, max_size=16))
    path = scratch / "maps" / "mutant.npz"
    path.write_bytes(bytes(raw))
    try:
        cmap = CorticalMap.load(path, robot=planar2)
        cmap.forward(np.array([0.1, 1.0]))
    except Exception as exc:  # noqa: BLE001
        check_error(exc)


@pytest.fixture(scope="module")
def trajectory_bytes():
    from cortical.trajectory import Trajectory

    rng = np.random.default_rng(0)
    traj = Trajectory(np.linspace(0, 1, 6), rng.normal(size=(6, 2)), ("joint1", "joint2"),
                      rng.normal(size=(6, 3)), rng.normal(size=(6, 3)), rng.normal(size=6),
                      {"seed": 1, "status": "reached"})
    folder = Path(tempfile.mkdtemp(prefix="cortical-traj-"))
    out = {s: traj.save(folder / f"t{s}").read_bytes() for s in (".npz", ".csv", ".json")}
    shutil.rmtree(folder)
    return out


@settings(FAST)
@given(data=st.data())
def test_damaged_trajectory_files_raise_trajectory_errors(scratch, trajectory_bytes, data):
    from cortical.trajectory import Trajectory

    suffix = data.draw(st.sampled_from(sorted(trajectory_bytes)))
    raw = bytearray(trajectory_bytes[suffix])
    at = data.draw(st.integers(0, len(raw) - 1))
    kind = data.draw(st.sampled_from(["truncate", "flip", "splice"]))
    if kind == "truncate":
        raw = raw[:at]
    elif kind == "flip":
        for k in range(data.draw(st.integers(1, 4))):
            raw[(at + k) % len(raw)] ^= data.draw(st.integers(1, 255))
    else:
        raw[at:at] = data.draw(st.binary(min_size=1, max_size=8)
                               | st.sampled_from([b",", b"\n", b"nan", b"[", b"]", b'"', b"{}"]))
    path = scratch / f"mutant{suffix}"
    path.write_bytes(bytes(raw))
    try:
        Trajectory.load(path)
    except Exception as exc:  # noqa: BLE001
        check_error(exc)


# ---------------------------------------------------------------------------- fields
@st.composite
def small_maps(draw, first_order: bool = False):
    M = draw(st.integers(5, 40))
    N = draw(st.integers(2, 4))
    S = draw(st.sampled_from([3, 12]))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    variance = draw(st.floats(0.05, 0.5))
    motor = rng.uniform(-1, 1, (M, N))
    sensory = rng.normal(size=(M, S))
    jac = rng.normal(size=(M, S, N)) if first_order else None
    cmap = CorticalMap(motor, sensory, variance, jac, {})
    mu = rng.uniform(-1, 1, N)
    return cmap, mu, rng


def _fields(cmap, mu, rng):
    N = cmap.motor.shape[1]
    S = cmap.sensory.shape[1]
    ctx = Context(t=0.0, mu=mu, virtual_target=rng.normal(size=3), start=rng.uniform(-1, 1, N),
                  hand="map")
    if S == 12:
        ctx.target_rotation = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        ctx.start_rotation = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    return ctx, [
        TargetField(1.0, orientation_weight=0.3 if S == 12 else 0.0),
        ParallelismField(1.0),
        JointLimitField(-np.ones(N) * 0.9, np.ones(N) * 0.9, margin=0.5),
        RepulsionField(rng.uniform(-1, 1, N), width=0.4),
    ]


@FAST
@given(case=small_maps())
def test_sampled_field_gradients_match_finite_differences(case):
    cmap, mu, rng = case
    ctx, fields = _fields(cmap, mu, rng)
    index = np.arange(cmap.size)
    for field in fields:
        e = field.samples(cmap, index, ctx)
        assert e.shape == (cmap.size,)

        def eps(m, e=e):
            return float(e @ cmap.population_code(m).weights[0])

        code = cmap.population_code(mu)
        value, grad = sampled_gradient(e[code.index[0]], cmap, mu, code, form="exact")
        assert value == pytest.approx(eps(mu), rel=1e-12, abs=1e-12)
        scale = max(1.0, float(np.abs(e).max()) / cmap.variance)
        np.testing.assert_allclose(grad, central_difference(eps, mu), rtol=1e-5, atol=1e-6 * scale,
                                   err_msg=type(field).__name__)


@FAST
@given(case=small_maps(first_order=True))
def test_first_order_map_gradients_match_finite_differences(case):
    cmap, mu, rng = case
    ctx, fields = _fields(cmap, mu, rng)
    beta, J = cmap.forward_jacobian(mu)
    np.testing.assert_allclose(beta, cmap.forward(mu), rtol=1e-12, atol=1e-12)
    J_fd = np.stack([central_difference(lambda m, s=s: float(cmap.forward(m)[s]), mu)
                     for s in range(beta.size)])
    np.testing.assert_allclose(J, J_fd, rtol=1e-5, atol=1e-5)
    for field in fields[:2]:  # target and parallelism: their first-order forms
        code = cmap.population_code(mu)

        def eps(m, field=field):
            c = cmap.population_code(m)
            return field.map_value_and_gradient(cmap, m, c, ctx)[0]

        value, grad = field.map_value_and_gradient(cmap, mu, code, ctx)
        np.testing.assert_allclose(grad, central_difference(eps, mu), rtol=1e-5, atol=1e-5,
                                   err_msg=type(field).__name__)


@FAST
@given(case=small_maps(), k=st.integers(2, 6))
def test_k_nearest_gradients_match_finite_differences(case, k):
    """With the k-nearest activation the field is only piecewise smooth; away from a change
    of the neighbour set, its gradient still matches finite differences."""
    cmap, mu, rng = case
    knn = CorticalMap(cmap.motor, cmap.sensory, cmap.variance, None, {}, neighbours=k)
    if knn.neighbours is None:
        return
    d = np.sort(np.linalg.norm(knn.motor - mu, axis=1))
    if d[k] - d[k - 1] < 1e-3:  # at a switch of the neighbour set
        return
    ctx, fields = _fields(knn, mu, rng)
    for field in fields:
        def eps(m, field=field):
            c = knn.population_code(m)
            return float(field.samples(knn, c.index[0], ctx) @ c.weights[0])

        code = knn.population_code(mu)
        _, grad = sampled_gradient(field.samples(knn, code.index[0], ctx), knn, mu, code)
        np.testing.assert_allclose(grad, central_difference(eps, mu, h=1e-7), rtol=1e-4, atol=1e-5,
                                   err_msg=type(field).__name__)
