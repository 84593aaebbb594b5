"""Type stubs of rspm's native module (python/src/). SI units and radians throughout;
``States`` are one state of shape (3,) or N of shape (N, 3)."""

from os import PathLike
from typing import Literal, Sequence, TypedDict

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]
Vector = ArrayLike  # 3 numbers
StrPath = str | PathLike[str]
Implementation = Literal["generated", "numeric"]
Errors = Literal["raise", "nan"]

CONTROLLERS: list[str]
"""Every controller's name: stbc, ctc, smc, smc-tde, stbc-elementwise, stbc-integral,
stbc+lpm, stbc+rlpm, ctc+rlpm."""

class ModelError(ValueError):
    """A state the model rejects (unreachable, singular, non-finite); names the row."""

class FileError(ValueError):
    """An unreadable or invalid model or scenario file; names the file and the field."""

class RegenError(RuntimeError):
    """Regeneration failed (no CasADi environment, or the generation step failed)."""

class Kinematics(TypedDict):
    theta: Array  # (N, 3) actuated angles Theta_i [rad]
    beta: Array  # (N, 3) signed passive angles beta_i [rad]
    j_sigma: Array  # (N, 3, 3) thetadot = J_sigma xdot
    j_p: Array  # (N, 3, 3) betadot = J_p xdot
    j_a: Array  # (N, 3, 3) thetadot = J_a omega
    e: Array  # (N, 3, 3) omega = E(x) xdot

class TermsDict(TypedDict):
    h: Array  # (N, 3, 3) H(x) [N·m·s²/rad]
    c_xdot: Array  # (N, 3) C(x, xdot) xdot [N·m]
    g: Array  # (N, 3) G(x) [N·m]
    hdot_xdot: Array  # (N, 3) Hdot xdot [N·m/s]
    j_sigma: Array  # (N, 3, 3)
    j_a: Array  # (N, 3, 3)

class DynamicsDict(TypedDict, total=False):
    h: Array  # (N, 3, 3)
    c: Array  # (N, 3, 3) C(x, xdot) [N·m·s/rad]
    g: Array  # (N, 3)
    hdot: Array  # (N, 3, 3)
    c_xdot: Array  # (N, 3)
    hdot_xdot: Array  # (N, 3)
    tau: Array  # (N, 3) H xddot + C xdot + G [N·m], when xddot is given

class Model:
    """The robot of ``model_file`` (default: the built-in ankle-3rcc): ``"generated"``
    closed-form code (baked for the built-in robot, parametric otherwise) or the
    ``"numeric"`` reference. Every method takes (3,) or (N, 3) and returns the same
    leading shape (no N axis for one state). The generated model evaluates many states
    at once on its batch kernels, without the GIL; a batch's arrays are views of one buffer.
    Inputs beyond their bounds (``|x_i|`` 2π rad, ``|xdot_i|`` 1e3 rad/s, ``|xddot_i|``
    1e6 rad/s², ``|tau_i|`` 1e6 N·m) are refused as the ``rspm`` command refuses them.
    ``errors="raise"`` raises ``ModelError`` for the first row the model refuses;
    ``errors="nan"`` answers NaN in every output of such rows, the others unchanged."""

    def __init__(self, model_file: StrPath | None = None, implementation: Implementation = "generated") -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def implementation(self) -> Implementation: ...
    @property
    def batch_width(self) -> Literal["avx512", "avx2", "sse2"] | None:
        """The lane width of the generated model's batches on this CPU; None if numeric."""
    @property
    def parameters(self) -> Array:
        """The parameter vector, laid out as codegen/contract.json's ``parameters``, (P,)."""
    @property
    def gravity(self) -> Array:
        """[m/s²], (3,)."""
    def ik(self, x: ArrayLike, *, errors: Errors = "raise") -> Kinematics:
        """Inverse kinematics and Jacobians at poses ``x`` [rad]."""
    def fk(self, theta: ArrayLike, guess: ArrayLike | None = None) -> Array:
        """Poses ``x`` [rad] at actuated angles ``theta`` [rad] (Newton on the numeric
        reference, from ``guess``, default home)."""
    def terms(self, x: ArrayLike, xdot: ArrayLike, *, errors: Errors = "raise") -> TermsDict:
        """What a controller needs per tick, at ``x`` [rad], ``xdot`` [rad/s]."""
    def dynamics(
        self, x: ArrayLike, xdot: ArrayLike, xddot: ArrayLike | None = None, *, errors: Errors = "raise"
    ) -> DynamicsDict:
        """The dynamics matrices; with ``xddot`` [rad/s²] also ``tau`` [N·m]."""
    def forward_dynamics(self, x: ArrayLike, xdot: ArrayLike, tau: ArrayLike, *, errors: Errors = "raise") -> Array:
        """``xddot = H⁻¹ (tau − F(thetadot) − C xdot − G)`` [rad/s²] under torques ``tau`` [N·m], ``F`` the model file's joint friction."""
    def evaluate_terms(self, x: Vector, xdot: Vector, out: Terms | None = None) -> Terms:
        """One state's terms as a :class:`Terms`; fills ``out`` in place when given."""

