"""Figures of the paper's kind, as PNG files (matplotlib, no pyplot: no global state).

    :func:`plot_map`     Figure 1 left: each processing element as a small picture of the arm
                         in its learned posture mu_i, drawn at its sensory prototype beta_i.
    :func:`plot_errors`  Figure 1 right: error vectors e = beta - beta_hat over the workspace.
    :func:`plot_field`   Figure 3: a field's samples on the elements, at three instants, with
                         the virtual target.
    :func:`plot_sticks`  Figure 4: the arm as a stick figure at intervals along a motion, the
                         hand path and the virtual target path.
    :func:`plot_series`  a line plot (benchmarks: error or time against M).
    :func:`plot_navigation`  the navigation field on the elements, the lateral connections,
                         the route, and the arm along the plan (next to a straight descent).
    :func:`plot_timing`  joint positions, velocities and accelerations over time with the
                         velocity and acceleration limits drawn.
    :func:`write_plan_plots`  ``cortical plan --plots DIR``: Figure 4 and Figure 3 of a plan.

Workspace plots use equal aspect and metres. Planar arms (every link in the base's x-y plane)
are drawn in that plane; other robots in two projections, x-y (top) and x-z (side).
Every file goes through :func:`cortical.files.atomic_output`. Obstacles are
:class:`cortical.scene.Obstacle` objects (a trajectory's ``meta["obstacles"]`` is parsed once,
by :func:`cortical.scene.obstacles_of`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin
from matplotlib import colormaps
from matplotlib.cm import ScalarMappable
from matplotlib.collections import LineCollection
from matplotlib.colors import LinearSegmentedColormap, Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon
from scipy.spatial import ConvexHull, cKDTree

from .errors import MapError, OutputError, SpecError, TrajectoryError
from .files import atomic_output
from .scene import Obstacle, as_obstacle, load_mesh, obstacles_of

__all__ = [
    "plot_navigation",
    "plot_map",
    "plot_errors",
    "plot_sticks",
    "plot_field",
    "plot_series",
    "target_field_snapshots",
    "stick_points",
    "is_planar",
    "obstacle_outline",
    "write_plan_plots",
    "plot_timing",
    "DPI",
]

DPI = 110
AXIS_NAMES = "xyz"
HAND_COLOR = "#1f77b4"
VIRTUAL_COLOR = "#ff7f0e"
TARGET_COLOR = "#2ca02c"
OBSTACLE_COLOR = "#d62728"


# ---------------------------------------------------------------------------- kinematics
def _chain(robot) -> list[int]:
    """Joint ids of the reduced model from the base to the hand frame's parent joint."""
    model = robot.model
    j = model.frames[robot.frame_id].parentJoint
    chain = []
    while j > 0:
        chain.append(j)
        j = model.parents[j]
    return chain[::-1]


def stick_points(robot, mu: np.ndarray) -> np.ndarray:
    """The arm as a polyline: base origin, each joint of the hand's chain, the hand.

    Args:
        robot: a :class:`cortical.robot.Robot`.
        mu: (N,) posture [rad], or (K, N).
    Returns:
        (L, 3) points [m] in the base frame (or (K, L, 3)); consecutive repeats removed
        from the layout of the first posture.
    """
    mu = np.asarray(mu, float)
    one = mu.ndim == 1
    model, data = robot.model, robot.model.createData()
    chain = _chain(robot)
    out = []
    for m in np.atleast_2d(mu):
        pin.forwardKinematics(model, data, robot.configuration(m))
        pin.updateFramePlacements(model, data)
        pts = [np.zeros(3)] + [np.array(data.oMi[j].translation) for j in chain]
        pts.append(np.array(data.oMf[robot.frame_id].translation))
        out.append(np.array(pts))
    arr = np.array(out)
    keep = np.ones(arr.shape[1], bool)
    keep[1:] = np.linalg.norm(np.diff(arr[0], axis=0), axis=1) > 1e-9
    arr = arr[:, keep]
    return arr[0] if one else arr


