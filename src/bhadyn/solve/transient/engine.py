r"""Transient dynamics: the time loop of docs/theory.md.

Solves, on the free DOFs,

.. math::

    M \ddot q + (C + \Omega_z(t) G)\dot q + K q = f_s + f_e(q, t) + f_c(q, \dot q, t)
        + f_d(\dot q) - M r\,\ddot\varphi(t),

where ``q`` is the motion *relative to the rigid rotation* φ(t) of the drive
(:class:`~bhadyn.solve.transient.drive.Drive`): the total rotation of a section is
:math:`\varphi(t) + q_{\theta z}`. Writing the motion relative to φ keeps the Rayleigh damping
``C = αM + βK`` off the rigid spin and makes the top's prescribed rotation a homogeneous
constraint. ``r`` has 1 on every θz DOF; ``G`` is the gyroscopic matrix per rad/s of spin.
The loads are those of :mod:`bhadyn.solve.transient.dynamics`.

:func:`simulate` wires four parts together: the scheme
(:class:`~bhadyn.solve.transient.scheme.GeneralizedAlpha`: predictor, residual and tangent
coefficients, corrector), Newton's method on each step
(:class:`~bhadyn.solve.transient.newton.NewtonStepper`, banded LU), the step controller
(:class:`~bhadyn.solve.transient.control.StepController`: accept or reject, next step) and the
output policy (:class:`~bhadyn.solve.transient.output.OutputPolicy`, what is stored). A step
whose Newton iterations fail, or in which too many nodes change contact state, is retried at
half the step; below ``solver.dt_min`` the run stops with a :class:`Status` that says what
failed and when, keeping everything computed so far. All values SI.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bhadyn.fe import System, build_system
from bhadyn.model import DOF_PER_NODE, UX, UY, UZ, BHAModel
from bhadyn.solve.statics import SolverError, solve_static
from bhadyn.solve.transient.compiled import CompiledStepper
from bhadyn.solve.transient.control import StepController, StepPolicy, divergence
from bhadyn.solve.transient.drive import Drive
from bhadyn.solve.transient.dynamics import Dynamics
from bhadyn.solve.transient.newton import NewtonPolicy, NewtonStepper, Stepper
from bhadyn.solve.transient.output import NodeStream, OutputPolicy, Recorder, StreamRecorder
from bhadyn.solve.transient.scheme import GeneralizedAlpha, State, integrator
from bhadyn.solve.transient.solution import RunRecord, SimulationError, Solution, Status
from bhadyn.solve.transient.stats import Counts, Stats

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = ["TransientSettings", "duration_of", "record_run", "simulate"]


def duration_of(model: BHAModel) -> float:
    """Simulated time of a run, s: ``solver.duration`` or ``solver.revolutions`` turns."""
    sv = model.solver
    if sv.duration is not None:
        return sv.duration
    omega = model.operation.rotary_speed
    if omega <= 0:
        return 2.0
    return model.operation.ramp_time + (sv.revolutions or 10.0) * 2 * math.pi / omega


@dataclass(frozen=True)
class TransientSettings:
    """The integrator policy of a run: scheme, Newton policy, step policy, output interval
    (s) and duration (s); from the model's ``solver`` section, each part replaceable."""

    scheme: GeneralizedAlpha
    newton: NewtonPolicy
    steps: StepPolicy
    output_interval: float
    duration: float
    kernel: str = "compiled"
    modified_newton: bool = False

    @classmethod
    def of(cls, model: BHAModel) -> TransientSettings:
        """The settings the model asks for."""
        sv = model.solver
        return cls(
            integrator(sv.integrator, sv.rho_inf),
            NewtonPolicy(sv.newton_tolerance, sv.newton_max_iterations),
            StepPolicy(
                sv.dt,
                sv.dt_min,
                sv.max_contact_change,
                None if sv.error_tolerance == "off" else sv.error_tolerance,
                sv.dt_max,
            ),
            sv.output_interval,
            duration_of(model),
            sv.kernel,
            sv.newton == "modified",
        )

    @property
    def expected_outputs(self) -> int:
        """How many states a run stores: one per output interval, the first and the last."""
        return int(self.duration / self.output_interval) + 3

    def overridden(
        self,
        scheme: GeneralizedAlpha | None = None,
        newton: NewtonPolicy | None = None,
        steps: StepPolicy | None = None,
        output_interval: float | None = None,
        duration: float | None = None,
    ) -> TransientSettings:
        """These settings with the parts that are given replaced (interval, duration in s)."""
        return replace(
            self,
            scheme=scheme or self.scheme,
            newton=newton or self.newton,
            steps=steps or self.steps,
            output_interval=output_interval or self.output_interval,
            duration=self.duration if duration is None else duration,
        )

    def stats(self, state: State, counts: Counts, wall_s: float) -> Stats:
        """The run's statistics when it ended in ``state`` after ``wall_s`` s of wall time."""
        sc, st, nw = self.scheme, self.steps, self.newton
        return Stats(
            steps=counts.steps,
            rejected_steps=counts.rejected_steps,
            newton_iterations=counts.newton_iterations,
            factorisations=counts.factorisations,
            wall_time_s=wall_s,
            simulated_time_s=state.t,
            integrator=sc.name,
            alpha_m=sc.alpha_m,
            alpha_f=sc.alpha_f,
            beta=sc.beta,
            gamma=sc.gamma,
            dt=st.dt,
            dt_min=st.dt_min,
            newton_tolerance=nw.tolerance,
            newton_max_iterations=nw.max_iterations,
            output_interval=self.output_interval,
            max_error_estimate=counts.max_error,
            error_tolerance=st.error_tolerance or 0.0,
        )


