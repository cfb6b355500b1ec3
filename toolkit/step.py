"""The planner's compiled descent step: one call of :func:`cortical.kernels.planner_step`.

:class:`CompiledStep` packs, once per plan, the fields that have a compiled form (each field's
:meth:`cortical.fields.Field.pack`: target, parallelism, joint limits, repulsion, posture, the
obstacle clearance sampled once per scene) and keeps the buffers of the step and the descent's
own active bubble (the local activation: the walk over the lateral connections starts from the
last step's active elements). The float buffers are views on one array (``buffer``, laid out
as :data:`cortical.kernels.STEP_BUFFERS` says), so the kernel unboxes 20 arguments per call
rather than 45. Per step, Python does only what the kernel cannot: the sensed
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

_OUTPUTS = ("out_mu", "out_applied", "out_code", "out_map", "out")
# state: walk, stamp, gain dt, damping, has_previous; config: sensed, paper, margin, max_step,
# smooth, hand frame
WALK, STAMP, GAIN_DT, DAMPING, HAS_PREVIOUS = range(5)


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
        self.paper = gradient == "paper"
        # the sensed hand from its frame's Jacobian and placement, turned into observables in
        # the kernel (when no field in Python reads the sensed observables before it runs)
        self._frame = (hand == "sensed" and robot.senses_hand_frame
                       and not self.python_fields)
        # the per-descent arguments (cortical.kernels.planner_step), updated in place: the
        # float arrays are views on one buffer (kernels.STEP_BUFFERS)
        E = 2 + N + WALK_FACTOR * k * (N + 1)
        sizes = {"N": N, "S": S, "k": k, "E": E, "W": pack.weights.size, "R": pack.repulse.size,
                 "k+N": k + N, "S+SN": S + S * N}
        shapes = [(name, tuple(sizes.get(d, d) for d in shape))
                  for name, shape in kernels.STEP_BUFFERS]
        counts = [int(np.prod(shape)) for _, shape in shapes]
        self._shapes = shapes
        self.layout = np.r_[0, np.cumsum(counts)].astype(np.int64)
        # step_many's shared arrays and this step's row in them: ((buffers (B, F), active
        # (B, k), flags (B, 5), statics (G, M), static_index (B,)), row), or None
        self.batch = None
        self.stats = {"walk": 0, "walks": 0, "tree": 0, "visited": 0}
        self._kernel = None  # kernels.planner_step for these arguments' types (first run)
        self._bind(np.zeros(int(self.layout[-1])), np.zeros(k, np.int64), flags)
        views = self.args
        views["config"][:] = [hand == "sensed", self.paper, pack.margin, max_step, smooth,
                              self._frame]
        views["placement"][3, 3] = 1.0
        for name, value in (("weights", pack.weights), ("lower_f", pack.lower),
                            ("upper_f", pack.upper), ("repulse", pack.repulse),
                            ("lower", lower), ("upper", upper)):
            views[name][:] = value
        self.reset()

    def _bind(self, buffer: np.ndarray, active: np.ndarray, flags: np.ndarray) -> None:
        """Use ``buffer`` (F,) float64, ``active`` (k,) and ``flags`` (5,) int64 as the step's
        arrays (every view and the kernel's argument list on them)."""
        cmap, g, k = self.cmap, self.graph, self.k
        views = {name: buffer[a:b].reshape(shape) for (name, shape), a, b in
                 zip(self._shapes, self.layout[:-1], self.layout[1:], strict=True)}
        self.buffer = buffer
        self.mu = views["mu"]
        self.args = {**views, "active": active, "flags": flags, "static": self.pack.static}
        self.outputs = {n: views[n] for n in _OUTPUTS}
        self.out = self.outputs["out"]
        self._out_mu, self._out_applied = self.outputs["out_mu"], self.outputs["out_applied"]
        self.state = views["state"]
        # the kernel's whole argument list: the same objects at every step
        self._call = (self.metric, g[2], g[0], g[1], cmap.motor, self.affine, cmap.sensory,
                      cmap.first_order, self.gscale, cmap.variance, g[3], g[4], k,
                      WALK_FACTOR * k, cmap.walk_marks(), buffer, self.layout, active, flags,
                      self.pack.static)
        # the buffers prepare() fills at every step (the rotations as (3, 3) views)
        self._frame_buffers = (views["J6"], views["placement"])
        self._beta_s, self._J_s, self._target = views["beta_s"], views["J_s"], views["target"]
        self._rotation = views["rotation"].reshape(3, 3)
        self._start_rotation = views["start_rotation"].reshape(3, 3)
        self._posture, self._previous, self._flags = views["posture"], views["previous"], flags

    def reset(self) -> None:
        """Forget the active bubble (a new descent starts with a KD-tree query), so a plan does
        not depend on what was planned before it."""
        self._started = False  # args["active"] holds the last step's k nearest
        self.args["bubble"][0] = 0.0
        self._python_value = 0.0
        self._start_seen = self._start_mu = ()  # no start rotation written yet

    # ------------------------------------------------------------------ one step in 3 parts
    def prepare(self, mu: np.ndarray, ctx: Context, gain_dt: float, damping: float,
                previous: np.ndarray | None) -> None:
        """Fill the kernel's per-descent arguments for a step at mu (N,); ``ctx`` is the step
        state (its sensed observables are filled here with the hand sensed)."""
        a = self.args
        state = self.state
        self.mu[:] = mu
        if self._frame:  # the kernel makes the observables (into beta_s, J_s)
            self.robot.hand_frame(mu, self._frame_buffers)
            ctx.sensed, ctx.sensed_jacobian = self._beta_s, self._J_s
        elif self.hand == "sensed":
            beta, J = self.robot.observe_jacobian(mu)
            ctx.sensed, ctx.sensed_jacobian = beta, J
            self._beta_s[:] = beta
            self._J_s[:] = J
        code = None
        if self._needs_code:
            code = self.cmap.population_code(mu)
            a["active"][:] = code.index[0]
            a["d2"][:] = ((self.cmap.scaled[a["active"]] - mu * self.metric) ** 2).sum(-1)
            state[WALK] = 0.0
        elif self.walks and self._started:
            state[WALK] = 1.0
            state[STAMP] = self.cmap.next_stamp()
        else:
            self._tree()
        if self.python_fields:
            self._python_terms(mu, ctx, code)
        self._target[:] = ctx.virtual_target
        flags = self._flags
        rot, start = ctx.target_rotation, ctx.start_rotation
        if rot is not None:
            flags[0] = 1
            self._rotation[:] = rot
        else:
            flags[0] = 0
        if start is not self._start_seen or ctx.start is not self._start_mu:
            self._start_seen, self._start_mu = start, ctx.start  # the same within a descent
            if start is None:
                flags[1] = 1
                a["start_rotation"][0] = float(np.sum(ctx.start))
            else:
                flags[1] = 0
                self._start_rotation[:] = start
        vp = ctx.virtual_posture
        if vp is not None:
            flags[2] = 1
            self._posture[:] = vp
        else:
            flags[2] = 0
        state[GAIN_DT] = gain_dt
        state[DAMPING] = damping
        if previous is not None:
            state[HAS_PREVIOUS] = 1.0
            self._previous[:] = previous
        else:
            state[HAS_PREVIOUS] = 0.0

    def _python_terms(self, mu: np.ndarray, ctx: Context, code) -> None:
        """The terms of the fields without a compiled form, into the kernel's extra_grad and
        extra_h (their value is added to the kernel's in :meth:`finish`)."""
        a = self.args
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
                v, g = f.map_value_and_gradient(self.cmap, mu, code, ctx,
                                                "paper" if self.paper else "exact")
            value += f.weight * v
            grad += f.weight * g
        self._python_value = value

    def _tree(self) -> None:
        # one exact k-nearest query (the plan's first step, a failed walk): the numpy step's
        # warm-started query (CorticalMap.nearest_tree) asks for many more elements
        idx, d2 = self.cmap.nearest_exact(self.mu * self.metric)
        order = np.lexsort((idx, d2))  # canonical: by distance, ties by index
        self.args["active"][:], self.args["d2"][:] = idx[order], d2[order]
        self.args["bubble"][0] = 0.0  # the next step walks from these
        self.state[WALK] = 0.0
        self.stats["tree"] += 1

    def run(self) -> None:
        """The kernel call on the prepared arguments (falls back to the KD-tree when the walk
        finds fewer than k elements)."""
        if self._kernel is None:
            self._kernel = kernels.entry(kernels.planner_step, self._call)
        self._kernel(*self._call)
        if self.out[3] != 1.0:
            self.retry()
            self._kernel(*self._call)

    def retry(self) -> None:
        """After a walk that found fewer than k elements: the KD-tree's k nearest instead."""
        self._tree()

    def finish(self) -> tuple[np.ndarray, float, np.ndarray, float]:
        """(new mu, potential, applied step, new damping) of the step just run."""
        value, damping, visited, _ = self.out.tolist()
        if self.state[WALK]:
            stats = self.stats
            stats["walk"] += 1
            if visited > 0:
                stats["walks"] += 1
                stats["visited"] += int(visited)
        self._started = True
        return (self._out_mu.copy(), self._python_value + value, self._out_applied.copy(),
                damping)

    @property
    def walked(self) -> bool:
        """Whether the last step's k nearest came from the local activation (not the
        KD-tree)."""
        return bool(self.state[WALK])


def _batch(steps: list[CompiledStep]) -> None:
    """Move the steps' arrays into rows of shared (B, ...) arrays (their content kept), so
    :func:`step_many` runs them in place with nothing to stack or copy back."""
    buffers = np.array([s.buffer for s in steps])
    active = np.array([s.args["active"] for s in steps])
    flags = np.array([s.args["flags"] for s in steps])
    statics, index, seen = [], [], {}
    for s in steps:
        st = s.args["static"]
        if st.size == 0:
            index.append(-1)
            continue
        if id(st) not in seen:
            seen[id(st)] = len(statics)
            statics.append(st)
        index.append(seen[id(st)])
    shared = (buffers, active, flags,
              np.array(statics) if statics else np.zeros((1, steps[0].cmap.size)),
              np.array(index, np.int64))
    for row, s in enumerate(steps):
        s._bind(buffers[row], active[row], flags[row])
        s.batch = (shared, row)


def step_many(steps: list[CompiledStep]) -> None:
    """Run the prepared steps of many descents on one map in one kernel call
    (:func:`cortical.kernels.planner_step_many`); each step's outputs land in its buffers as
    if :meth:`CompiledStep.run` had been called (walks that find fewer than k elements are
    rerun with the KD-tree's elements). The first call moves the steps' arrays into rows of
    shared arrays (the kernel works on them in place); later calls on any subset of them (the
    descents still running) pass the rows."""
    first = steps[0]
    if first.batch is None or any(s.batch is None or s.batch[0] is not first.batch[0]
                                  for s in steps):
        _batch(steps)
    (buffers, active, flags, statics, index), _ = first.batch
    rows = np.array([s.batch[1] for s in steps], np.int64)
    kernels.planner_step_many(*first._call[:15], statics, index, buffers, first.layout, active,
                              flags, rows)
    for s in steps:
        if s.out[3] != 1.0:
            s.retry()
            s.run()