class Terms:
    """One state's terms (``Model.evaluate_terms``), for ``Controller.step`` and the observer."""

    @property
    def h(self) -> Array: ...  # (3, 3)
    @property
    def c_xdot(self) -> Array: ...  # (3,)
    @property
    def g(self) -> Array: ...  # (3,)
    @property
    def hdot_xdot(self) -> Array: ...  # (3,)
    @property
    def j_sigma(self) -> Array: ...  # (3, 3)
    @property
    def j_a(self) -> Array: ...  # (3, 3)

class ExternalEstimate(TypedDict):
    predicted: Array  # (3,) the LPM's part [N·m]
    observed: Array  # (3,) the observer's residual [N·m]
    total: Array  # (3,)

class Controller:
    """A scenario's controller (``Scenario.controller(name)``) on the scenario's controller
    model with its gains; its step allocates nothing inside."""

    @property
    def name(self) -> str: ...
    @property
    def model(self) -> Model:
        """The controller's model (perturbed in the uncertainty scenarios)."""
    def reset(self) -> None: ...
    def step(
        self,
        t: float,
        x: Vector,
        xdot: Vector,
        x_d: Vector,
        xdot_d: Vector,
        xddot_d: Vector,
        terms: Terms | None = None,
    ) -> Array:
        """Torques [N·m], (3,), to hold until the next tick, from the measurement at ``t``
        [s] (``x`` [rad], ``xdot`` [rad/s]) and the reference; the controller's model is
        evaluated at the measurement unless ``terms`` is given. Raises ModelError."""
    def external_torque_estimate(self) -> ExternalEstimate | None: ...

class MomentumObserver:
    """The momentum observer of Eq. (60), gain ``K = diag(gain)`` [1/s], tick ``period`` [s]."""

    def __init__(self, gain: float | Vector, period: float) -> None: ...
    def estimate(self, terms: Terms, xdot: Vector) -> Array:
        """``r(k)`` [N·m], (3,), from the model at the measurement and the measured rate."""
    def advance(self, terms: Terms, tau_known: Vector) -> None:
        """Closes the tick with the known torques acting on the plant [N·m]."""
    @property
    def last(self) -> Array: ...
    def reset(self) -> None: ...

class Scenario:
    """A validated scenario file (docs/scenario-file.md)."""

    def __init__(self, path: StrPath) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def period(self) -> float:
        """Control period [s]."""
    @property
    def duration(self) -> float:
        """[s]."""
    @property
    def ticks(self) -> int: ...
    @property
    def substeps(self) -> int:
        """RK4 steps of rspm's plant per period."""
    @property
    def controllers(self) -> list[str]: ...
    @property
    def measurement(self) -> Literal["pose-and-rate", "pose-only"]: ...
    @property
    def torque_limit(self) -> Array | None:
        """[N·m], (3,)."""
    @property
    def workspace(self) -> Array:
        """Half-widths of the workspace box [rad], (3,)."""
    @property
    def has_ankle(self) -> bool: ...
    def reference(self, t: float) -> tuple[Array, Array, Array]:
        """``(x_d [rad], xdot_d [rad/s], xddot_d [rad/s²])`` at ``t`` [s]."""
    def disturbance(self, t: float) -> Array:
        """Torques [N·m] added to the actuators' at ``t`` [s]."""
    def plant_model(self, implementation: Implementation = "generated") -> Model: ...
    def controller_model(self, implementation: Implementation = "generated") -> Model: ...
    def controller(self, name: str) -> Controller: ...
    def with_noise(self, relative: float, seed: int, quantum_deg: float = 0.0) -> Scenario:
        """The scenario with its ``[noise]`` replaced: ``relative`` of each signal's peak from
        ``seed``, the measured pose quantised to ``quantum_deg`` [deg] (0: none)."""
    def sensor(self) -> Sensor:
        """The runs' measurement from the start: the same seeded noise as rspm's simulator."""
    def supervisor(self) -> Supervisor | None:
        """The runs' safety supervisor (its ``[safety]`` profile), or ``None`` without one."""
    def faults(self) -> Faults:
        """The runs' faults (its ``[[faults]]``) from the start."""
    def plant_mjcf(
        self,
        timestep: float | None = None,
        integrator: Literal["Euler", "RK4", "implicit", "implicitfast"] | None = None,
        solref: Sequence[float] | None = None,
        solimp: Sequence[float] | None = None,
    ) -> str: ...

