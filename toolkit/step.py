"""The planner's compiled descent step: one call of :func:`cortical.kernels.planner_step`.

:class:`CompiledStep` packs, once per plan, the fields that have a compiled form (each field's
:meth:`cortical.fields.Field.pack`: target, parallelism, joint limits, repulsion, posture, the
obstacle clearance sampled once per scene) and keeps the buffers of the step and the descent's
own active bubble (the local activation: the walk over the lateral connections starts from the
last step's active elements). Per step, Python does only what the kernel cannot: the sensed
hand (Pinocchio's forward kinematics and Jacobian, the robot's proprioception), the KD-tree
fallback of the local activation, and the fields without a compiled form (the stiff sphere
fields), whose terms are added to the kernel's. The result equals the numpy step
(:meth:`cortical.planner.Planner.step` with ``compiled: false``) to rounding.

:func:`step_many` runs the steps of many descents on one map in one kernel call
(:func:`cortical.kernels.planner_step_many`), with the same arithmetic.
"""

from __future__ import annotations

import numpy as np

from . import kernels
from .fields import Context, Field, FieldPack
from .map import WALK_FACTOR, CorticalMap

__all__ = ["CompiledStep", "compiles", "step_many"]

# the per-descent arguments of cortical.kernels.planner_step, in its order
_PER_DESCENT = ("mu", "walk", "stamp", "active", "d2", "bubble", "sensed", "beta_s", "J_s", "paper",
                "weights", "target", "rotation", "start_rotation", "lower_f", "upper_f",
                "margin", "repulse", "posture", "static", "flags", "extra_grad", "extra_h",
                "gain_dt", "max_step", "lower", "upper", "smooth", "previous", "has_previous",
                "damping")


def compiles(cmap: CorticalMap | None, hand: str) -> bool:
    """Whether the compiled step applies: a map with a k-nearest activation, hand map or
    sensed (the exact body is evaluated by Pinocchio)."""
    return cmap is not None and hand != "exact" and cmap.neighbours is not None


