"""The shape-control loop of a ``[control]`` scene (docs/control.md, thesis §3.4, §4.2.2).

One velocity-form PID (:class:`structure.control.shape_control.VelocityPID`) per top cell.
Its control variable ``u_j`` [kg] is the gas moved into top cell ``j`` from the cell under
it (``+u_j`` into the top cell, ``−u_j`` from the one below, through
:attr:`structure.cells.array.CellArray.control_gas`: mass-conserving pair by pair).

The error (``control_error``) is the z-distance of each top cell's top-face centre to the
target surface, ``e_j = z_target(x_j, y_j) − z_j``, in a frame with its origin at the dish
centre (thesis Fig. 3-33; :func:`structure.control.shape_control.dish_centre`).

What each PID is fed — the local curvature error
------------------------------------------------
Moving gas from a top cell to the one below shortens that cell's top edges
and lengthens its bottom ones: it bends the sheet *at that cell*.  A cell's
height relative to the dish centre is the sum of the bending of every cell
between it and the centre, so the sensitivity of the height errors to the
actions, ``∂e/∂u``, is far from diagonal: on the 9×9×2 dish its eigenvalues
have both signs (79 negative, the local "a cell bulges when its top grows";
2 positive, the global "the rim drops when all tops grow"), and no PID fed its
own height error converges for either sign of the gain (a linearised run with
the best gain stalls at 0.106 of the initial RMS error; docs/control.md).  The
bending a cell's actuator controls is seen in the *discrete curvature* of the
error map, so each PID is fed

    s_j = Σ_{k ∈ N(j)} (e_j − e_k)      [m]

over the (up to four) edge neighbours ``N(j)`` of top cell ``j`` — the negative graph
Laplacian of the height-error map, zero when the surface matches the target up to the rigid
offset fixed by the origin.  The sensitivity ``∂s/∂u`` has eigenvalues of one sign (real
parts in [0, 0.37]·g on the 9×9×2 dish), and the loop converges with the thesis's gains.

Units of the gains.  The PID works in normalised units: ``s`` over the
plane-section estimate ``g`` of its sensitivity and the action in kg,

    u_j = PID(s_j) / g,     g = 2 L / (3 m₀)    [m kg⁻¹],

with ``L`` the cell edge and ``m₀`` the inflated gas mass of a cell.  (Moving ``δ`` kg from
top to bottom changes the radii by ∓δ/(3 m₀), the two layers' strains by 2δ/(3 m₀), the
bending angle per cell by δ/(3 m₀) — half the strain difference, the fold estimate of
docs/control.md — and the discrete Laplacian of a surface of that curvature by
2 L δ/(3 m₀).)  So ``Kp = 0.5`` moves, per control period, half the gas that the plane-section
estimate says would remove the curvature error; ``Ki`` and ``Kd`` are the integral and
derivative times in seconds (see :mod:`structure.control.shape_control`).

Actions are limited so that no cell is drained: ``−m_top ≤ u_j ≤ m_below`` (the schedule's
gas of the two cells), with the PID's state clamped to the limit (velocity-form
anti-windup).

Settling.  Each control cycle ``n`` measures the error at ``t_n = n τ``, updates the PIDs
and then lets the structure respond until ``t_{n+1}``: ``settle = "static"`` solves for
equilibrium (:func:`structure.solvers.static.solve_static`, fast); ``"dynamic"`` integrates
the equation of motion over the period with generalised-α (faithful: the gas step excites
vibrations that the next measurement sees).  The loop starts from the inflated flat sheet
settled statically.  Without ``period`` (static settling only) τ = :data:`DEFAULT_PERIOD`.

The optical law (``law = "optical_least_squares"``)
---------------------------------------------------
Sun sensors on the top faces measure their normals; the residual is their tilt from the
normals that send the face-centre rays through the focus (the paraboloid's f, or R/2 for a
sphere, above the dish centre; :func:`structure.control.shape_control.tilt_residual`).  The
sensitivity ``J = ∂r/∂u`` is taken by one-sided differences through the static solver (one
solve per top cell, a transfer of :data:`FD_STEP` of a cell's gas, backward where a forward
step would drain a cell), at the first cycle and again whenever a transfer has moved by
more than :data:`RELINEARISE` of a cell's gas since (the tilts are nonlinear in the gas: a
sensitivity kept from the flat sheet diverges after four cycles on ``paraboloid_fd066``;
docs/control.md); each cycle adds the regularised least-squares step of
:class:`structure.control.shape_control.Controllability` (ρ =
:data:`structure.control.shape_control.DEFAULT_REGULARISATION`) to the transfers and clips
them to the same gas limits as the PID.  The extreme singular values of the last ``J`` go
into the run's statistics.

Dataset: one sample per cycle, at the cycle time ``n τ`` (``cycles + 1`` samples, the last
after the last action): ``control_error`` and ``control_action`` (per cell; NaN error for
cells that are not top cells), the error as a percentage of the initial range, node
positions, gas and the optics of :mod:`missions.output.optics`."""