def is_planar(robot, tol: float = 1e-6) -> bool:
    """True when every joint of the hand's chain and the hand stay in the base's z = 0 plane
    over seeded random postures of the joint box."""
    rng = np.random.default_rng(0)
    mu = np.vstack([robot.lower, robot.upper, robot.sample(6, rng)])
    return bool(np.max(np.abs(stick_points(robot, mu)[..., 2])) < tol)


def _projections(robot) -> list[tuple[int, int]]:
    return [(0, 1)] if is_planar(robot) else [(0, 1), (0, 2)]


# ---------------------------------------------------------------------------- helpers
def _save(fig: Figure, path: str | Path) -> Path:
    path = Path(path)
    with atomic_output(path) as f:
        fig.savefig(f, format="png", dpi=DPI)
    return path


def _figure(panels: int, width: float = 6.4, height: float = 5.4) -> tuple[Figure, list]:
    fig = Figure(figsize=(width * panels if panels > 1 else width, height), layout="constrained")
    axes = fig.subplots(1, panels, squeeze=False)[0]
    return fig, list(axes)


def _workspace_axes(ax, i: int, j: int, adjustable: str = "datalim") -> None:
    ax.set_xlabel(f"{AXIS_NAMES[i]} [m]")
    ax.set_ylabel(f"{AXIS_NAMES[j]} [m]")
    ax.set_aspect("equal", adjustable=adjustable)
    ax.grid(True, alpha=0.3)


def obstacle_outline(obstacle: Obstacle | Mapping, index: int, axes: tuple[int, int]
                     ) -> np.ndarray:
    """Outline (P, 2) [m] of an obstacle's projection on the plane of base axes ``axes``
    (the convex hull of its projected surface points; a mesh's hull for a mesh).

    ``obstacle``: a :class:`cortical.scene.Obstacle`, or one obstacle mapping (parsed by
    :func:`cortical.scene.as_obstacle`, errors naming ``obstacles[index]``)."""
    ob = as_obstacle(obstacle, index)
    u = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    if ob.type == "box":
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        local = 0.5 * corners * ob.size
    elif ob.type == "sphere":
        g = np.array([[np.cos(a) * np.cos(b), np.sin(a) * np.cos(b), np.sin(b)]
                      for a in u for b in np.linspace(-np.pi / 2, np.pi / 2, 13)])
        local = ob.radius * g
    elif ob.type in ("cylinder", "capsule"):
        r, h = ob.radius, ob.length
        ring = np.stack([r * np.cos(u), r * np.sin(u), np.zeros_like(u)], 1)
        local = np.vstack([ring + [0, 0, -h / 2], ring + [0, 0, h / 2]])
        if ob.type == "capsule":
            ball = np.array([[np.cos(a) * np.cos(b), np.sin(a) * np.cos(b), np.sin(b)]
                             for a in u for b in np.linspace(-np.pi / 2, np.pi / 2, 13)]) * r
            local = np.vstack([local, ball + [0, 0, -h / 2], ball + [0, 0, h / 2]])
    else:  # mesh
        local = np.asarray(load_mesh(ob.file, ob.scale, key=f"obstacles[{index}].file").vertices)
    T = ob.transform
    world = local @ T[:3, :3].T + T[:3, 3]
    flat = world[:, list(axes)]
    try:
        hull = ConvexHull(flat)
    except Exception:  # degenerate projection (a flat box seen edge-on): keep the points
        return flat
    return flat[hull.vertices]


def _draw_task(ax, obstacles: Sequence[Obstacle], targets, axes: tuple[int, int],
               label: bool) -> None:
    for i, ob in enumerate(obstacles):
        poly = Polygon(obstacle_outline(ob, i, axes), closed=True, facecolor=OBSTACLE_COLOR,
                       alpha=0.3, edgecolor=OBSTACLE_COLOR,
                       label="obstacle" if label and i == 0 else None)
        ax.add_patch(poly)
    targets = np.asarray(targets or [], float).reshape(-1, 3)
    if len(targets):
        ax.plot(targets[:, axes[0]], targets[:, axes[1]], "*", color=TARGET_COLOR, ms=16,
                mec="k", mew=0.6, label="target" if label else None, zorder=5)


