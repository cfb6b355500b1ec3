"""The MotionBenchMaker (MBM) problems for the Panda: the toolkit against OMPL RRTConnect.

The problems (``/work/shared/benchmarks/mbm/panda/problems.tar.bz2``, 7 families of 100: a
MoveIt PlanningScene and a MotionPlanRequest each, see that folder's README) are unpacked once
into the cache folder (``--cache``, default ``out/mbm``). Each problem becomes a task file
(``<cache>/tasks/<family>_NNNN.yaml``: ``scene:`` and ``request:`` keys, read by
:mod:`cortical.moveit`) on ``robots/panda_mbm.yaml`` (the fingers locked open at 0.065 m, as
in every MBM start and goal) and its own map (``<cache>/panda_mbm.npz``, trained on first use
with the Panda's map settings: the Panda map's fingerprint holds the finger values, and its
sphere cover and self clearances are those of fingers at 0.02 m).

Each problem is planned

* by the toolkit, ``cortical.planner.plan_task`` on the task (the request's joint goal; with
  ``--pose`` the goal posture's hand pose as a pose target instead, ``target:`` in the task);
  planning time = wall time of ``plan_task`` from the loaded task to the timed trajectory, in a
  warm process: one plan of the first problem runs before, untimed in the statistics, and is
  reported apart ("first plan");
* by OMPL RRTConnect (``ompl_peer.plan_rrtconnect_joints``) to the joint goal, with the same
  time cap (``--time-cap``, wall: OMPL's solve gets what is left of it after its set-up, its
  simplification at most what is left then); its time is the checker's set-up + OMPL's set-up
  + solve + simplification + interpolation. Its rows (``--planners``, :data:`OMPL_ROWS`):
  ``ompl``: the toolkit's collision core as the state checker (``cortical.collide.Checker``
  at clearance 0: spheres, python-fcl where they cannot clear) and a motion validator on
  ``core.motion`` (dense postures <= 0.01 rad apart, coarse to fine); ``ompl-discrete``: the
  same state checker under OMPL's discrete motion validator (0.01 rad, Euclidean);
  ``ompl-fcl``: python-fcl on every state under OMPL's discrete validator (the previous
  peer). A warm-up plan of the first problem runs untimed for each, as for the toolkit.

Clocks: ``seconds`` is wall time (``time.perf_counter``), the clock of the cap;
``cpu_seconds`` the CPU time of the process (``time.process_time``); the validity-check cost
(``check_us``) is CPU time per posture of each state checker on 100 random postures within the
joint limits in each problem's scene. The results file (``--out``, default
``benchmarks/results/mbm.json``) records the seed, the commit, the machine and each column's
clock and budget; ``python benchmarks/tables.py benchmarks/results/mbm.json`` renders its
table (:func:`tables.mbm`).

Both are scored the same way: the toolkit's dense check (``cortical.check.check_trajectory``
at <= 1 cm link and <= 0.01 rad joint steps, obstacles and self-collision), an independent
python-fcl check on the URDF's exact collision meshes (:class:`MeshCheck`, postures every
<= 0.01 rad of the largest joint), the goal reached (joint goal: every joint within
``JOINT_TOLERANCE``; pose goal: the hand within ``POSITION_TOLERANCE`` and
``ORIENTATION_TOLERANCE``), every posture within the joint limits, and the plan's wall time
within the cap (for every row: a plan that ends past the cap is a failure). Problems whose
start or goal already collides in the toolkit's collision model, or lies outside the URDF's
joint limits (``load_task`` refuses it: a LimitError), are counted apart ("invalid in our
model") and left out of the solved counts; ``--validity`` only counts them, for every problem,
without planning.

    python benchmarks/bench_mbm.py --pose --limit 2            # 2 problems per family
    python benchmarks/bench_mbm.py --families box cage --limit 10 --time-cap 10
    python benchmarks/bench_mbm.py --validity                  # invalid problems, all 700
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import shutil  # noqa: E402
import sys  # noqa: E402
import tarfile  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import traceback  # noqa: E402
from pathlib import Path  # noqa: E402

import fcl  # noqa: E402
import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import tables  # noqa: E402
from fallback_counts import (  # noqa: E402
    count_fallbacks,
    fallbacks_of,
    route_sources_of,
)
from ompl_peer import (  # noqa: E402
    StateChecker,  # noqa: E402
    path_trajectory,
    plan_rrtconnect_joints,
)

from cortical.bench import json_ready, provenance  # noqa: E402
from cortical.check import align_postures, check_trajectory  # noqa: E402
from cortical.errors import LimitError  # noqa: E402
from cortical.files import atomic_output  # noqa: E402
from cortical.map import CorticalMap  # noqa: E402
from cortical.robot import Robot  # noqa: E402
from cortical.scene import Scene, load_mesh, trimesh_to_fcl  # noqa: E402
from cortical.task import load_task  # noqa: E402
from cortical.warm import WarmPlanner  # noqa: E402

ARCHIVE = Path("/work/shared/benchmarks/mbm/panda/problems.tar.bz2")
ROBOT_FILE = ROOT / "robots" / "panda_mbm.yaml"
FAMILIES = ("bookshelf_small", "bookshelf_tall", "bookshelf_thin", "box", "cage", "table_pick",
            "table_under_pick")
JOINT_TOLERANCE = 0.01  # [rad] largest joint error of a reached joint goal
POSITION_TOLERANCE = 0.01  # [m] hand error of a reached pose goal
ORIENTATION_TOLERANCE = 0.05  # [rad] hand rotation error of a reached pose goal
CHECK_STEP = 0.01  # [rad] largest joint step between two postures of the mesh check
OMPL_ROWS = {"ompl": ("core", "core"), "ompl-discrete": ("core", "discrete"),
             "ompl-fcl": ("fcl", "discrete")}  # row: (state checker, motion validation)
PLANNERS = ("toolkit", *OMPL_ROWS)
CHECK_POSTURES = 100  # random postures per problem of the validity-check cost

TASK_TEMPLATE = """\
# MotionBenchMaker {family} problem {index} (benchmarks/bench_mbm.py)
robot: {robot}
map: {map}
scene: {scene}
request: {request}
duration: 3.0
dt: 0.01
"""


# ---------------------------------------------------------------------------- files
def unpack(archive: Path, cache: Path) -> Path:
    """The unpacked ``problems`` folder in ``cache``, unpacked from ``archive`` once (into a
    temporary folder first, then renamed: never half there)."""
    target = cache / "problems"
    if target.is_dir():
        return target
    cache.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=cache, prefix="unpack-"))
    try:
        with tarfile.open(archive) as tar:
            tar.extractall(tmp, filter="data")
        found = next(tmp.rglob("*_panda")).parent
        found.rename(target)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return target


def ensure_map(map_file: Path, robot_file: Path) -> None:
    """Train the MBM Panda's map (the robot file's map settings) unless it exists."""
    if map_file.is_file():
        return
    from cortical.cli.main import main as cortical

    print(f"training {map_file} (robot file {robot_file.name}) ...", flush=True)
    if cortical(["train", str(robot_file), "-o", str(map_file), "--quiet"]) != 0:
        raise SystemExit("training the MBM map failed")


def task_file(problems: Path, cache: Path, family: str, index: int, map_file: Path,
              robot_file: Path, pose: tuple[np.ndarray, np.ndarray] | None) -> Path:
    """The task file of one problem (written under ``cache/tasks``); with ``pose`` (position
    (3,) [m], quaternion (4,) [x, y, z, w]) a ``target:`` that overrides the request's goal."""
    folder = problems / f"{family}_panda"
    text = TASK_TEMPLATE.format(family=family, index=index, robot=robot_file, map=map_file,
                                scene=folder / f"scene{index:04d}.yaml",
                                request=folder / f"request{index:04d}.yaml")
    suffix = ""
    if pose is not None:
        p, q = pose
        text += ("target:   # the goal posture's hand pose\n"
                 f"  position: [{', '.join(f'{v:.9f}' for v in p)}]\n"
                 f"  orientation: {{quaternion: [{', '.join(f'{v:.9f}' for v in q)}]}}\n")
        suffix = "_pose"
    out = cache / "tasks" / f"{family}_{index:04d}{suffix}.yaml"
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_output(out, "w") as f:
        f.write(text)
    return out