class CompiledStep:
    """The compiled step of one planner.

    Args:
        robot: the :class:`cortical.robot.Robot` (sensed hand).
        cmap: the map; fields: the weighted fields; hand: "map" or "sensed";
        gradient: "exact" (mu_bar) or "paper" (mu); smooth: the semi-implicit step and
        the gain control; max_step [rad]; lower, upper: (N,) the joint box.

    Attributes:
        python_fields: the fields evaluated in Python (no compiled form).
        stats: {"walk": steps whose k nearest came from the local activation (the last walk's
            bubble or a new walk), "walks": new walks among them, "tree": steps that queried
            the KD-tree, "visited": elements the walks looked at}.
    """

    def __init__(self, robot, cmap: CorticalMap, fields: list[Field], *, hand: str,
                 gradient: str, smooth: bool, max_step: float, lower: np.ndarray,
                 upper: np.ndarray) -> None:
        N, M = cmap.motor.shape[1], cmap.size
        pack = FieldPack(N, M)
        self.python_fields = [f for f in fields if not f.pack(pack, cmap, hand, smooth)]
        # fields left to Python that read the population code: the code comes first then
        self._needs_code = any(not f.stiff and not f.on_posture(hand, smooth)
                               for f in self.python_fields)
        self.pack = pack
        self.robot, self.cmap = robot, cmap
        self.hand, self.smooth = hand, smooth
        k = cmap.neighbours
        S = cmap.sensory.shape[1]
        self.k = k
        self.metric = np.ones(N) if cmap.metric is None else cmap.metric
        self.affine = cmap.affine if cmap.first_order else np.zeros((0, 0))
        self.gscale = cmap.metric_sq / cmap.variance
        g = cmap.walk_graph
        if g is None:
            none = np.zeros(0, np.int64)
            g = (none, none, np.zeros((0, N)), np.zeros(M + 1, np.int64), none)
        self.graph = g  # (order, rank, walk-ordered prototypes, indptr, indices)
        self.walks = cmap.activation == "walk" and cmap.walk_graph is not None
        flags = np.zeros(5, np.int64)
        flags[3], flags[4] = int(pack.limits_on_posture), int(smooth)
        # the per-descent arguments (cortical.kernels.planner_step), updated in place
        self.args = {
            "mu": np.zeros(N), "walk": False, "stamp": 0, "active": np.zeros(k, np.int64),
            "d2": np.zeros(k), "bubble": np.zeros(2 + N + WALK_FACTOR * k * (N + 1)),
            "sensed": hand == "sensed", "beta_s": np.zeros(S),
            "J_s": np.zeros((S, N)), "paper": gradient == "paper", "weights": pack.weights,
            "target": np.zeros(3), "rotation": np.zeros(9), "start_rotation": np.zeros(9),
            "lower_f": pack.lower, "upper_f": pack.upper, "margin": float(pack.margin),
            "repulse": pack.repulse, "posture": np.zeros(N), "static": pack.static,
            "flags": flags, "extra_grad": np.zeros(N), "extra_h": np.zeros((N, N)),
            "gain_dt": 0.0, "max_step": float(max_step),
            "lower": np.asarray(lower, float), "upper": np.asarray(upper, float),
            "smooth": bool(smooth), "previous": np.zeros(N), "has_previous": False,
            "damping": 1.0}
        self.out_mu, self.out_applied = np.zeros(N), np.zeros(N)
        self.out_code, self.out_map, self.out = np.zeros(k + N), np.zeros(S + S * N), np.zeros(4)
        self.stats = {"walk": 0, "walks": 0, "tree": 0, "visited": 0}
        self.reset()

    def reset(self) -> None:
        """Forget the active bubble (a new descent starts with a KD-tree query), so a plan does
        not depend on what was planned before it."""
        self._started = False  # args["active"] holds the last step's k nearest
        self.args["bubble"][0] = 0.0
        self._python_value = 0.0

    # ------------------------------------------------------------------ one step in 3 parts
    def prepare(self, mu: np.ndarray, ctx: Context, gain_dt: float, damping: float,
                previous: np.ndarray | None) -> dict:
        """Fill the kernel's per-descent arguments for a step at mu (N,); ``ctx`` is the step
        state (its sensed observables are filled here with the hand sensed)."""
        a = self.args
        cmap = self.cmap
        mu = np.asarray(mu, float)
        a["mu"][:] = mu
        if self.hand == "sensed":
            ctx.sensed, ctx.sensed_jacobian = self.robot.observe_jacobian(mu)
            a["beta_s"][:], a["J_s"][:] = ctx.sensed, ctx.sensed_jacobian
        code = None
        walk = False
        if self._needs_code:
            code = cmap.population_code(mu)
            a["active"][:] = code.index[0]
            a["d2"][:] = ((cmap.scaled[a["active"]] - mu * self.metric) ** 2).sum(-1)
        elif self.walks and self._started:
            walk = True
        else:
            self._tree()
        a["walk"] = walk
        a["stamp"] = cmap.next_stamp() if walk else 0
        value = 0.0
        grad, H = a["extra_grad"], a["extra_h"]
        grad[:] = 0.0
        H[:] = 0.0
        for f in self.python_fields:
            if f.stiff:
                v, g, h = f.terms(mu)
                H += f.weight * h
            elif f.on_posture(self.hand, self.smooth):
                v, g = f.exact(self.robot, mu, ctx)
            else:
                v, g = f.map_value_and_gradient(cmap, mu, code, ctx,
                                                "paper" if a["paper"] else "exact")
            value += f.weight * v
            grad += f.weight * g
        self._python_value = value
        a["target"][:] = ctx.virtual_target
        flags = a["flags"]
        rot, start = ctx.target_rotation, ctx.start_rotation
        flags[0] = rot is not None
        if rot is not None:
            a["rotation"][:] = rot.reshape(-1)
        flags[1] = start is None
        if start is None:
            a["start_rotation"][0] = float(np.sum(ctx.start))
        else:
            a["start_rotation"][:] = start.reshape(-1)
        vp = ctx.virtual_posture
        flags[2] = vp is not None
        if vp is not None:
            a["posture"][:] = vp
        a["gain_dt"], a["damping"] = float(gain_dt), float(damping)
        a["has_previous"] = previous is not None
        if previous is not None:
            a["previous"][:] = previous
        return a

    def _tree(self) -> None:
        idx, d2 = self.cmap.nearest_tree(self.args["mu"] * self.metric)
        self.args["active"][:], self.args["d2"][:] = idx, d2
        self.args["bubble"][0] = 0.0  # the next step walks from these
        self.stats["tree"] += 1

    def run(self) -> None:
        """The kernel call on the prepared arguments (falls back to the KD-tree when the walk
        finds fewer than k elements)."""
        a = self.args
        for _ in range(2):
            kernels.planner_step(
                a["mu"], self.metric, self.graph[2], self.graph[0], self.graph[1],
                self.cmap.motor, self.affine, self.cmap.sensory, self.cmap.first_order,
                self.gscale, self.cmap.variance, self.graph[3], self.graph[4], a["walk"],
                self.k, WALK_FACTOR * self.k, self.cmap.walk_marks(), a["stamp"], a["active"],
                a["d2"], a["bubble"], a["sensed"], a["beta_s"], a["J_s"], a["paper"],
                a["weights"], a["target"], a["rotation"], a["start_rotation"], a["lower_f"],
                a["upper_f"], a["margin"], a["repulse"], a["posture"], a["static"], a["flags"],
                a["extra_grad"], a["extra_h"], a["gain_dt"], a["max_step"], a["lower"],
                a["upper"], a["smooth"], a["previous"], a["has_previous"], a["damping"],
                self.out_mu, self.out_applied, self.out_code, self.out_map, self.out)
            if self.out[3] == 1.0:
                return
            self.retry()

    def retry(self) -> None:
        """After a walk that found fewer than k elements: the KD-tree's k nearest instead."""
        self._tree()
        self.args["walk"] = False

    def finish(self) -> tuple[np.ndarray, float, np.ndarray, float]:
        """(new mu, potential, applied step, new damping) of the step just run."""
        a = self.args
        if a["walk"]:
            self.stats["walk"] += 1
            self.stats["walks"] += self.out[2] > 0
            self.stats["visited"] += int(self.out[2])
        self._started = True
        return (self.out_mu.copy(), self._python_value + float(self.out[0]),
                self.out_applied.copy(), float(self.out[1]))

    def __call__(self, mu: np.ndarray, ctx: Context, gain_dt: float, damping: float,
                 previous: np.ndarray | None) -> tuple[np.ndarray, float, np.ndarray, float]:
        """One step at mu (N,): returns (new mu, potential, applied step, new damping)."""
        self.prepare(mu, ctx, gain_dt, damping, previous)
        self.run()
        return self.finish()