# ---------------------------------------------------------------------------- Figure 1
def plot_map(cmap, robot, path: str | Path, *, title: str | None = None) -> Path:
    """Figure 1 (left): the trained map. Each element i is a circle at its sensory hand
    position beta_i[:2] [m] holding a small stick picture of the arm at its motor prototype
    mu_i (same orientation as the workspace, hand dot in blue, one scale for all pictures).
    Other robots: beta_i in the x-y and x-z planes, coloured by the remaining coordinate."""
    _check_map(cmap, robot)
    hand = cmap.sensory[:, :3]
    panels = _projections(robot)
    fig, axs = _figure(len(panels), width=7.6, height=6.0) if len(panels) == 1 else \
        _figure(len(panels))
    M = cmap.size
    for ax, (i, j) in zip(axs, panels, strict=True):
        xy = hand[:, [i, j]]
        if len(panels) == 1:
            spacing = _spacing(xy)
            rc = 0.5 * spacing
            sticks = stick_points(robot, cmap.motor)[..., [i, j]]  # (M, L, 2)
            # each picture centred in its circle; one scale for all, the widest one fits
            mid = 0.5 * (sticks.min(axis=1) + sticks.max(axis=1))  # (M, 2)
            half = max(float(np.max(np.linalg.norm(sticks - mid[:, None], axis=2))), 1e-9)
            pictures = xy[:, None, :] + (sticks - mid[:, None]) * (0.9 * rc / half)
            for c in xy:
                ax.add_patch(Circle(c, rc, facecolor="#f7f7f7", edgecolor="0.6", lw=0.5))
            ax.add_collection(LineCollection(pictures, colors="k", linewidths=0.9))
            ax.plot(pictures[:, 1:-1, 0].ravel(), pictures[:, 1:-1, 1].ravel(), ".", color="0.2",
                    ms=1.5)
            ax.plot(pictures[:, -1, 0], pictures[:, -1, 1], ".", color=HAND_COLOR, ms=3)
            ax.set_xlim(xy[:, 0].min() - 2 * rc, xy[:, 0].max() + 2 * rc)
            ax.set_ylim(xy[:, 1].min() - 2 * rc, xy[:, 1].max() + 2 * rc)
        else:
            k = 3 - i - j
            sc = ax.scatter(xy[:, 0], xy[:, 1], c=hand[:, k], s=4, cmap="viridis")
            fig.colorbar(sc, ax=ax, label=f"{AXIS_NAMES[k]} [m]", shrink=0.8)
        ax.plot([0], [0], "s", color="0.3", ms=6)
        _workspace_axes(ax, i, j, adjustable="box" if len(panels) == 1 else "datalim")
        if len(panels) > 1:
            _robust_view(ax, xy, np.zeros((1, 2)))
    fig.suptitle(title or f"Cortical map of {robot.name} ({M} elements): each at its hand "
                 "position β_i, with its posture μ_i", fontsize=10)
    return _save(fig, path)


def _robust_view(ax, xy: np.ndarray, also: np.ndarray | None = None) -> int:
    """Limit the axes to where the elements' points xy (M, 2) [m] are (their 1st-99th
    percentiles, padded, and the points ``also`` (K, 2): the hand's path, targets) when a few
    lie far outside (a least-squares map's sensory prototypes are fitted values, not all
    hand positions: some land metres beyond the reach); notes how many are not shown.
    Returns that number."""
    lo, hi = np.percentile(xy, 1, axis=0), np.percentile(xy, 99, axis=0)
    if also is not None and len(also):
        lo, hi = np.minimum(lo, also.min(axis=0)), np.maximum(hi, also.max(axis=0))
    pad = 0.15 * np.maximum(hi - lo, 1e-3)
    lo, hi = lo - pad, hi + pad
    out = int(np.sum(np.any((xy < lo) | (xy > hi), axis=1)))
    if out:
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.text(0.01, 0.01, f"{out} elements outside the view", transform=ax.transAxes,
                fontsize=7, color="0.3", va="bottom")
    return out


def _spacing(xy: np.ndarray) -> float:
    if len(xy) < 2:
        return 0.1
    d, _ = cKDTree(xy).query(xy, k=2)
    s = float(np.median(d[:, 1]))
    return s if s > 0 else 0.1