def problem_indices(problems: Path, family: str, limit: int | None) -> list[int]:
    files = sorted((problems / f"{family}_panda").glob("request*.yaml"))
    indices = [int(f.stem[len("request"):]) for f in files]
    return indices[:limit] if limit else indices


# ---------------------------------------------------------------------------- mesh check
class MeshCheck:
    """An independent collision check on the URDF's exact collision geometry: python-fcl
    triangle BVHs of the collision meshes (primitives as themselves), placed by Pinocchio's
    forward kinematics of the full model (locked joints at their values), against the scene's
    python-fcl objects and, for self-collision, the link pairs the toolkit checks."""

    def __init__(self, robot: Robot, scene: Scene, self_pairs: set[frozenset]):
        self.robot = robot
        self.model = robot.full_model
        self.data = self.model.createData()
        self.geom = pin.buildGeomFromUrdf(self.model, str(robot.urdf_path), pin.COLLISION,
                                          package_dirs=[str(p) for p in robot.package_dirs])
        self.gdata = pin.GeometryData(self.geom)
        self.objects, self.links = [], []
        for g in self.geom.geometryObjects:
            self.objects.append(fcl.CollisionObject(self._shape(g), fcl.Transform()))
            self.links.append(self.model.frames[g.parentFrame].name)
        self.scene = scene
        G = len(self.objects)
        self.pairs = [(a, b) for a in range(G) for b in range(a + 1, G)
                      if frozenset((self.links[a], self.links[b])) in self_pairs]
        self.base = {i for i, link in enumerate(self.links) if link == robot.full_model.frames[
            1].name}  # the fixed base: left out against the scene (a robot on its table)

    @staticmethod
    def _shape(g):
        if g.meshPath and Path(g.meshPath).is_file():
            return trimesh_to_fcl(load_mesh(Path(g.meshPath), np.asarray(g.meshScale)), False)
        shape = g.geometry
        kind = type(shape).__name__
        if kind == "Box":
            return fcl.Box(*(2 * np.asarray(shape.halfSide)))
        if kind == "Sphere":
            return fcl.Sphere(float(shape.radius))
        if kind == "Cylinder":
            return fcl.Cylinder(float(shape.radius), 2 * float(shape.halfLength))
        if kind == "Capsule":
            return fcl.Capsule(float(shape.radius), 2 * float(shape.halfLength))
        raise ValueError(f"collision geometry {g.name}: {kind} is not handled")

    def collides(self, mu: np.ndarray) -> list[tuple[str, str]]:
        """Colliding (link, other) pairs at motor posture ``mu`` (N,) [rad]."""
        q = self.robot.full_configuration(np.asarray(mu, float))
        pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata, q)
        for obj, M in zip(self.objects, self.gdata.oMg, strict=True):
            obj.setTransform(fcl.Transform(np.asarray(M.rotation), np.asarray(M.translation)))
        out = []
        req = fcl.CollisionRequest()
        for i, obj in enumerate(self.objects):
            if i in self.base:
                continue
            for o, other in enumerate(self.scene.objects):
                if fcl.collide(obj, other, req, fcl.CollisionResult()):
                    out.append((self.links[i], self.scene.label(o)))
        for a, b in self.pairs:
            if fcl.collide(self.objects[a], self.objects[b], req, fcl.CollisionResult()):
                out.append((self.links[a], self.links[b]))
        return out

    def path(self, postures: np.ndarray) -> tuple[bool, dict | None]:
        """(clear, first contact {index, pairs}) along postures (K, N) resampled every <=
        ``CHECK_STEP`` of the largest joint (on the polyline through them)."""
        dense = resample(np.atleast_2d(postures), CHECK_STEP)
        for k, mu in enumerate(dense):
            hits = self.collides(mu)
            if hits:
                return False, {"sample": k, "of": len(dense), "pairs": hits[:3]}
        return True, None


