"""Start-up: the collision-geometry cache beside the map, and imports kept lazy.

The cache must give the same geometry as a fresh build (same hulls, same distances, same
resting distances), be rebuilt when stale or damaged, be written atomically, and a plan through
the CLI must not depend on whether it was there. ``import cortical`` and registering the CLI's
verbs must not import the heavy packages (matplotlib, meshcat, trimesh). No timing here:
``benchmarks/bench_startup.py`` measures it.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cortical.cli.main import main
from cortical.geometry import RESTING_SAMPLES, RobotGeometry, geometry_cache_file, pair_distance
from cortical.robot import Robot
from cortical.scene import Scene, parse_obstacles
from cortical.trajectory import Trajectory

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = Path(__file__).resolve().parent / "fixtures"
HEAVY = ("matplotlib", "meshcat", "trimesh")


def _scene() -> Scene:
    return Scene(parse_obstacles([
        {"type": "box", "size": [0.3, 0.6, 0.02], "position": [0.5, 0.0, 0.3]},
        {"type": "sphere", "radius": 0.08, "position": [0.3, 0.3, 0.5]},
        {"type": "cylinder", "radius": 0.05, "length": 0.8, "position": [0.4, -0.3, 0.4]},
    ]))


def _close(x: float, y: float) -> bool:
    return x == y or abs(x - y) <= 1e-12  # (inf == inf: nothing to measure)


def _assert_same_geometry(a: RobotGeometry, b: RobotGeometry) -> None:
    """Same objects, hulls, pairs, and the same distances at seeded postures (1e-12 m)."""
    assert a.names == b.names and a.links == b.links and a.self_pairs == b.self_pairs
    assert sorted(a.hulls) == sorted(b.hulls)
    for g in a.hulls:
        assert np.array_equal(a.hulls[g][0], b.hulls[g][0])
        assert np.array_equal(a.hulls[g][1], b.hulls[g][1])
    assert np.array_equal(a.centers, b.centers) and np.array_equal(a.radii, b.radii)
    scene = _scene()
    robot = a.robot
    mu = np.random.default_rng(7).uniform(robot.lower, robot.upper, (25, robot.nq))
    for m in mu:
        ra, rb = a.scene_distance(m, scene), b.scene_distance(m, scene)
        assert _close(ra.distance, rb.distance) and ra.link == rb.link
        sa, sb = a.self_distance(m), b.self_distance(m)
        assert _close(sa.distance, sb.distance) and sa.other == sb.other
        a.place(m)
        b.place(m)
        for g, h in a.self_pairs[::5]:
            da = pair_distance(a.objects[g], a.objects[h])[0]
            db = pair_distance(b.objects[g], b.objects[h])[0]
            assert _close(da, db)


@pytest.fixture()
def panda_cache(panda, tmp_path):
    """(fresh geometry, cache path) for the Panda, the cache written once."""
    path = geometry_cache_file(tmp_path / "panda.npz")
    fresh = RobotGeometry(panda)
    written = RobotGeometry(panda, cache=path)
    assert written.cache_status == "written" and path.is_file()
    return fresh, path


# ------------------------------------------------------------------ the cache
def test_cache_file_sits_beside_the_map(tmp_path):
    assert geometry_cache_file(tmp_path / "maps/panda.npz") == tmp_path / "maps/panda.geometry.npz"


def test_cached_geometry_equals_a_fresh_one(panda, panda_cache):
    fresh, path = panda_cache
    cached = RobotGeometry(panda, cache=path)
    assert cached.cache_status == "loaded"
    _assert_same_geometry(fresh, cached)
    # a geometry that wrote the cache is the fresh one too, and starts unplaced
    written = RobotGeometry(Robot.from_file(ROOT / "robots/panda.yaml"),
                            cache=path.with_name("other.geometry.npz"))
    assert written._mu is None
    _assert_same_geometry(fresh, written)


def test_cached_resting_distances_equal_fresh_ones(panda, panda_cache):
    """Every self pair's resting distance comes from the cache, equal to the one computed
    afresh, pair by pair (and to the self-collision field's own function)."""
    from cortical import obstacles

    fresh, path = panda_cache
    cached = RobotGeometry(panda, cache=path)
    assert {k[:2] for k in cached._resting} == set(map(tuple, cached.self_pairs))
    for g, h in cached.self_pairs[::4]:
        one = RobotGeometry(panda)
        expect = one.resting_distance(g, h)
        assert cached._resting[(g, h, RESTING_SAMPLES)] == expect
        assert cached.resting_distance(g, h) == expect
        assert obstacles.resting_distance(fresh, g, h, RESTING_SAMPLES) == expect


@pytest.mark.parametrize("name", ["panda", "z1", "kinova"])
def test_stand_in_geometry_is_pinocchios_full_build(name, monkeypatch):
    """The geometry built on stand-in spheres (no mesh read by Pinocchio: the hulls from
    trimesh or the cache) equals the one built on Pinocchio's own mesh loading: the same
    objects, joints, placements, hulls and distances (STL, mixed primitives and meshes, and
    COLLADA meshes)."""
    import cortical.geometry as geometry

    robot = Robot.from_file(ROOT / f"robots/{name}.yaml")
    stand_in = RobotGeometry(robot)
    assert stand_in.hulls  # every robot here has collision meshes
    assert all(type(stand_in.geometry_objects[g].geometry).__name__ == "Sphere"
               for g in stand_in.hulls)
    with monkeypatch.context() as m:
        m.setattr(geometry, "_stand_in_geometry", lambda robot: None)
        full = RobotGeometry(robot)
    assert all(type(full.geometry_objects[g].geometry).__name__ != "Sphere" for g in full.hulls)
    for a, b in zip(full.geometry_objects, stand_in.geometry_objects, strict=True):
        assert (a.name, a.parentJoint, a.parentFrame) == (b.name, b.parentJoint, b.parentFrame)
        assert np.array_equal(a.placement.homogeneous, b.placement.homogeneous)
    _assert_same_geometry(full, stand_in)


def test_cached_geometry_reads_no_mesh(panda, panda_cache, monkeypatch):
    """With the cache, neither Pinocchio nor trimesh reads a mesh file: the geometry is
    built on the stand-ins and the cached hulls (the start-up of a mesh-heavy robot)."""
    import pinocchio as pin

    import cortical.geometry as geometry

    fresh, path = panda_cache

    def no_mesh(*args, **kwargs):
        raise AssertionError("a mesh was read")

    geometry._hull.cache_clear()
    monkeypatch.setattr(pin, "buildGeomFromUrdf", no_mesh)
    monkeypatch.setattr(RobotGeometry, "_full_geometry", no_mesh)
    monkeypatch.setattr(geometry, "load_mesh", no_mesh)
    cached = RobotGeometry(panda, cache=path)
    assert cached.cache_status == "loaded"
    _assert_same_geometry(fresh, cached)


@pytest.mark.parametrize("damage", ["truncated", "garbage", "empty", "flipped_byte",
                                    "other_key", "missing_array", "bad_shape"])
def test_damaged_or_stale_cache_is_rebuilt(panda, panda_cache, damage):
    fresh, path = panda_cache
    good = path.read_bytes()
    if damage == "truncated":
        path.write_bytes(good[: len(good) // 2])
    elif damage == "garbage":
        path.write_bytes(b"not a cache" * 100)
    elif damage == "empty":
        path.write_bytes(b"")
    elif damage == "flipped_byte":  # inside an array's data: the zip CRC catches it
        data = bytearray(good)
        data[len(data) // 3] ^= 0xFF
        path.write_bytes(bytes(data))
    else:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        if damage == "other_key":  # as if the robot or a mesh had changed
            meta = json.loads(str(arrays["meta"][()]))
            meta["key"] = "0" * 64
            arrays["meta"] = np.array(json.dumps(meta))
        elif damage == "missing_array":
            del arrays["hull_faces"]
        else:
            arrays["hull_vertices"] = arrays["hull_vertices"][:-1]
        with open(path, "wb") as f:
            np.savez(f, **arrays)
    rebuilt = RobotGeometry(panda, cache=path)
    assert rebuilt.cache_status == "written"
    _assert_same_geometry(fresh, rebuilt)
    again = RobotGeometry(panda, cache=path)
    assert again.cache_status == "loaded"
    _assert_same_geometry(fresh, again)


def test_changed_mesh_rebuilds_the_cache(tmp_path):
    """The key holds each mesh file's content: a mesh edited in place is read again."""
    import trimesh

    shutil.copytree(FIXTURES / "meshes", tmp_path / "meshes")
    for name in ("one_link_mesh.urdf", "one_link_mesh.yaml"):
        shutil.copy(FIXTURES / name, tmp_path / name)
    trimesh.creation.box([0.1, 0.1, 0.1]).export(tmp_path / "meshes/cube.stl")
    path = geometry_cache_file(tmp_path / "m.npz")
    robot = Robot.from_file(tmp_path / "one_link_mesh.yaml")
    first = RobotGeometry(robot, cache=path)
    assert first.cache_status == "written"
    assert RobotGeometry(robot, cache=path).cache_status == "loaded"
    trimesh.creation.box([0.3, 0.2, 0.1]).export(tmp_path / "meshes/cube.stl")
    from cortical.geometry import _hull

    _hull.cache_clear()  # the in-process memo is keyed by path, not content
    robot = Robot.from_file(tmp_path / "one_link_mesh.yaml")
    second = RobotGeometry(robot, cache=path)
    assert second.cache_status == "written"
    v = second.hulls[0][0]
    assert np.allclose(v.max(0) - v.min(0), [0.3, 0.2, 0.1])
    assert not np.allclose(first.hulls[0][0].max(0) - first.hulls[0][0].min(0), [0.3, 0.2, 0.1])
    _assert_same_geometry(RobotGeometry(robot), RobotGeometry(robot, cache=path))


def test_other_joint_box_rebuilds_the_cache(panda, panda_cache, tmp_path):
    """The resting distances depend on the joint box (not in the fingerprint): another box,
    another key."""
    _, path = panda_cache
    robot = Robot.from_file(ROOT / "robots/panda.yaml")
    robot.lower = robot.lower + 0.1
    geom = RobotGeometry(robot, cache=path)
    assert geom.cache_status == "written"
    g, h = geom.self_pairs[0]
    assert geom.resting_distance(g, h) == RobotGeometry(robot).resting_distance(g, h)


def test_cache_is_written_atomically(panda, panda_cache, monkeypatch):
    """A write that fails half way leaves the old file as it was and no temporary file; the
    geometry is still built (a cache that cannot be written is no error)."""
    fresh, path = panda_cache
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(str(arrays["meta"][()]))
    meta["key"] = "f" * 64
    arrays["meta"] = np.array(json.dumps(meta))
    with open(path, "wb") as f:
        np.savez(f, **arrays)
    stale = path.read_bytes()

    real_savez = np.savez

    def failing_savez(f, **kw):
        real_savez(f, **kw)
        f.truncate(100)
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np, "savez", failing_savez)
    geom = RobotGeometry(panda, cache=path)
    assert geom.cache_status.startswith("not written")
    assert path.read_bytes() == stale
    assert not list(path.parent.glob(".*.tmp"))
    _assert_same_geometry(fresh, geom)


def test_unwritable_cache_folder_is_no_error(panda, tmp_path):
    path = tmp_path / "absent" / "panda.geometry.npz"
    geom = RobotGeometry(panda, cache=path)
    assert geom.cache_status.startswith("not written") and not path.exists()


def test_write_goes_through_atomic_output(panda, tmp_path, monkeypatch):
    import cortical.files

    calls = []
    real = cortical.files.atomic_output

    def spy(path, *a, **kw):
        calls.append(Path(path))
        return real(path, *a, **kw)

    monkeypatch.setattr(cortical.files, "atomic_output", spy)
    path = geometry_cache_file(tmp_path / "panda.npz")
    RobotGeometry(panda, cache=path)
    assert calls == [path]


# ------------------------------------------------------------------ through the CLI
def test_plan_is_the_same_with_and_without_the_cache(panda_map, tmp_path, capsys):
    """``cortical plan`` writes the cache beside the map; a second plan reads it; the
    trajectories are the same, bit for bit, with the cache cold, warm or deleted."""
    maps = tmp_path / "maps"
    maps.mkdir()
    panda_map.save(maps / "panda.npz")
    task = tmp_path / "reach.yaml"
    task.write_text(
        f"robot: {ROOT / 'robots/panda.yaml'}\nmap: maps/panda.npz\nstart: ready\n"
        "target: {position: [0.45, 0.2, 0.35]}\nduration: 2.0\ndt: 0.01\n"
        "obstacles:\n  - {type: box, size: [0.2, 0.2, 0.02], position: [0.45, -0.35, 0.2]}\n")
    cache = geometry_cache_file(maps / "panda.npz")
    runs = []
    for label in ("cold", "warm", "deleted"):
        if label == "deleted":
            cache.unlink()
        out = tmp_path / f"{label}.npz"
        assert main(["plan", str(task), "-o", str(out)]) in (0, 1)
        assert cache.is_file()
        runs.append(Trajectory.load(out))
    capsys.readouterr()
    for other in runs[1:]:
        for name in ("times", "postures", "hand", "velocities", "accelerations"):
            assert np.array_equal(getattr(runs[0], name), getattr(other, name)), name
        def report(t):
            return {k: v for k, v in t.meta["collision"].items() if k != "seconds"}

        assert report(runs[0]) == report(other)


# ------------------------------------------------------------------ imports
def _modules_after(code: str) -> set[str]:
    out = subprocess.run([sys.executable, "-c", code + "\nimport json, sys\n"
                          "print(json.dumps(sorted(sys.modules)))"], cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout
    return set(json.loads(out.strip().splitlines()[-1]))


def _heavy(modules: set[str]) -> list[str]:
    return sorted(m for m in modules if m.split(".")[0] in HEAVY)


def test_import_cortical_imports_nothing_heavy():
    modules = _modules_after("import cortical")
    assert _heavy(modules) == []
    assert "numpy" not in modules and "pinocchio" not in modules


def test_registering_the_verbs_imports_nothing_heavy():
    """``cortical plan`` builds the whole parser: no verb may import a viewer or plotting
    package to register itself (cli/replay.py re-exports its helpers lazily)."""
    assert _heavy(_modules_after("from cortical.cli.main import build_parser\nbuild_parser()")) \
        == []
    code = ("from cortical.cli import replay\nassert callable(replay.write_plan_plots)\n"
            "assert callable(replay.replay_after_plan)")
    assert "matplotlib" in _modules_after(code)


def test_the_planner_and_the_timing_import_no_matplotlib():
    """toppra imports matplotlib.pyplot for its plotting helpers; the timing imports toppra
    without it, and matplotlib still imports for real afterwards (toppra's helpers with it)."""
    code = ("import cortical.planner, cortical.check, cortical.geometry, cortical.timing as t\n"
            "tp = t._import_toppra()\nassert tp.SplineInterpolator and tp.algorithm.TOPPRA")
    assert _heavy(_modules_after(code)) == []
    code += ("\nimport matplotlib.pyplot as plt\n"
             "assert type(plt).__name__ == 'module' and plt.plot\n"
             "assert tp.parametrizer.plt.plot is plt.plot\n"
             "assert tp.algorithm.algorithm.plt.figure is plt.figure")
    assert "matplotlib.pyplot" in _modules_after(code)


def test_timing_with_matplotlib_already_imported_uses_it():
    code = ("import matplotlib.pyplot as plt\nimport cortical.timing as t\n"
            "tp = t._import_toppra()\nassert tp.parametrizer.plt is plt")
    _modules_after(code)