def plot_errors(evaluation: Mapping, robot, path: str | Path, *, max_arrows: int = 500,
                title: str | None = None) -> Path:
    """Figure 1 (right): error vectors e = beta - beta_hat at the exact hand positions.

    Args:
        evaluation: :func:`cortical.accuracy.evaluate`'s dict, with 'exact' and 'estimate'
            (K, 3) [m].
        max_arrows: at most this many arrows (the first ones; evaluate's postures are random).
    Arrows are magnified by a stated factor so that they are visible; colour is |e| [mm].
    """
    exact = np.asarray(evaluation["exact"], float)
    est = np.asarray(evaluation["estimate"], float)
    if exact.ndim != 2 or exact.shape != est.shape or exact.shape[1] < 2:
        raise MapError(f"'exact' and 'estimate' must both be (K, 3), got {exact.shape} and "
                       f"{est.shape}")
    exact, est = exact[:max_arrows], est[:max_arrows]
    e = exact - est
    norm_mm = 1000 * np.linalg.norm(e, axis=1)
    panels = _projections(robot)
    fig, axs = _figure(len(panels))
    extent = float(np.ptp(exact[:, :3], axis=0).max()) or 1.0
    p95 = float(np.percentile(np.linalg.norm(e, axis=1), 95)) or 1e-9
    gain = _nice(0.06 * extent / p95)  # the 95th-percentile arrow spans ~6 % of the workspace
    cnorm = Normalize(0, float(norm_mm.max()) or 1.0)
    for ax, (i, j) in zip(axs, panels, strict=True):
        q = ax.quiver(exact[:, i], exact[:, j], gain * e[:, i], gain * e[:, j], norm_mm,
                      cmap="plasma", norm=cnorm, angles="xy", scale_units="xy", scale=1.0,
                      width=0.003)
        ax.plot([0], [0], "s", color="0.3", ms=6)
        _workspace_axes(ax, i, j)
    fig.colorbar(q, ax=axs, label="|e| [mm]", shrink=0.8)
    mean = 1000 * float(np.mean(np.linalg.norm(e, axis=1)))
    fig.suptitle(title or f"Error vectors e = β − β̂ of {robot.name}'s map ({len(e)} postures; "
                 f"mean |e| = {mean:.1f} mm; arrows ×{gain:g})", fontsize=10)
    return _save(fig, path)


def _nice(x: float) -> float:
    """x rounded down to 1, 2 or 5 times a power of ten."""
    if not np.isfinite(x) or x <= 0:
        return 1.0
    p = 10.0 ** np.floor(np.log10(x))
    for m in (5, 2, 1):
        if m * p <= x:
            return float(m * p)
    return float(p)


def _check_map(cmap, robot) -> None:
    if cmap.motor.shape[1] != robot.nq or cmap.sensory.shape[1] < 3:
        raise MapError(f"map has {cmap.motor.shape[1]} joints and {cmap.sensory.shape[1]} "
                       f"observables; robot {robot.name} has {robot.nq} joints")