from __future__ import annotations

import dataclasses
import time as _time
from typing import TYPE_CHECKING

import numpy as np

from missions.output.optics import focus_distances, top_surface_optics
from missions.scenario.sections import ControlSection
from missions.simulate.build import alpha_settings, build_structure
from missions.simulate.simulation import (
    Attributes,
    OnProgress,
    Recorder,
    Variables,
    ignore_progress,
    static_structure_variables,
)
from structure.control.optics import ideal_facet_normals
from structure.control.shape_control import (
    DEFAULT_REGULARISATION,
    Controllability,
    FloatArray,
    Target,
    VelocityPID,
    control_error,
    dish_centre,
    error_percent_of_initial_range,
    finite_difference_sensitivity,
    paraboloid_target,
    sphere_target,
    tilt_residual,
)
from structure.errors import IntegrationFailed
from structure.geometry.faces import face_centres, face_normals
from structure.mechanics.model import State
from structure.solvers.generalized_alpha import GeneralizedAlpha
from structure.solvers.static import solve_static

if TYPE_CHECKING:
    from missions.scenario.loading import Scene
    from structure.mechanics.beams import SectionProperties

#: Control period τ [s] of a statically settled loop without ``control.period``.  A static
#: plant has no time scale; 1 s makes the thesis's ``Ki = 0.5``, ``Kd = 0.1`` (integral and
#: derivative times in s) the ratios τ/Ti = 2, Td/τ = 0.1.
DEFAULT_PERIOD = 1.0

#: Finite-difference step of the optical law's sensitivity, as a fraction of a cell's
#: inflated gas (halving it changes the sensitivity by 5e-4 on a 5 x 5 x 2 dish;
#: docs/control.md).
FD_STEP = 1e-3

#: Largest change of a transfer since the last sensitivity, as a fraction of a cell's
#: inflated gas, beyond which the optical law recomputes the sensitivity.
RELINEARISE = 0.02

#: Newton tolerance of each static settle: corrections below 1e-7 of the largest edge
#: (0.03 µm on 30 cm cells), far below the millimetre errors the loop resolves.
STATIC_TOL = 1e-7


@dataclasses.dataclass(frozen=True)
class TargetGeometry:
    """The target of a ``[control]`` table, resolved once from ``control.target``.

    ``surface`` is ``z(x, y)`` [m] (sphere Eq. 3-47, paraboloid Eq. 4-1); ``normal_focus``
    [m] where its normals meet: the sphere's centre R, or 2f for a paraboloid (its paraxial
    normals cross the axis at 2f); ``optical_focus`` [m] the height above the dish centre
    that the optical law aims the face-centre rays at: the paraboloid's f, or the paraxial
    focus R/2 of a sphere.
    """

    surface: Target
    normal_focus: float
    optical_focus: float

    @classmethod
    def of(cls, control: ControlSection) -> TargetGeometry:
        """The geometry of ``control.target`` of size ``control.radius`` (sphere) or
        ``control.focal_length`` (paraboloid), the one the scene's validation requires."""
        if control.target == "sphere" and control.radius is not None:
            radius = control.radius
            return cls(sphere_target(radius), radius, radius / 2.0)
        if control.target == "paraboloid" and control.focal_length is not None:
            f = control.focal_length
            return cls(paraboloid_target(f), 2.0 * f, f)
        raise ValueError(f"control target {control.target!r} without its size")


