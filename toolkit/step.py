"""The planner's compiled descent: a target's steps in one call of
:func:`cortical.kernels.descent_run`, or one call of :func:`cortical.kernels.planner_step` per
step.

:class:`CompiledStep` packs, once per plan, the fields that have a compiled form (each field's
:meth:`cortical.fields.Field.pack`: target, parallelism, joint limits, repulsion, posture, the
obstacle clearance sampled once per scene) and keeps the buffers of the step and the descent's
own active bubble (the local activation: the walk over the lateral connections starts from the
last step's active elements). The float buffers are views on one array (``buffer``, laid out
as :data:`cortical.kernels.STEP_BUFFERS` says), so the kernel unboxes 20 arguments per call
rather than 45. The sensed hand (the robot's proprioception) comes from the compiled joint
chain (:attr:`cortical.robot.Robot.hand_chain`, checked against Pinocchio's frame to 1e-12)
where it applies, else from Pinocchio. The result equals the numpy step
(:meth:`cortical.descent.GradientDescent.step` with ``compiled: false``) to rounding.

:meth:`CompiledStep.run_segment` runs all the steps of one target in one call (the same
:func:`cortical.kernels.planner_step` at each step, the virtual target given as arrays, the
descent's stopping rules in the kernel) when every field has a compiled form or a quiet rule
the kernel checks (:meth:`cortical.fields.Field.quiet_gate`: the self-collision and primitive
sphere-obstacle fields, whose terms Python adds only at the steps where the rule fails), and
the hand is the map's or sensed on the chain. Python runs only there, where a walk fails (the
KD-tree fallback), and between targets. Otherwise the planner calls :meth:`CompiledStep.prepare`,
:meth:`CompiledStep.run` and :meth:`CompiledStep.finish` at each step, Python adding the
terms of the fields without a compiled form.

:func:`step_many` runs the steps of many descents on one map in one kernel call
(:func:`cortical.kernels.planner_step_many`), with the same arithmetic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import kernels
from .fields import Context, Field, FieldPack
from .map import WALK_FACTOR, CorticalMap

__all__ = ["CompiledStep", "Segment", "SegmentRun", "compiles", "step_many"]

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
        chain: the sensed hand's :class:`cortical.chain.HandChain`, or None (the map's hand,
            or Pinocchio's frame).
        runs: whether :meth:`run_segment` applies (every field compiled or with a quiet
            rule, the hand the map's or on the chain).
        stats: {"walk": steps whose k nearest came from the local activation (the last walk's
            bubble or a new walk), "walks": new walks among them, "tree": steps that queried
            the KD-tree, "visited": elements the walks looked at, "python": steps whose
            Python fields' terms were computed}.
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
        # the kernel (when no field in Python reads the sensed observables before it runs:
        # the stiff fields read the posture only), the frame on the compiled joint chain
        # (robot.hand_chain: Pinocchio's to 1e-12) when it applies, else Pinocchio's
        self._frame = (hand == "sensed" and robot.senses_hand_frame
                       and all(f.stiff for f in self.python_fields))
        self.chain = robot.hand_chain if self._frame else None
        # the compiled descent run (run_segment): every field compiled, or one stiff field in
        # Python with a quiet rule the kernel checks (the self-collision field); the hand the
        # map's or sensed on the chain
        rules = [f.quiet_gate() if f.stiff else None for f in self.python_fields]
        self._gate = _gate_args(rules) if self.python_fields else _NO_GATE
        self.runs = self._gate is not None and (hand == "map" or self.chain is not None)
        J = 1 if self.chain is None else self.chain.arrays[0].shape[0]
        self._chain_scratch = (np.empty((J, 3, 3)), np.empty((J, 3)))
        # the hand chain the descent run senses the hand on (a stand-in when it does not)
        self._hand_chain = kernels.HandChain(
            *(_NO_CHAIN if self.chain is None else
              (*self.chain.arrays, self.chain.joint, self.chain.rotation,
               self.chain.translation)),
            *self._chain_scratch)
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
        self.stats = {"walk": 0, "walks": 0, "tree": 0, "visited": 0, "python": 0}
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
        # the same, named, and the buffer's parts the descent run reads (kernels.descent_run)
        self._map_arrays = kernels.MapArrays(*self._call[:15])
        self._step_arrays = kernels.StepArrays(*self._call[15:])
        flat = {name: buffer[a:b] for (name, _), a, b in
                zip(self._shapes, self.layout[:-1], self.layout[1:], strict=True)}
        self._views = kernels.StepViews(
            **{name: views[name] if name in ("J6", "placement") else flat[name]
               for name in kernels.StepViews._fields})
        # the buffers prepare() fills at every step (the rotations as (3, 3) views)
        self._frame_buffers = (views["J6"], views["placement"])
        self._chain_call = None  # the compiled chain_frame on these buffers (first use)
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
            if self.chain is not None:
                self._sense_on_chain()
            else:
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
        rot = ctx.target_rotation
        if rot is not None:
            flags[0] = 1
            self._rotation[:] = rot
        else:
            flags[0] = 0
        self._set_start(ctx)
        vp = ctx.virtual_posture
        if vp is not None:
            flags[2] = 1
            self._posture[:] = vp
        else:
            flags[2] = 0
        self._set_gain(gain_dt, damping, previous)

    def _set_gain(self, gain_dt: float, damping: float, previous: np.ndarray | None) -> None:
        """The gain control's state for the next step: gain dt, damping and the previous
        step (N,) or None."""
        state = self.state
        state[GAIN_DT] = gain_dt
        state[DAMPING] = damping
        if previous is not None:
            state[HAS_PREVIOUS] = 1.0
            self._previous[:] = previous
        else:
            state[HAS_PREVIOUS] = 0.0

    def _sense_on_chain(self) -> None:
        """The hand frame at self.mu on the chain (:func:`cortical.kernels.chain_frame`), into
        the J6 and placement buffers: what the compiled run computes in its kernel."""
        call = self._chain_call
        if call is None:
            c = self.chain
            args = (self.mu, *c.arrays, c.joint, c.rotation, c.translation,
                    *self._chain_scratch, *self._frame_buffers)
            call = self._chain_call = (kernels.entry(kernels.chain_frame, args), args)
        call[0](*call[1])

    def _set_start(self, ctx: Context) -> None:
        """The parallelism field's start (the initial hand rotation, or for the planar field
        the initial sum of joint angles), written when it changes (once per descent)."""
        start = ctx.start_rotation
        if start is not self._start_seen or ctx.start is not self._start_mu:
            self._start_seen, self._start_mu = start, ctx.start  # the same within a descent
            if start is None:
                self._flags[1] = 1
                self.args["start_rotation"][0] = float(np.sum(ctx.start))
            else:
                self._flags[1] = 0
                self._start_rotation[:] = start

    # ------------------------------------------------------------------ a run of steps
    def run_segment(self, mu: np.ndarray, ctx: Context, gain_dt: float, damping: float,
                    previous: np.ndarray | None, segment: Segment) -> SegmentRun:
        """The steps of one target's descent in one kernel call
        (:func:`cortical.kernels.descent_run`; only when :attr:`runs`): from posture mu (N,)
        with the gain control's state (damping, previous step or None), through
        ``segment``'s virtual targets, until its stopping rules end it. The same steps as
        :meth:`prepare`, :meth:`run` and :meth:`finish` at each step, with the hand sensed on
        the chain (:attr:`cortical.robot.Robot.hand_chain`, Pinocchio's frame to 1e-12)."""
        n = segment.targets.shape[0]
        N = mu.shape[0]
        self.mu[:] = mu
        self._set_start(ctx)
        self._set_gain(gain_dt, damping, previous)
        state = self.state
        walk_first = self.walks and self._started
        if not walk_first:
            self._tree()
        out_mu, out_value, out_time = np.empty((n, N)), np.empty(n), np.empty(n)
        errors = np.empty(max(n - segment.n_move, 0))
        stats = np.zeros(3, np.int64)
        stamp = self.cmap.reserve_stamps(n) if self.walks else 0
        seg = kernels.RunSegment(
            segment.targets, segment.rotations, segment.has_rotation, segment.postures,
            segment.has_posture, segment.n_move, self.walks, stamp, segment.dt, segment.settle,
            segment.on_target, segment.goal, segment.goal_rotation, segment.tolerance,
            segment.orientation_tolerance, segment.stall)
        res = kernels.RunOutputs(errors, out_mu, out_value, out_time, stats)
        config = self.args["config"]
        config[5] = float(self.chain is not None)  # the hand sensed on the chain, in the kernel
        first, clock = 0, segment.time
        extra_at, extra_value = -1, 0.0
        while True:
            nxt, status = kernels.descent_run(
                self._map_arrays, self._step_arrays, self._views, self._hand_chain, seg,
                self._gate, res, first, walk_first, clock, extra_at, extra_value)
            if status == 0:
                break
            if status == 1:  # the walk failed at step nxt (self.mu): the KD-tree's k nearest
                self._tree()
                walk_first = False
            else:  # the quiet rule failed at step nxt: the field's terms, from Python
                self._python_terms(self.mu.copy(), ctx, None)
                extra_at, extra_value = nxt, self._python_value
                walk_first = walk_first if nxt == first else True
            first = nxt
            clock = out_time[nxt - 1] if nxt > 0 else segment.time
        config[5] = float(self._frame)
        st = self.stats
        st["walk"] += int(stats[0])
        st["walks"] += int(stats[1])
        st["visited"] += int(stats[2])
        if nxt > 0:
            self._started = True
        return SegmentRun(nxt, out_mu[:nxt], out_value[:nxt], out_time[:nxt],
                          float(state[DAMPING]),
                          self._previous.copy() if state[HAS_PREVIOUS] else None)

    def _python_terms(self, mu: np.ndarray, ctx: Context, code) -> None:
        """The terms of the fields without a compiled form, into the kernel's extra_grad and
        extra_h (their value is added to the kernel's in :meth:`finish`)."""
        a = self.args
        self.stats["python"] += 1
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


@dataclass(frozen=True)
class Segment:
    """One target's stretch of the descent for :meth:`CompiledStep.run_segment`.

    Attributes:
        targets: (n, 3) the virtual target at each of the n steps at most [m];
        rotations: (n, 9) its rotation (row-major) where has_rotation (n,) int64 is 1;
        postures: (n, N) the posture field's posture where has_posture (n,) int64 is 1;
        n_move: the steps of the move (the hold follows); dt [s]; time: the descent's clock
            before the first step [s]; settle [rad]: the hold ends when the largest joint step
            is below it; on_target: the hold also ends on the target (the hand's error in
            tolerances <= 1) or when that error stalls over ``stall`` steps; goal (3,) [m],
            goal_rotation (3, 3) (NaN: none), tolerance [m], orientation_tolerance [rad].
    """

    targets: np.ndarray
    rotations: np.ndarray
    has_rotation: np.ndarray
    postures: np.ndarray
    has_posture: np.ndarray
    n_move: int
    dt: float
    time: float
    settle: float
    on_target: bool
    goal: np.ndarray
    goal_rotation: np.ndarray
    tolerance: float
    orientation_tolerance: float
    stall: int


@dataclass(frozen=True)
class SegmentRun:
    """What :meth:`CompiledStep.run_segment` did: ``steps`` steps, their postures (steps, N)
    [rad], potentials (steps,) and times (steps,) [s], and the gain control's state after them
    (damping, previous step (N,) or None)."""

    steps: int
    postures: np.ndarray
    potentials: np.ndarray
    times: np.ndarray
    damping: float
    previous: np.ndarray | None


# the chain arrays of kernels.HandChain when the hand is not sensed on a chain
_NO_CHAIN = (np.zeros(1, np.int64), np.eye(3)[None], np.zeros((1, 3)), np.zeros(1, np.bool_),
             np.zeros((1, 3)), np.full(1, -1, np.int64), np.zeros(1), 0, np.eye(3), np.zeros(3))


def _frozen(a, dtype) -> np.ndarray:
    """A read-only contiguous copy of ``a`` (the kernel's arguments keep one type)."""
    out = np.array(a, dtype)
    out.setflags(write=False)
    return out


def _gate_args(rules: list) -> kernels.QuietGates | None:
    """The quiet rules of :func:`cortical.kernels.descent_run` (:class:`cortical.kernels.
    QuietGates`: the cover's chain, spheres and self pairs, the primitive obstacles, the
    reaches and the scratch arrays) for
    the Python fields' rules (:meth:`cortical.fields.Field.quiet_gate`), or None when a field
    has none, two rules of a kind or two covers meet (then the descent steps in Python)."""
    if any(r is None for r in rules) or len({id(r[1]) for r in rules}) != 1:
        return None
    kinds = [r[0] for r in rules]
    if len(set(kinds)) != len(kinds):
        return None
    cover = rules[0][1]
    by = {r[0]: r for r in rules}
    J = cover._kin[0].shape[0]
    pairs = _frozen(np.reshape(cover.self_pairs, (-1, 2)), np.int64)
    self_rule, scene_rule = by.get("self"), by.get("scene")
    prims = scene_rule[3] if scene_rule is not None else (
        _NO_GATE.kinds, _NO_GATE.shape, _NO_GATE.obstacle_rotation, _NO_GATE.obstacle_position)
    return kernels.QuietGates(self_rule is not None, scene_rule is not None, *cover._kin,
            _frozen(cover.joint, np.int64), _frozen(cover.local, float),
            _frozen(cover.radius, float), pairs, float(self_rule[2]) if self_rule else 0.0,
            *(np.array(a) for a in prims),
            float(scene_rule[2]) if scene_rule else 0.0, np.empty((J, 3, 3)), np.empty((J, 3)),
            np.empty((1, cover.size, 3)), np.empty(len(pairs)),
            np.empty((1, cover.size, len(prims[0]))))


# the quiet rules' arguments without any (never checked)
_NO_GATE = kernels.QuietGates(
    False, False, *_NO_CHAIN[:7], np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(0),
    np.zeros((0, 2), np.int64), 0.0, np.zeros(0, np.int64), np.zeros((0, 3)),
    np.zeros((0, 3, 3)), np.zeros((0, 3)), 0.0, np.empty((1, 3, 3)), np.empty((1, 3)),
    np.empty((1, 0, 3)), np.empty(0), np.empty((1, 0, 0)))
# read-only as the real chains and covers are, so the kernel has one compiled form for all
for _a in (*_NO_CHAIN, _NO_GATE.sphere_joint, _NO_GATE.sphere_local, _NO_GATE.sphere_radius,
           _NO_GATE.pairs):
    if isinstance(_a, np.ndarray):
        _a.setflags(write=False)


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