# ---------------------------------------------------------------------------- Figure 4
def plot_sticks(robot, trajectory, path: str | Path, every: int | None = None, *,
                title: str | None = None, obstacles: Sequence[Obstacle] | None = None) -> Path:
    """Figure 4: the arm as a stick figure every ``every`` samples (default: about 12
    pictures, always the last posture), light to dark with time, the hand path (solid), the
    virtual target path (dashed), the targets of ``trajectory.meta`` and the obstacles
    (:class:`cortical.scene.Obstacle` objects; None parses ``trajectory.meta['obstacles']``).
    Hand positions are recomputed by forward kinematics when the trajectory has none."""
    if tuple(trajectory.joint_names) != tuple(robot.joint_names):
        raise TrajectoryError(f"trajectory joints {list(trajectory.joint_names)} are not the "
                              f"robot's {list(robot.joint_names)}")
    T = len(trajectory)
    if every is None:
        every = max(1, round((T - 1) / 11)) if T > 1 else 1
    if not isinstance(every, int) or every < 1:
        raise SpecError("'every' must be a positive whole number of samples", got=every)
    obstacles = obstacles_of(trajectory) if obstacles is None else tuple(obstacles)
    targets = trajectory.meta.get("targets")
    idx = list(range(0, T, every))
    if idx[-1] != T - 1:
        idx.append(T - 1)
    sticks = stick_points(robot, trajectory.postures[idx])  # (P, L, 3)
    hand = trajectory.hand if trajectory.hand is not None else \
        robot.hand_position(trajectory.postures)
    times = trajectory.times
    panels = _projections(robot)
    fig, axs = _figure(len(panels))
    shades = colormaps["Greys"](np.linspace(0.35, 1.0, len(idx)))
    for n, (ax, (i, j)) in enumerate(zip(axs, panels, strict=True)):
        _draw_task(ax, obstacles, targets, (i, j), label=n == 0)
        for s, c in zip(sticks, shades, strict=True):
            ax.plot(s[:, i], s[:, j], "-", color=c, lw=1.8, solid_capstyle="round", zorder=2)
            ax.plot(s[1:-1, i], s[1:-1, j], "o", color=c, ms=3.5, zorder=3)
        ax.plot(hand[:, i], hand[:, j], "-", color=HAND_COLOR, lw=2, label="hand path", zorder=4)
        if trajectory.virtual_target is not None:
            vt = trajectory.virtual_target
            ax.plot(vt[:, i], vt[:, j], "--", color=VIRTUAL_COLOR, lw=1.6,
                    label="virtual target path", zorder=4)
        ax.plot(hand[0, i], hand[0, j], "o", color=HAND_COLOR, mfc="w", ms=7, zorder=5,
                label="start" if n == 0 else None)
        ax.plot([0], [0], "s", color="0.3", ms=7, zorder=5)
        _workspace_axes(ax, i, j)
        ax.autoscale_view()
    axs[0].legend(loc="best", fontsize=8, framealpha=0.85)
    sub = LinearSegmentedColormap.from_list("shade",
                                            colormaps["Greys"](np.linspace(0.35, 1.0, 64)))
    fig.colorbar(ScalarMappable(Normalize(times[0], times[-1]), sub), ax=axs, shrink=0.8,
                 label="time [s]")
    dt = (times[idx[1]] - times[idx[0]]) if len(idx) > 1 else 0.0
    status = trajectory.meta.get("status")
    fig.suptitle(title or f"{robot.name}: arm every {dt:.2f} s over {times[-1] - times[0]:.2f} s"
                 + (f" ({status})" if status else ""), fontsize=10)
    return _save(fig, path)


# ---------------------------------------------------------------------------- Figure 3
def target_field_snapshots(cmap, trajectory, count: int = 3) -> list[tuple[float, np.ndarray,
                                                                             np.ndarray]]:
    """The target-distance field eps_i = 1/2 |x_v(t) - beta_i|^2 [m^2] sampled on the
    elements when the virtual target is at its initial, intermediate and final positions
    (``count`` instants evenly spaced over its motion, which ends where it last moves).

    Returns:
        [(t [s], samples (M,), x_v (3,) [m]), ...]
    """
    if trajectory.virtual_target is None:
        raise TrajectoryError("the trajectory has no virtual target path")
    times = trajectory.times
    moving = np.flatnonzero(np.linalg.norm(np.diff(trajectory.virtual_target, axis=0), axis=1)
                            > 1e-12)
    end = times[moving[-1] + 1] if moving.size else times[-1]
    picks = np.linspace(times[0], end, max(int(count), 1))
    out = []
    for t in picks:
        k = int(np.argmin(np.abs(times - t)))
        xv = trajectory.virtual_target[k]
        eps = 0.5 * np.sum((cmap.sensory[:, :3] - xv) ** 2, axis=1)
        out.append((float(times[k]), eps, xv.copy()))
    return out