def resample(postures: np.ndarray, step: float) -> np.ndarray:
    """Postures along the polyline through ``postures`` (K, N), at most ``step`` apart in the
    largest joint (max-norm arc length), ends included."""
    if len(postures) < 2:
        return postures
    s = np.r_[0.0, np.cumsum(np.max(np.abs(np.diff(postures, axis=0)), axis=1))]
    n = max(int(math.ceil(s[-1] / step)), 1)
    u = np.linspace(0.0, s[-1], n + 1)
    return np.stack([np.interp(u, s, postures[:, j]) for j in range(postures.shape[1])], 1)


# ---------------------------------------------------------------------------- scoring
def score(robot: Robot, geometry, scene: Scene, mesh: MeshCheck, postures: np.ndarray | None,
          trajectory, goal: np.ndarray, pose: tuple | None) -> dict:
    """The success rule on one path (toolkit or OMPL): dense check, mesh check, goal, limits.

    ``goal``: the joint goal (N,) [rad]; ``pose``: (position (3,), rotation (3, 3)) when the
    goal is a pose, else None (the joint goal is scored)."""
    if postures is None:
        return {"success": False, "clear": None, "mesh_clear": None, "reached": False,
                "within_limits": None, "joint_error": None, "position_error": None,
                "orientation_error": None, "collision": None, "mesh_collision": None}
    report = check_trajectory(geometry, scene, trajectory, max_link_step=0.01,
                              max_joint_step=0.01)
    mesh_clear, mesh_hit = mesh.path(postures)
    end = postures[-1]
    M = robot.hand_pose(end)
    joint_error = float(np.max(np.abs(end - goal)))
    position_error = orientation_error = None
    if pose is not None:
        position_error = float(np.linalg.norm(M.translation - pose[0]))
        orientation_error = float(np.linalg.norm(pin.log3(M.rotation.T @ pose[1])))
        reached = position_error <= POSITION_TOLERANCE and \
            orientation_error <= ORIENTATION_TOLERANCE
    else:
        reached = joint_error <= JOINT_TOLERANCE
    within = bool(np.all(postures >= robot.limits_lower - 1e-9)
                  and np.all(postures <= robot.limits_upper + 1e-9))
    hits = sorted(report.collisions + report.self_collisions)
    return {"success": bool(report.ok and mesh_clear and reached and within),
            "clear": bool(report.ok), "mesh_clear": mesh_clear, "reached": bool(reached),
            "within_limits": within, "joint_error": joint_error,
            "position_error": position_error, "orientation_error": orientation_error,
            "collision": [float(hits[0][0]), hits[0][1], hits[0][2]] if hits else None,
            "mesh_collision": mesh_hit}