def _initial(
    system: System, q0: FloatArray | None, v0: FloatArray | None, start_static: bool
) -> tuple[FloatArray, FloatArray]:
    """Initial positions and velocities on the free DOFs (relative to the drive)."""
    if q0 is None:
        # The rest state on the run's own (penalty) wall, not the rigid wall of statics.
        q0 = (
            solve_static(system, wall_model="penalty").q if start_static else np.zeros(system.n_dof)
        )
    q = np.asarray(q0, dtype=float)[system.free].copy()
    v = np.zeros(system.free.size) if v0 is None else np.asarray(v0, dtype=float)[system.free]
    return q, v.copy()


def _parts(
    system: System, dyn: Dynamics, drive: Drive, settings: TransientSettings
) -> tuple[Stepper, StepController, OutputPolicy]:
    """The step's solver, the step controller and the output policy of a run: Newton on the
    steps, with the characteristic scales of its convergence test: the
    clearance for lengths, over the shortest element for angles; the static loads, the bow's,
    or (for a weightless string) the elastic force of a clearance-sized displacement."""
    mesh = system.mesh
    clear = float(np.max(system.contact.clearance)) if system.contact.clearance.size else 0.0
    length_scale = max(clear, 1e-6 * float(mesh.s[-1]))
    local = system.free % DOF_PER_NODE
    h_min = float(np.min(mesh.length))
    scale = np.where(np.isin(local, [UX, UY, UZ]), length_scale, length_scale / h_min)
    k_diag = float(np.max(np.abs(dyn.K.diagonal()))) if dyn.n_free else 0.0
    f_ref = max(
        float(np.max(np.abs(dyn.f_static))),
        float(np.max(np.abs(system.bow_load))) if system.bow_load.size else 0.0,
        1e-9 * k_diag * length_scale,
        1e-12,
    )
    controlled = settings.steps.error_tolerance is not None
    stepper: Stepper = (
        CompiledStepper(
            settings.scheme,
            dyn,
            drive,
            settings.newton,
            scale,
            f_ref,
            modified=settings.modified_newton,
            error_control=controlled,
        )
        if settings.kernel == "compiled"
        else NewtonStepper(
            settings.scheme, dyn, drive, settings.newton, scale, f_ref, error_control=controlled
        )
    )
    return (
        stepper,
        StepController(settings.steps, settings.output_interval, dyn.active.size),
        OutputPolicy(settings.output_interval, settings.duration),
    )


def _finish(sol: Solution, raise_on_failure: bool) -> Solution:
    """``sol``, or :class:`SimulationError` for a failed run when asked to raise."""
    if raise_on_failure and sol.status is not Status.SUCCESS:
        raise SimulationError(sol.message, sol)
    return sol


def simulate(
    model: BHAModel | System,
    *,
    duration: float | None = None,
    scheme: GeneralizedAlpha | None = None,
    newton: NewtonPolicy | None = None,
    steps: StepPolicy | None = None,
    output_interval: float | None = None,
    q0: FloatArray | None = None,
    v0: FloatArray | None = None,
    start_static: bool = True,
    callback: Callable[[float, float, int], bool | None] | None = None,
    stop: Callable[[], bool] | None = None,
    raise_on_failure: bool = False,
) -> Solution:
    """Integrate the equations of motion of a model in time.

    Parameters
    ----------
    model : a model or an assembled system
    duration : simulated time, s (default: from ``model.solver``)
    scheme, newton, steps, output_interval : override the model's solver settings
        (output interval in s)
    q0, v0 : initial DOFs and velocities (relative to the drive), shape (n_dof,); m, rad
    start_static : start from the static equilibrium (when q0 is None)
    callback : called as ``callback(t, t_end, steps)`` after each output; returning True
        stops the run (``Status.INTERRUPTED``)
    stop : asked after every accepted step; True stops the run there (``Status.INTERRUPTED``)
        with that step recorded, e.g. on a signal
    raise_on_failure : raise :class:`SimulationError` instead of returning a failed run

    Returns
    -------
    Solution
        With ``status`` telling how it ended; a failed run keeps what it computed. When the
        initial static solve fails there is nothing to keep: the solution has no output
        times and ``Status.FAILED``.
    """
    system = model if isinstance(model, System) else build_system(model)
    settings = TransientSettings.of(system.model).overridden(
        scheme, newton, steps, output_interval, duration
    )
    drive = Drive(system.model.operation.rotary_speed, system.model.operation.ramp_time)
    dyn = Dynamics(system)
    recorder = Recorder(system, dyn, drive, settings.expected_outputs)
    status, message, stats = _integrate(
        system, settings, (dyn, drive, recorder), (q0, v0, start_static), callback, stop
    )
    return _finish(recorder.solution(status, message, stats), raise_on_failure)