def step_many(steps: list[CompiledStep]) -> None:
    """Run the prepared steps of many descents on one map in one kernel call
    (:func:`cortical.kernels.planner_step_many`); each step's outputs land in its buffers as
    if :meth:`CompiledStep.run` had been called (walks that find fewer than k elements are
    rerun with the KD-tree's elements)."""
    first = steps[0]
    cmap = first.cmap
    args = [s.args for s in steps]
    statics, index, seen = [], [], {}
    for a in args:
        st = a["static"]
        if st.size == 0:
            index.append(-1)
            continue
        key = id(st)
        if key not in seen:
            seen[key] = len(statics)
            statics.append(st)
        index.append(seen[key])
    stacked = {}
    for name in _PER_DESCENT:
        if name == "static":
            continue
        stacked[name] = np.array([a[name] for a in args])
    statics_arr = np.array(statics) if statics else np.zeros((1, cmap.size))
    outs = [np.zeros((len(steps),) + s.shape) for s in
            (first.out_mu, first.out_applied, first.out_code, first.out_map, first.out)]
    kernels.planner_step_many(
        first.metric, first.graph[2], first.graph[0], first.graph[1], cmap.motor, first.affine,
        cmap.sensory, cmap.first_order, first.gscale, cmap.variance, first.graph[3],
        first.graph[4], first.k,
        WALK_FACTOR * first.k, cmap.walk_marks(), statics_arr,
        *[stacked[n] if n != "static" else np.array(index, np.int64) for n in _PER_DESCENT],
        *outs)
    for b, s in enumerate(steps):
        s.args["active"][:], s.args["d2"][:] = stacked["active"][b], stacked["d2"][b]
        s.args["bubble"][:] = stacked["bubble"][b]
        s.out_mu[:], s.out_applied[:], s.out_code[:], s.out_map[:], s.out[:] = (
            o[b] for o in outs)
        if s.out[3] != 1.0:
            s.retry()
            s.run()