# ---------------------------------------------------------------------------- one problem
class Bench:
    """Robot, map and geometry loaded once; one problem at a time."""

    def __init__(self, args):
        self.args = args
        self.cache = Path(args.cache)
        self.problems = unpack(Path(args.archive), self.cache)
        self.map_file = Path(args.map) if args.map else self.cache / "panda_mbm.npz"
        ensure_map(self.map_file, Path(args.robot))
        self.robot = Robot.from_file(args.robot)
        from cortical.geometry import geometry_cache_file

        self.robot.geometry_cache = geometry_cache_file(self.map_file)
        self.cmap = CorticalMap.load(self.map_file, robot=self.robot)
        self.warm = WarmPlanner(self.robot, self.cmap)  # the map's search graph kept
        self.geometry = self.robot.collision_geometry
        from cortical.clearance import cover_for_map

        self.cover = cover_for_map(self.geometry, self.cmap)  # the map's, as the toolkit's
        g = self.geometry
        self.self_pairs = {frozenset((g.links[a], g.links[b])) for a, b in g.self_pairs}

    def task(self, family: str, index: int):
        """(task, joint goal (N,), pose (position, rotation) or None) of one problem."""
        path = task_file(self.problems, self.cache, family, index, self.map_file,
                         Path(self.args.robot), None)
        task = load_task(path, robot=self.robot)
        goal = task.targets[-1].joints
        pose = None
        if self.args.pose:
            M = self.robot.hand_pose(goal)
            quat = pin.Quaternion(M.rotation).coeffs()  # x, y, z, w
            path = task_file(self.problems, self.cache, family, index, self.map_file,
                             Path(self.args.robot), (np.array(M.translation), np.array(quat)))
            task = load_task(path, robot=self.robot)
            pose = (np.array(M.translation), np.array(M.rotation))
        return task.replace(time_budget=self.args.time_cap), goal, pose

    def toolkit(self, task, scene, mesh, goal, pose) -> dict:
        t0, c0 = time.perf_counter(), time.process_time()
        result = self.warm.plan(task)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        traj = result.trajectory
        postures = align_postures(traj, self.robot.joint_names)
        row = score(self.robot, self.geometry, scene, mesh, postures, traj, goal, pose)
        over = wall > self.args.time_cap
        row.update(seconds=wall, cpu_seconds=cpu, status=result.status,
                   planner_reached=bool(result.reached),
                   over_cap=over, fallbacks=fallbacks_of(result),
                   route=route_sources_of(result),
                   virtual_target=result.summary.get("virtual_target"))
        row["success"] = bool(row["success"] and not over)
        return row

    def plan_ompl(self, name: str, task, scene, goal, seed):
        """One OMPL plan of row ``name`` (:data:`OMPL_ROWS`) under the time cap."""
        checker, motion = OMPL_ROWS[name]
        return plan_rrtconnect_joints(self.robot, self.geometry, scene,
                                      np.asarray(task.start, float), goal,
                                      time_limit=self.args.time_cap, joint_step=0.01,
                                      seed=seed, checker=checker, motion=motion,
                                      cover=self.cover)

    def ompl(self, name: str, task, scene, mesh, goal, seed) -> dict:
        r = self.plan_ompl(name, task, scene, goal, seed)
        traj = None if r.postures is None else path_trajectory(r.postures,
                                                               self.robot.joint_names)
        row = score(self.robot, self.geometry, scene, mesh, r.postures, traj, goal, None)
        over = r.total_seconds > self.args.time_cap
        row.update(seconds=r.total_seconds, cpu_seconds=r.total_cpu_seconds, status=r.status,
                   over_cap=over, validity_checks=r.validity_checks,
                   motion_checks=r.motion_checks, checker=r.checker, motion=r.motion)
        row["success"] = bool(row["success"] and not over)
        return row

    def check_cost(self, scene, seed: int) -> dict:
        """CPU microseconds per posture of each state checker (core, fcl) on
        :data:`CHECK_POSTURES` random postures within the joint limits (``default_rng(seed)``),
        the checker built first (untimed); and the fraction found free (the same for both)."""
        rng = np.random.default_rng(seed)
        mu = rng.uniform(self.robot.limits_lower, self.robot.limits_upper,
                         size=(CHECK_POSTURES, self.robot.nq))
        out = {}
        for kind in ("core", "fcl"):
            states = StateChecker(self.geometry, scene, kind, self.cover)
            c0 = time.process_time()
            free = [states.valid(q) for q in mu]
            out[f"{kind}_us"] = 1e6 * (time.process_time() - c0) / len(mu)
            out["free"] = float(np.mean(free))
        return out

    def problem(self, family: str, index: int, seed: int) -> dict:
        row: dict = {"family": family, "problem": index}
        try:
            task, goal, pose = self.task(family, index)
        except LimitError as exc:  # a start or goal outside the URDF's limits
            row.update(invalid={"limits": str(exc)}, mesh_invalid={}, obstacles=None)
            for name in PLANNERS:
                row[name] = {"success": False, "seconds": math.nan, "status": "invalid"}
            return row
        scene = Scene(task.obstacles)
        mesh = MeshCheck(self.robot, scene, self.self_pairs)
        start = np.asarray(task.start, float)
        invalid = {"start": self.geometry.collides(start, scene),
                   "goal": self.geometry.collides(goal, scene)}
        row["invalid"] = {k: [list(p) for p in v] for k, v in invalid.items() if v}
        row["mesh_invalid"] = {k: [list(p) for p in v] for k, v in
                               (("start", mesh.collides(start)), ("goal", mesh.collides(goal)))
                               if v}
        row["obstacles"] = len(task.obstacles)
        if any(n in OMPL_ROWS for n in self.args.planners):
            row["check_us"] = self.check_cost(scene, seed)
        for name in PLANNERS:
            if name not in self.args.planners:
                row[name] = {"success": False, "seconds": math.nan, "status": "not run"}
                continue
            try:
                row[name] = (self.toolkit(task, scene, mesh, goal, pose) if name == "toolkit"
                             else self.ompl(name, task, scene, mesh, goal, seed))
            except Exception as exc:  # a planner's failure is a result, not the bench's end
                if self.args.debug:
                    traceback.print_exc()
                row[name] = {"success": False, "seconds": math.nan, "status": "error",
                             "error": f"{type(exc).__name__}: {exc}"}
        return row