def neighbour_difference_matrix(nx: int, ny: int) -> FloatArray:
    """``D`` (c, c) with ``(D e)_j = Σ_{k ∈ N(j)} (e_j − e_k)`` over the edge neighbours of
    cell ``j = i + nx·jj`` in an nx × ny layer (the negative graph Laplacian)."""
    n = nx * ny
    D = np.zeros((n, n))
    for c in range(n):
        i, j = c % nx, c // nx
        for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            if 0 <= i + di < nx and 0 <= j + dj < ny:
                D[c, c] += 1.0
                D[c, (i + di) + nx * (j + dj)] -= 1.0
    return D


class ControlSimulation:
    """The control loop of a ``[control]`` scene; the runner's simulation interface.

    ``static_tolerance`` is the Newton tolerance of the static settles (relative to the
    largest edge; default :data:`STATIC_TOL`): the accuracy study's knob for static settling,
    which ``solver.tolerance`` does not reach (docs/accuracy.md, "Control scenes")."""

    def __init__(self, scene: Scene, static_tolerance: float = STATIC_TOL) -> None:
        if scene.control is None:
            raise ValueError(f"scene {scene.name!r} has no [control] section")
        self.scene = scene
        self.static_tolerance = float(static_tolerance)
        self.control = c = scene.control
        self.structure = st = build_structure(scene)
        lattice = st.lattice
        nx, ny, nz = lattice.shape
        layer = nx * ny
        self.top = np.arange((nz - 1) * layer, nz * layer)
        self.below = self.top - layer
        faces = lattice.faces_on("+z")
        self.top_faces = lattice.face_nodes[faces[np.argsort(lattice.face_cell[faces])]]
        target = TargetGeometry.of(c)
        self.target = target.surface
        self.period = c.period if c.period is not None else DEFAULT_PERIOD
        self.settle, self.law, g = c.settle, c.law, c.gains
        self.pid = VelocityPID(g.kp, g.ki, g.kd, self.period, self.top.size)
        self.focus_height = target.optical_focus
        self.controllability: Controllability | None = None
        self.u = np.zeros(self.top.size)
        self._u_linear = self.u
        self.linearisations = 0
        self.neighbours = neighbour_difference_matrix(nx, ny)
        #: Inflated gas mass m₀ of a cell [kg]: the scale of the transfers.
        self.inflated_gas = inflated = float(np.max(scene.structure.inflated_gas_mass))
        #: Plane-section sensitivity g = 2 L / (3 m₀) [m kg⁻¹] of the curvature signal.
        self.sensitivity = 2.0 * lattice.edge_length / (3.0 * inflated)
        self.distances = focus_distances(2.0 * target.normal_focus)
        self.static_iterations = 0
        self.cycles_done = 0
        #: The sections of the last equilibrium, where a settle's load steps start.
        self._before: SectionProperties | None = None
        self.integrator: GeneralizedAlpha | None = None
        #: The height errors of the first cycle [m]: the scale of ``control_error_percent``.
        self.e0: FloatArray | None = None
        #: perf_counter() at the start of :meth:`run` (s): the samples' ``wall_time`` origin.
        self._started = 0.0
        #: The control law's action ``act(t, state, e) -> u`` [kg] on the height errors ``e``
        #: [m] of the equilibrium ``state``, chosen once from ``law`` (also flown in orbit).
        self.act = {"pid": self._act_pid, "optical_least_squares": self._act_optical}[self.law]
        #: The Sun's direction in the body frame, along which the optical law's ideal
        #: normals reflect (+z; the heliotropic study tilts it, docs/control.md).
        self.sun_axis = np.array([0.0, 0.0, 1.0])
        #: How a cycle settles ``(t_next, state) -> state``, chosen once from ``settle``.
        self._settle = {"static": self.equilibrium, "dynamic": self._settle_dynamic}[self.settle]

    # -- the runner's interface --------------------------------------------------------
    def static_variables(self) -> Variables:
        return {**static_structure_variables(self.structure), "focus_distance": self.distances}

    def solver_settings(self) -> Attributes:
        c = self.control
        out = {"integrator": "static" if self.settle == "static" else "generalized-alpha",
               "control": ("velocity PID on the local curvature error" if self.law == "pid"
                           else "regularised least squares on the sensed facet tilts"),
               "law": self.law, "settle": self.settle,
               "period_s": self.period, "cycles": c.cycles, "gains": dataclasses.asdict(c.gains),
               "sensitivity_m_per_kg": self.sensitivity,
               "regularisation": DEFAULT_REGULARISATION, "relinearise": RELINEARISE,
               "formulation": self.structure.model.formulation.name}
        if self.settle == "dynamic":
            s = alpha_settings(self.scene)
            out.update(rho_inf=s.rho_inf, adaptive=s.adaptive, step_s=s.step,
                       tolerance_m=s.tolerance)
        return out

    def statistics(self) -> Attributes:
        out: Attributes = {"cycles": self.cycles_done, "static_newton_iterations": self.static_iterations}
        if self.controllability is not None:
            s = self.controllability.singular_values
            out.update(sensitivities=self.linearisations,
                       tilt_singular_value_max_rad_per_kg=float(s[0]),
                       tilt_singular_value_min_rad_per_kg=float(s[-1]))
        if self.integrator is not None:
            st = self.integrator.stats
            out.update(steps=st.steps, rejected_steps=st.rejected,
                       newton_iterations=st.newton_iterations, factorizations=st.factorizations)
        return out

    # -- pieces ---------------------------------------------------------------------
    def errors(self, x: FloatArray) -> FloatArray:
        """Height errors e (top cells,) [m] of node positions ``x``."""
        centres = self.structure.cells.top_face_centres(x)
        return control_error(centres, dish_centre(centres), self.target)

    def tilts(self, x: FloatArray) -> FloatArray:
        """Tilt residual (2 × top cells,) [rad] of the top faces at node positions ``x``."""
        centres = face_centres(x, self.top_faces)
        normals = face_normals(x, self.top_faces, towards=(0.0, 0.0, 1.0))
        focus = dish_centre(centres) + np.array([0.0, 0.0, self.focus_height])
        return tilt_residual(normals, ideal_facet_normals(centres, focus, self.sun_axis))

    def tilt_sensitivity(self, t: float, state: State, u: FloatArray) -> FloatArray:
        """∂(tilt residual)/∂u (2c, c) [rad kg⁻¹] at the equilibrium ``state`` with transfers
        ``u``, by one-sided differences (module docstring); ``u`` is re-applied after."""
        self._before = self.structure.model.sections(t)     # the sections in equilibrium

        def response(v: FloatArray) -> FloatArray:
            self.apply(v)
            return self.tilts(self.equilibrium(t, state).x)
        h = FD_STEP * self.inflated_gas
        J = finite_difference_sensitivity(response, u, h, backward=u + h > self._limits(t)[1])
        self.apply(u)
        return J

    def equilibrium(self, t: float, state: State) -> State:
        """Equilibrium at ``t`` from ``state``; when Newton does not converge in one step
        from the last equilibrium, the change of sections since it is applied in 4, then
        16 load steps (a large control action can carry the shape far)."""
        model = self.structure.model
        for increments in (1, 4, 16):
            try:
                result = solve_static(model, t, state, tol=self.static_tolerance, increments=increments,
                                      start_sections=self._before if increments > 1 else None)
                break
            except IntegrationFailed:
                if increments == 16 or self._before is None:
                    raise
        self.static_iterations += result.iterations
        return result.state

    def apply(self, u: FloatArray) -> None:
        """Set the control transfers ``u`` (top cells,) [kg] into the cell array."""
        gas = self.structure.cells
        moved = np.zeros(gas.lattice.n_cells)
        moved[self.top], moved[self.below] = u, -u
        gas.set_control_gas(moved)

    def _record(self, recorder: Recorder, t: float, state: State, e: FloatArray, e0: FloatArray,
                u: FloatArray) -> None:
        """Record cycle time ``t``: errors ``e`` (and in % of ``e0``'s range), actions ``u``, optics."""
        n = self.structure.lattice.n_cells
        err = np.full(n, np.nan)
        err[self.top] = e
        pct = np.full(n, np.nan)
        pct[self.top] = error_percent_of_initial_range(e, e0)
        action = np.zeros(n)
        action[self.top], action[self.below] = u, -u
        cells = self.structure.cells.cell_state(t)
        optics = top_surface_optics(state.x, self.top_faces, self.distances)
        recorder.record(t, control_error=err, control_action=action, control_error_percent=pct,
                        node_position=state.x, cell_gas_mass=cells.gas_mass,
                        cell_radius=cells.radius, cell_pressure=cells.pressure,
                        wall_time=_time.perf_counter() - self._started, **optics)

    def run(self, recorder: Recorder, on_progress: OnProgress = ignore_progress) -> None:
        """Settle the inflated sheet, then ``cycles`` control cycles (docs/control.md)."""
        self._started = _time.perf_counter()
        st = self.structure
        state = self.equilibrium(0.0, st.model.initial_state())
        if self.settle == "dynamic":
            self.integrator = GeneralizedAlpha(st.model, alpha_settings(self.scene), 0.0, state,
                                               breakpoints=st.breakpoints)
        u = np.zeros(self.top.size)
        cycles = self.control.cycles
        for n in range(cycles + 1):
            t = n * self.period
            e = self.errors(state.x)
            if self.e0 is None:
                self.e0 = e
            self._record(recorder, t, state, e, self.e0, u)
            on_progress(t * self.scene.duration / (cycles * self.period))
            if n == cycles:
                break
            u = self.act(t, state, e)
            self.cycles_done += 1
            state = self._settle(t + self.period, state)

    def _limits(self, t: float) -> tuple[FloatArray, FloatArray]:
        """Transfers [kg] that drain neither the top cell nor the one below it."""
        m = np.asarray(self.structure.gas.mass(t))
        return -m[self.top], m[self.below]

    def _act_pid(self, t: float, state: State, e: FloatArray) -> FloatArray:
        """PID update on the curvature signal of the height errors ``e`` [m] at ``t``; the
        limited action [kg]."""
        low, high = self._limits(t)
        u = np.clip(self.pid.update(self.neighbours @ e) / self.sensitivity, low, high)
        self.pid.u = u * self.sensitivity
        self._before = self.structure.model.sections(t)     # the sections in equilibrium
        self.apply(u)
        return u

    def _act_optical(self, t: float, state: State, e: FloatArray) -> FloatArray:
        """Regularised least-squares step on the tilt residual of ``state``; the limited
        action [kg] (the height errors ``e`` play no part)."""
        m0 = self.inflated_gas
        if self.controllability is None or np.abs(self.u - self._u_linear).max() > RELINEARISE * m0:
            self.controllability = Controllability.of(self.tilt_sensitivity(t, state, self.u))
            self._u_linear = self.u.copy()
            self.linearisations += 1
        low, high = self._limits(t)
        step = self.controllability.step(self.tilts(state.x), DEFAULT_REGULARISATION)
        self.u = np.clip(self.u + step, low, high)
        self._before = self.structure.model.sections(t)
        self.apply(self.u)
        return self.u

    def _settle_dynamic(self, t_next: float, state: State) -> State:
        """The dynamics over the control period, to ``t_next``, from the integrator's own
        state (the ``state`` it reached last cycle)."""
        ig = self.integrator
        if ig is None:
            raise RuntimeError("a dynamically settled cycle before run() started its integrator")
        ig.restart()
        ig.advance(t_next)
        return ig.state