def plot_field(cmap, snapshots: Sequence, path: str | Path, trajectory=None, *,
               label: str = "field sample ε_i", title: str | None = None) -> Path:
    """Figure 3: a field on the map at a few instants, one panel each.

    Args:
        cmap: the map; element i is drawn at its sensory hand position beta_i[:2] [m].
        snapshots: [(t [s], samples (M,), virtual_target (3,) [m]), ...]
        trajectory: optional; its hand path is drawn faintly, with the hand at time t.
    """
    if not snapshots:
        raise SpecError("plot_field needs at least one snapshot")
    M = cmap.size
    snaps = []
    for n, snap in enumerate(snapshots):
        try:
            t, samples, xv = snap
        except (TypeError, ValueError):
            raise SpecError(f"snapshot {n} must be (t, samples, virtual_target)") from None
        samples = np.asarray(samples, float).reshape(-1)
        xv = np.asarray(xv, float).reshape(-1)
        if samples.shape != (M,):
            raise MapError(f"snapshot {n} has {samples.size} samples for a map of {M} elements")
        if xv.size < 2:
            raise SpecError(f"snapshot {n}'s virtual target must be (3,) [m]", got=xv.tolist())
        snaps.append((float(t), samples, xv))
    xy = cmap.sensory[:, :2]
    allv = np.concatenate([s for _, s, _ in snaps])
    top = float(np.percentile(allv, 99))  # a few far prototypes do not set the colours
    cnorm = Normalize(float(allv.min()), top if top > allv.min() else float(allv.min()) + 1.0)
    fig, axs = _figure(len(snaps), width=4.6, height=4.6)
    size = max(4.0, min(60.0, 9000.0 / M))
    hand = None
    if trajectory is not None:
        hand = trajectory.hand if trajectory.hand is not None else None
    for ax, (t, samples, xv) in zip(axs, snaps, strict=True):
        sc = ax.scatter(xy[:, 0], xy[:, 1], c=samples, s=size, cmap="viridis", norm=cnorm,
                        edgecolors="none")
        ax.plot(xv[0], xv[1], "X", color=VIRTUAL_COLOR, mec="k", ms=13, zorder=5,
                label="virtual target")
        if hand is not None:
            ax.plot(hand[:, 0], hand[:, 1], "-", color=HAND_COLOR, lw=1.2, zorder=4,
                    label="hand path")
            k = int(np.argmin(np.abs(trajectory.times - t)))
            ax.plot(hand[k, 0], hand[k, 1], "o", color=HAND_COLOR, mec="w", ms=6, zorder=6,
                    label="hand")
        ax.set_title(f"t = {t:.2f} s", fontsize=10)
        _workspace_axes(ax, 0, 1)
        _robust_view(ax, xy, np.vstack([xv[None, :2]] + ([hand[:, :2]] if hand is not None
                                                          else [])))
        ax.set_facecolor("0.92")
    axs[0].legend(loc="best", fontsize=8, framealpha=0.85)
    fig.colorbar(sc, ax=axs, label=label, shrink=0.85,
                 extend="max" if allv.max() > top else "neither")
    fig.suptitle(title or f"Field on the {M} elements (at their sensory prototypes β_i), "
                 "as the virtual target moves", fontsize=10)
    return _save(fig, path)


# ---------------------------------------------------------------------------- series
def plot_series(xs, ys_by_label: Mapping, path: str | Path, xlabel: str, ylabel: str,
                logx: bool = False, logy: bool = False, title: str = "") -> Path:
    """A line plot with markers: one line per label, ys (len(xs),) each (NaN leaves a gap).

    Used by the benchmarks (error against M, time against M); put units in the labels.
    """
    xs = np.asarray(xs, float).reshape(-1)
    if not ys_by_label:
        raise SpecError("plot_series needs at least one series")
    fig, axs = _figure(1, width=6.4, height=4.4)
    ax = axs[0]
    for name, ys in ys_by_label.items():
        ys = np.asarray(ys, float).reshape(-1)
        if ys.shape != xs.shape:
            raise SpecError(f"series '{name}' has {ys.size} values for {xs.size} x values")
        ax.plot(xs, ys, "o-", label=str(name), ms=4)
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, which="both", alpha=0.3)
    if len(ys_by_label) > 1 or title == "":
        ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    return _save(fig, path)