# ---------------------------------------------------------------------------- summary
def _pct(values, q) -> float:
    v = [x for x in values if x is not None and math.isfinite(x)]
    return float(np.percentile(v, q)) if v else math.nan


def summarize(rows: list[dict], planners=PLANNERS) -> dict:
    """Per family (and 'all'): problems, invalid in our model, per planner run solved (of the
    valid ones), median and p95 planning wall time [s] and median CPU time [s] over the valid
    problems, the median CPU time of a plan per validity check [us] (OMPL's overhead in it;
    the rows with OMPL's discrete motion validator, where every check is a state check),
    the toolkit's plans with fallbacks, the plans over the cap, the toolkit's median wall time
    over each OMPL row's (``ratio``), the median validity-check cost [us] (CPU)."""
    out = {}
    families = sorted({r["family"] for r in rows})
    for fam in [*families, "all"]:
        rs = [r for r in rows if fam in ("all", r["family"])]
        valid = [r for r in rs if not r["invalid"]]
        s = {"problems": len(rs), "invalid": len(rs) - len(valid),
             "mesh_invalid": sum(bool(r["mesh_invalid"]) for r in rs)}
        for name in planners:
            secs = [r[name]["seconds"] for r in valid]
            s[name] = {"solved": sum(bool(r[name]["success"]) for r in valid),
                       "median_seconds": _pct(secs, 50), "p95_seconds": _pct(secs, 95),
                       "median_cpu_seconds": _pct([r[name].get("cpu_seconds") for r in valid],
                                                  50),
                       "over_cap": sum(bool(r[name].get("over_cap")) for r in valid),
                       "median_cpu_us_per_check": _pct(
                           [1e6 * r[name]["cpu_seconds"] / r[name]["validity_checks"]
                            for r in valid if r[name].get("validity_checks")
                            and r[name].get("motion") == "discrete"], 50),
                       "solved_by_dense_check_only": sum(
                           bool(r[name].get("clear") and r[name].get("reached")
                                and not r[name].get("mesh_clear")) for r in valid)}
        if "toolkit" in planners:
            s["toolkit"]["fallbacks"] = sum(bool(r["toolkit"].get("fallbacks")) for r in valid)
            s["toolkit"]["fallbacks_by_kind"] = count_fallbacks([r["toolkit"] for r in valid])
            t = s["toolkit"]["median_seconds"]
            s["ratio"] = {name: t / s[name]["median_seconds"] if s[name]["median_seconds"]
                          and math.isfinite(s[name]["median_seconds"]) else math.nan
                          for name in planners if name in OMPL_ROWS}
        costs = [r["check_us"] for r in valid if r.get("check_us")]
        if costs:
            s["check_us"] = {k: _pct([c[k] for c in costs], 50) for k in ("core_us", "fcl_us")}
        out[fam] = s
    return out