class Sensor:
    def measure(self, x: Vector, xdot: Vector) -> tuple[Array, Array]:
        """Measured ``(x [rad], xdot [rad/s])`` of the true state; once per tick, in order."""

SupervisorState = Literal["running", "limiting", "stopping", "holding", "compliant"]

class Decision:
    """The supervisor's answer at one tick."""

    @property
    def tau(self) -> Array:
        """The torques to send [N·m], (3,)."""
    @property
    def state(self) -> SupervisorState: ...
    @property
    def fault(self) -> str | None:
        """The fault found at the tick (``jump``, ``late_tick``, … docs/safety.md)."""
    @property
    def message(self) -> str | None:
        """The fault in words, with its numbers."""

class Supervisor:
    """The safety supervisor enforcing a patient profile (docs/safety.md)."""

    def __init__(self, profile_file: StrPath, period: float, workspace: Vector | None = None) -> None: ...
    def tick(
        self, controller: Controller, t: float, x: Vector, xdot: Vector, x_d: Vector, xdot_d: Vector, xddot_d: Vector
    ) -> Decision:
        """One tick of ``controller`` behind the supervisor."""
    def step(self, model: Model, t: float, x: Vector, xdot: Vector, tau: Vector) -> Decision:
        """One tick for a controller of your own, its torques ``tau`` [N·m]."""
    def reset(self, t: float, x: Vector, xdot: Vector) -> None:
        """Resumes running; ``ValueError`` saying why it refuses."""
    @property
    def state(self) -> SupervisorState: ...
    @property
    def cause(self) -> tuple[float, str, str] | None:
        """The first fault since the last reset: ``(t [s], name, message)``."""
    @property
    def interaction(self) -> Array | None:
        """The supervisor's interaction estimate [N·m], (3,)."""
    @property
    def profile(self) -> dict[str, Array | float]:
        """The profile in radians and SI units."""

class Faults:
    """A scenario's faults, applied as rspm's runs apply them; each method once per tick."""

    def late(self, t: float) -> bool: ...
    def sense(self, t: float, x: Vector, xdot: Vector) -> tuple[Array, Array]: ...
    def actuate(self, t: float, tau: Vector) -> Array: ...
    def refer(self, t: float, x_d: Vector, xdot_d: Vector, xddot_d: Vector) -> tuple[Array, Array, Array]: ...
    def resistance(self, t: float) -> float: ...

class Metrics(TypedDict):
    ticks: int
    max_err_deg: float  # max |e_x| [deg]
    max_err_at_s: float
    mean_err_deg: float  # mean |e_x| [deg]
    peak_tau_nm: float
    roughness_nm: float

class Run(TypedDict):
    t: Array  # (K,) [s]
    x_d: Array  # (K, 3) [rad]
    x: Array  # (K, 3) [rad]
    e: Array  # (K, 3) z1 = x − x_d [rad], the controllers' z1 (docs/model.md §8)
    xdot: Array  # (K, 3) [rad/s]
    tau: Array  # (K, 3) [N·m]
    disturbance: Array  # (K, 3) [N·m]
    external: Array  # (K, 3) the ankle's joint torques [N·m]
    resistance: Array  # (K,) the ankle's resistance [N·m]
    supervisor_state: list[SupervisorState] | None  # (K,) with [safety]
    supervisor_fault: list[str | None] | None  # (K,) with [safety]
    stride: int  # ticks between samples (1 up to 20,000 ticks)
    stable: bool
    unstable_at: float | None
    instability: str | None
    metrics: Metrics | None

def simulate(scenario_file: StrPath, controllers: Sequence[str] | None = None) -> dict[str, Run]:
    """The scenario on rspm's own simulator (RK4 plant), per controller."""

def export_mjcf(
    model_file: StrPath | None = None,
    timestep: float | None = None,
    integrator: Literal["Euler", "RK4", "implicit", "implicitfast"] | None = None,
    solref: Sequence[float] | None = None,
    solimp: Sequence[float] | None = None,
) -> str:
    """The robot as MJCF text, as ``rspm export-mjcf`` writes it."""

def regen(model_file: StrPath, out_dir: StrPath, casadi_c: bool = False) -> str:
    """Regenerates the graphs through the repository's pinned CasADi; the step's report."""