def record_run(
    model: BHAModel | System,
    stream: str | Path | None,
    *,
    nodes: IntArray | None = None,
    velocity: type[np.floating[Any]] = np.float64,
    duration: float | None = None,
    callback: Callable[[float, float, int], bool | None] | None = None,
    stop: Callable[[], bool] | None = None,
) -> RunRecord:
    """Integrate like :func:`simulate` (from the static equilibrium, the model's solver
    settings), keeping the memory bounded by what is kept rather than by the run's length:
    the centre's path at the measuring positions in memory, the fields of the mesh nodes
    ``nodes`` (default: all) streamed to the file ``stream`` as the run goes
    (:class:`~bhadyn.solve.transient.output.NodeStream`, velocities in ``velocity``), or
    dropped when ``stream`` is None. The paths are the same numbers as those of
    :func:`simulate`'s solution.

    Parameters
    ----------
    model : a model or an assembled system
    stream : the file the node fields go to (created or replaced), or None
    nodes : indices of the mesh nodes to stream, shape (n_kept,)
    velocity : the floating type the velocities are streamed in
    duration : simulated time, s (default: from ``model.solver``)
    callback, stop : as for :func:`simulate`

    Returns
    -------
    RunRecord
        With ``status`` telling how it ended; the stream holds every recorded state (it is
        closed). An exception leaves the stream file to the caller.
    """
    system = model if isinstance(model, System) else build_system(model)
    settings = TransientSettings.of(system.model).overridden(duration=duration)
    drive = Drive(system.model.operation.rotary_speed, system.model.operation.ramp_time)
    dyn = Dynamics(system)
    keep = np.arange(system.mesh.n_node, dtype=np.int64) if nodes is None else nodes
    sink = None if stream is None else NodeStream(stream, keep.size, velocity)
    recorder = StreamRecorder(system, dyn, drive, settings.expected_outputs, sink, keep)
    try:
        status, message, stats = _integrate(
            system, settings, (dyn, drive, recorder), (None, None, True), callback, stop
        )
        return recorder.run_record(status, message, stats)
    finally:
        if sink is not None:
            sink.close()


def _integrate(
    system: System,
    settings: TransientSettings,
    parts: tuple[Dynamics, Drive, Recorder],
    start: tuple[FloatArray | None, FloatArray | None, bool],
    callback: Callable[[float, float, int], bool | None] | None,
    stop: Callable[[], bool] | None,
) -> tuple[Status, str, Stats]:
    """The time loop of :func:`simulate` into ``recorder``: how the run ended, why, and its
    statistics (empty when the initial static solve failed)."""
    dyn, drive, recorder = parts
    wall_start = time.perf_counter()
    try:
        state = settings.scheme.init(dyn, *_initial(system, *start), drive)
    except SolverError as exc:
        return Status.FAILED, f"the initial static solve failed: {exc}", Stats()
    stepper, control, output = _parts(system, dyn, drive, settings)
    counts = Counts()
    status, message = Status.SUCCESS, "completed"
    recorder.record(state)
    while not output.finished(state.t):
        attempt = stepper.attempt(state, control.step(state.t, output.next_time, output.t_end))
        if attempt.error is not None:
            status, message = Status.FAILED, attempt.error
            break
        counts.attempted(attempt.iterations, attempt.factorisations)
        if not control.acceptable(attempt, state.contact):
            counts.rejected_steps += 1
            if (why := control.rejected(attempt.h, state.t)) is not None:
                status, message = Status.STEP_TOO_SMALL, why
                break
            continue
        assert attempt.state is not None
        state = attempt.state
        counts.accepted(attempt.error_norm)
        if (why := divergence(dyn, system.mesh, state.contact, state.t)) is not None:
            status, message = Status.DIVERGED, why
            recorder.record(state)
            break
        control.accepted(attempt)
        halt = stop is not None and stop()
        if output.due(state.t) or halt:
            recorder.record(state)
            if halt or (callback is not None and callback(state.t, output.t_end, counts.steps)):
                status, message = Status.INTERRUPTED, f"interrupted at t = {state.t:.6g} s"
                break
    return status, message, settings.stats(state, counts, time.perf_counter() - wall_start)