def _mark(r: dict) -> str:
    if r.get("status") == "error":
        return "error"
    if r["success"]:
        return "ok"
    if r.get("clear") is None:
        return str(r.get("status"))
    if r.get("over_cap"):
        return "over cap"
    if not r["clear"]:
        return "collides"
    if not r["mesh_clear"]:
        return "mesh hit"
    if not r["reached"]:
        return "misses" if r.get("status") in (None, "reached", "exact") else str(r["status"])
    return "limits"


def validity(bench: Bench, work: list[tuple[str, int]]) -> int:
    """Print, per family, the problems whose start or goal collides in the toolkit's model and
    on the exact meshes, with the pairs that touch most often."""
    from collections import Counter

    counts: dict = {}
    for family, index in work:
        c = counts.setdefault(family, {"problems": 0, "invalid": 0, "mesh_invalid": 0,
                                       "limits": 0, "pairs": Counter()})
        c["problems"] += 1
        try:
            task, goal, _ = bench.task(family, index)
        except LimitError as exc:
            c["limits"] += 1
            c["invalid"] += 1
            c["pairs"][f"{exc.joint} out of its limits"] += 1
            continue
        scene = Scene(task.obstacles)
        mesh = MeshCheck(bench.robot, scene, bench.self_pairs)
        start = np.asarray(task.start, float)
        ours = bench.geometry.collides(start, scene) + bench.geometry.collides(goal, scene)
        c["invalid"] += bool(ours)
        c["mesh_invalid"] += bool(mesh.collides(start) + mesh.collides(goal))
        c["pairs"].update(f"{a} - {b.split(' ')[0]}" for a, b in set(ours))
    print("| family | problems | invalid in our model | of which outside the limits "
          "| collides on the exact meshes | most frequent causes |\n|---|---:|---:|---:|---:|---|")
    for family, c in counts.items():
        top = ", ".join(f"{p} ({n})" for p, n in c["pairs"].most_common(3))
        print(f"| {family} | {c['problems']} | {c['invalid']} | {c['limits']} "
              f"| {c['mesh_invalid']} | {top} |")
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--families", nargs="+", choices=FAMILIES, default=list(FAMILIES))
    p.add_argument("--limit", type=int, default=None, help="first N problems per family")
    p.add_argument("--time-cap", type=float, default=10.0,
                   help="time cap of every planner [s] (wall): a plan past it is a failure; "
                   "OMPL's solve gets what is left of it")
    p.add_argument("--seed", type=int, default=0, help="OMPL seed (plus the problem's rank)")
    p.add_argument("--pose", action="store_true",
                   help="the toolkit plans to the goal posture's hand pose (a pose target)")
    p.add_argument("--out", default=str(HERE / "results" / "mbm.json"))
    p.add_argument("--archive", default=str(ARCHIVE))
    p.add_argument("--cache", default=str(ROOT / "out" / "mbm"),
                   help="folder of the unpacked problems, the task files and the map")
    p.add_argument("--robot", default=str(ROBOT_FILE))
    p.add_argument("--map", default=None, help="map file (default: <cache>/panda_mbm.npz, "
                   "trained when missing)")
    p.add_argument("--validity", action="store_true", help="only count the problems whose "
                   "start or goal collides in our model (and on the exact meshes); no planning")
    p.add_argument("--planners", nargs="+", choices=PLANNERS, default=list(PLANNERS),
                   help="the rows to run (default: all; ompl: the collision core with its "
                   "motion validator, ompl-discrete: the core with OMPL's discrete validator, "
                   "ompl-fcl: python-fcl with OMPL's discrete validator)")
    p.add_argument("--debug", action="store_true", help="print tracebacks of planner errors")
    args = p.parse_args(argv)
    run = provenance(args.seed)  # the code checked out when the run starts

    bench = Bench(args)
    work = [(f, i) for f in args.families
            for i in problem_indices(bench.problems, f, args.limit)]
    if args.validity:
        return validity(bench, work)
    mode = "pose target" if args.pose else "joint goal"
    print(f"MBM Panda: {len(work)} problems, toolkit with the {mode}, time cap "
          f"{args.time_cap:g} s, seed {args.seed}", flush=True)
    first = None
    if work:  # the warm-up: the first problem once, reported apart
        t0 = time.perf_counter()
        try:
            task, _, _ = bench.task(*work[0])
            t0 = time.perf_counter()
            res = bench.warm.plan(task)
            first = {"family": work[0][0], "problem": work[0][1], "status": res.status,
                     "seconds": time.perf_counter() - t0}
        except Exception as exc:
            first = {"family": work[0][0], "problem": work[0][1], "status": "error",
                     "error": f"{type(exc).__name__}: {exc}",
                     "seconds": time.perf_counter() - t0}
        print(f"first plan (cold process, not in the statistics): {first['seconds']:.2f} s, "
              f"{first['status']}", flush=True)
        for name in (n for n in args.planners if n in OMPL_ROWS):  # the same warm-up
            t0 = time.perf_counter()
            try:
                task, goal, _ = bench.task(*work[0])
                r = bench.plan_ompl(name, task, Scene(task.obstacles), goal, args.seed)
                first[name] = {"status": r.status, "seconds": time.perf_counter() - t0}
            except Exception as exc:
                first[name] = {"status": "error", "error": f"{type(exc).__name__}: {exc}",
                               "seconds": time.perf_counter() - t0}
            print(f"first {name} plan (untimed): {first[name]['seconds']:.2f} s, "
                  f"{first[name]['status']}", flush=True)
    rows = []
    t_all = time.perf_counter()
    for k, (family, index) in enumerate(work):
        row = bench.problem(family, index, args.seed + k)
        rows.append(row)
        bad = " INVALID in our model" if row["invalid"] else ""
        cells = "   ".join(f"{n} {_mark(row[n]):>9s} {row[n]['seconds']:6.2f} s"
                           for n in args.planners)
        print(f"  [{k + 1:3d}/{len(work)}] {family:17s} {index:04d}  {cells}{bad}   "
              f"({time.perf_counter() - t_all:.0f} s)", flush=True)
    summary = summarize(rows, args.planners)
    cap = f"{args.time_cap:g} s cap (wall), a plan past it a failure"
    columns = {"seconds": {"clock": "wall (time.perf_counter)", "budget": cap},
               "cpu_seconds": {"clock": "CPU of the process (time.process_time)",
                               "budget": cap},
               "check_us": {"clock": "CPU of the process (time.process_time)",
                            "budget": f"{CHECK_POSTURES} random postures per problem"}}
    doc = {"benchmark": "mbm", "title": "MotionBenchMaker Panda", "mode": mode,
           **run, "columns": columns, "planners": args.planners,
           "ompl_rows": {n: {"checker": c, "motion": m} for n, (c, m) in OMPL_ROWS.items()
                         if n in args.planners},
           "command": "python benchmarks/bench_mbm.py " + " ".join(argv if argv is not None
                                                                  else sys.argv[1:]),
           "time_cap": args.time_cap, "families": args.families, "limit": args.limit,
           "robot_file": str(args.robot), "map_file": str(bench.map_file),
           "rules": {"joint_tolerance": JOINT_TOLERANCE,
                     "position_tolerance": POSITION_TOLERANCE,
                     "orientation_tolerance": ORIENTATION_TOLERANCE,
                     "check_step": CHECK_STEP, "edge_resolution": 0.01},
           "first_plan": first, "summary": summary, "problems": rows}
    print()
    print(tables.mbm(json_ready(doc)))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_output(out, "w") as f:
        json.dump(json_ready(doc), f, indent=1)
    print(f"\nwrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