# ---------------------------------------------------------------------------- for `cortical plan`
def write_plan_plots(robot, cmap, trajectory, snapshots, folder: str | Path, *,
                     obstacles: Sequence[Obstacle] | None = None) -> list[Path]:
    """``cortical plan ... --plots DIR``: write ``sticks.png`` and ``field.png`` into ``folder``,
    and ``timing.png`` (:func:`plot_timing`) when the trajectory has velocities (a timed plan).

    Args:
        robot: the robot (planar arms in their plane; others in x-y and x-z projections).
        cmap: the map, or None (then only ``sticks.png``).
        snapshots: [(t [s], samples (M,), virtual_target (3,) [m]), ...] as in
            :func:`plot_field`; None computes the target-distance field at the virtual
            target's first, middle and last positions; [] writes no field picture.
        obstacles: as in :func:`plot_sticks`.
    Returns:
        the files written. Raises OutputError if ``folder`` does not exist.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise OutputError("plots folder does not exist", file=folder)
    written = [plot_sticks(robot, trajectory, folder / "sticks.png", obstacles=obstacles)]
    if cmap is not None:
        if snapshots is None and trajectory.virtual_target is not None:
            snapshots = target_field_snapshots(cmap, trajectory)
        if snapshots:
            written.append(plot_field(cmap, snapshots, folder / "field.png", trajectory,
                                      label="target field ε_i = ½|x_v − β_i|² [m²]"))
    if trajectory.velocities is not None and len(trajectory) > 2:
        written.append(plot_timing(trajectory, folder / "timing.png", robot.motion_limits))
    return written


# ---------------------------------------------------------------------------- navigation
def plot_navigation(robot, cmap, route, trajectory, path: str | Path, *,
                    straight=None, obstacles: Sequence[Obstacle] | None = None,
                    title: str | None = None) -> Path:
    """The navigation field and the plan that follows it (planar arms: the x-y plane).

    Left: every element at its sensory prototype beta_i (hand position), coloured by the
    navigation field phi [rad] (geodesic distance to the goal over the free lateral
    connections); elements in collision as grey crosses; the free connections as thin lines;
    the route's hand path. Right: the arm along ``trajectory`` (stick figures) and, when given,
    the hand path of the ``straight`` plan (the straight virtual target) for comparison.

    Args:
        route: a :class:`cortical.navigation.Route`; trajectory: the plan's
            :class:`cortical.trajectory.Trajectory`; obstacles: parsed obstacles (None: the
            trajectory's ``meta["obstacles"]``).
    """
    _check_map(cmap, robot)
    obstacles = obstacles_of(trajectory) if obstacles is None else tuple(obstacles)
    targets = trajectory.meta.get("targets")
    i, j = _projections(robot)[0]
    fig, (a, b) = _figure(2, width=6.0, height=5.4)
    beta = cmap.sensory[:, :3]
    phi = route.field
    free = route.free
    M = cmap.size
    if route.edges is not None:
        e = route.edges[(route.edges < M).all(axis=1)]
        segs = np.stack([beta[e[:, 0]][:, [i, j]], beta[e[:, 1]][:, [i, j]]], axis=1)
        a.add_collection(LineCollection(segs, colors="0.75", linewidths=0.4, zorder=1))
    reach = free & np.isfinite(phi)
    sc = a.scatter(beta[reach, i], beta[reach, j], c=phi[reach], cmap="viridis_r", s=14,
                   zorder=2, edgecolors="none")
    a.plot(beta[~free, i], beta[~free, j], "x", color="0.45", ms=4, zorder=2,
           label="element in collision")
    fig.colorbar(sc, ax=a, shrink=0.8, label="navigation field phi [rad]")
    dense = np.vstack([np.linspace(p, q, 10) for p, q in zip(route.postures[:-1],
                                                               route.postures[1:],
                                                               strict=True)])
    rh = robot.hand_position(dense)
    a.plot(rh[:, i], rh[:, j], "-", color=VIRTUAL_COLOR, lw=2.2, zorder=4,
           label="route (virtual target)")
    _draw_task(a, obstacles, targets, (i, j), label=True)
    a.set_title("navigation field on the elements", fontsize=9)
    _workspace_axes(a, i, j)
    _robust_view(a, beta[:, [i, j]], rh[:, [i, j]])
    a.legend(loc="lower left", fontsize=7, framealpha=0.85)
    T = len(trajectory)
    idx = sorted(set(np.linspace(0, T - 1, 10).round().astype(int).tolist()))
    sticks = stick_points(robot, trajectory.postures[idx])
    shades = colormaps["Greys"](np.linspace(0.35, 1.0, len(idx)))
    _draw_task(b, obstacles, targets, (i, j), label=False)
    for st, c in zip(sticks, shades, strict=True):
        b.plot(st[:, i], st[:, j], "-", color=c, lw=1.8, solid_capstyle="round", zorder=2)
    hand = trajectory.hand if trajectory.hand is not None else \
        robot.hand_position(trajectory.postures)
    b.plot(hand[:, i], hand[:, j], "-", color=HAND_COLOR, lw=2, label="hand (navigation)",
           zorder=4)
    if straight is not None:
        sh = straight.hand if straight.hand is not None else \
            robot.hand_position(straight.postures)
        b.plot(sh[:, i], sh[:, j], ":", color="crimson", lw=2, zorder=4,
               label=f"hand (straight virtual target: {straight.meta.get('status', '?')})")
    b.plot([0], [0], "s", color="0.3", ms=7, zorder=5)
    b.set_title("the plan", fontsize=9)
    _workspace_axes(b, i, j)
    b.legend(loc="lower left", fontsize=7, framealpha=0.85)
    for ax in (a, b):
        ax.autoscale_view()
    fig.suptitle(title or f"{robot.name}: around the obstacle over the lateral connections "
                 f"({trajectory.meta.get('status', '')})", fontsize=10)
    return _save(fig, path)


# ---------------------------------------------------------------------------- timing
def plot_timing(trajectory, path: str | Path, limits: Mapping | None = None, *,
                title: str | None = None) -> Path:
    """Joint positions [rad], velocities [rad/s] and accelerations [rad/s^2] over time [s],
    one colour per joint, with each joint's velocity and acceleration limits as dashed lines
    of its colour (+-limit).

    Args:
        trajectory: a :class:`cortical.trajectory.Trajectory`; its ``velocities`` and
            ``accelerations`` when present, else central differences of the positions.
        limits: {"velocity": (N,), "acceleration": (N,)} in the trajectory's joint order
            (``Robot.motion_limits``); None: ``trajectory.meta["limits"]``, or no limit lines.
    """
    t = trajectory.times
    q = trajectory.postures
    v = trajectory.velocities
    a = trajectory.accelerations
    if len(t) > 2 and (v is None or a is None):
        v = np.gradient(q, t, axis=0) if v is None else v
        a = np.gradient(v, t, axis=0) if a is None else a
    limits = limits if limits is not None else trajectory.meta.get("limits")
    if limits is not None and "joints" in limits:
        order = [list(limits["joints"]).index(j) for j in trajectory.joint_names]
        limits = {k: np.asarray(limits[k], float)[order] for k in ("velocity", "acceleration")}
    fig = Figure(figsize=(8.0, 7.5), layout="constrained")
    axs = fig.subplots(3, 1, sharex=True)
    colors = colormaps["tab10"](np.arange(q.shape[1]) % 10)
    rows = (("position [rad]", q, None), ("velocity [rad/s]", v, "velocity"),
            ("acceleration [rad/s²]", a, "acceleration"))
    for ax, (label, values, kind) in zip(axs, rows, strict=True):
        if values is not None:
            for j, name in enumerate(trajectory.joint_names):
                ax.plot(t, values[:, j], color=colors[j], lw=1.4,
                        label=name if kind is None else None)
                if kind is not None and limits is not None:
                    lim = float(limits[kind][j])
                    for sgn in (1, -1):
                        ax.axhline(sgn * lim, color=colors[j], lw=0.8, ls="--", alpha=0.8)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axs[0].legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    axs[-1].set_xlabel("time [s]")
    if limits is not None:
        axs[1].set_title("dashed: each joint's limit (same colour)", fontsize=8, loc="right")
    planned = trajectory.planned_times
    extra = "" if planned is None else f", planned {planned[-1] - planned[0]:.2f} s"
    fig.suptitle(title or f"{len(t)} samples over {t[-1] - t[0]:.2f} s{extra}", fontsize=10)
    return _save(fig, path)
