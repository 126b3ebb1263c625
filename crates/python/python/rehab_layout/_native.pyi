"""Type stubs of the native module (the Rust libraries behind PyO3)."""

import os
from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]

__version__: str

class NoSolution(Exception):
    """No inverse-kinematics solution (or feasible placement) within the solver's
    tolerances; the message gives the residual or the reason."""

def presets() -> list[str]:
    """The names of the embedded robot presets (``ur5e``, ``panda``, ...)."""

class Robot:
    """A robot arm: a serial chain from its base to its tool, SI units and radians."""

    @staticmethod
    def preset(name: str) -> "Robot":
        """The embedded preset called ``name`` (see :func:`presets`); ``ValueError`` listing
        the known names for any other."""
    @staticmethod
    def from_urdf(path: PathLike, base_link: str, tip_link: str, geometry: bool = False) -> "Robot":
        """The chain of a URDF file from ``base_link`` to ``tip_link``, with its inertials
        and, with ``geometry``, its links' collision shapes (meshes read from the paths the
        URDF gives); ``ValueError`` naming the file and the problem."""
    @property
    def name(self) -> str:
        """The robot's name."""
    @property
    def dof(self) -> int:
        """The number of joints."""
    @property
    def joint_names(self) -> list[str]:
        """The joint names, base to tool."""
    @property
    def joint_limits(self) -> FloatArray:
        """Each joint's limits (rad or m), shape (n, 2); ±inf for a joint without limits."""
    @property
    def torque_limits(self) -> FloatArray:
        """Each joint's largest torque (N·m; N for a prismatic joint), shape (n,)."""
    def fk(self, q: ArrayLike) -> FloatArray:
        """The tool pose at ``q`` (n,) in the world frame: a (4, 4) homogeneous matrix."""
    def fk_many(self, Q: ArrayLike) -> FloatArray:
        """The tool poses of the rows of ``Q`` (N, n): shape (N, 4, 4), computed in parallel
        with the GIL released; at most 16 million rows per call (2 GiB of poses)."""
    def jacobian(self, q: ArrayLike) -> FloatArray:
        """The world-frame geometric Jacobian at ``q``, shape (6, n): the linear velocity
        rows first, then the angular ones."""
    def ik(
        self,
        target: ArrayLike,
        seed: Optional[ArrayLike] = None,
        position_only: bool = False,
    ) -> FloatArray:
        """Numerical inverse kinematics of the (4, 4) pose ``target`` from ``seed`` (default:
        zeros clamped into the joint limits), within the joint limits (damped least squares
        with restarts). Returns ``q`` (n,); raises :class:`NoSolution` with the residuals."""
    def ik_all(self, target: ArrayLike) -> dict[str, Any]:
        """Every closed-form solution of a UR-family arm for the (4, 4) ``target``: ``q``
        (k, 6), ``branch`` (names such as "left/up/noflip"), ``wrist_singular`` and
        ``within_limits`` (k booleans each), ``shoulder_singular``. Raises
        :class:`NoSolution` when there is none, ``ValueError`` for another arm."""
    def yoshikawa(self, q: ArrayLike) -> float:
        """Yoshikawa's manipulability ``sqrt(det(J Jᵀ))`` of the 6 × n Jacobian at ``q``."""
    def inverse_condition(self, q: ArrayLike) -> float:
        """``σ_min / σ_max`` of the 6 × n Jacobian at ``q``, in [0, 1]."""
    def ellipsoids(self, q: ArrayLike, convention: str = "thesis") -> dict[str, dict[str, FloatArray]]:
        """The translational velocity and force ellipsoids at ``q``:
        ``{"velocity": {"axes": (3, 3), "semi_axes": (3,)}, "force": {...}}``, the rows of
        ``axes`` the unit axis directions (world frame), largest semi-axis first.
        ``convention``: "thesis" (velocity semi-axes 1/√μ, force √μ, as the source thesis
        names them) or "textbook" (Yoshikawa's: velocity √μ, force 1/√μ)."""
    def inverse_dynamics(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        qdd: ArrayLike,
        gravity: Optional[ArrayLike] = None,
        force: Optional[ArrayLike] = None,
    ) -> FloatArray:
        """Joint torques ``τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + Jᵀ f`` (recursive Newton–Euler),
        ``f`` the force (N, world axes) the tool applies to its surroundings, ``gravity``
        in m/s² (default 9.81 along −z). Needs link inertials."""
    def gravity_torques(self, q: ArrayLike, gravity: Optional[ArrayLike] = None) -> FloatArray:
        """The gravity torques ``g(q)`` (N·m): what each joint applies to hold the arm still."""
    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """The joint-space mass matrix ``M(q)``, shape (n, n) (composite rigid bodies)."""

class Station:
    """A station (patient, robot and checks of a scenario), ready to score robot bases.

    ``scenario`` is a scenario file (the embedded thesis scenario when ``None``);
    ``overrides`` are the scenario file's keys by name — ``robot`` (a preset), ``height``
    (m; clears measured arm lengths), ``arm_lengths``, ``side``, ``mass_kg``,
    ``handle_length_m``, ``ik_policy``, ``human_ik``, ``convention``, ``collision``,
    ``clearance_m``, ``torque``, ``limb_support``, ``exercise_force_n``, ``payload_kg``,
    ``torque_limit_nm``, ``robot_seed_deg``, … — or whole sections (``grid``, ``plane``,
    ``obstacle``, …) as dicts and lists. ``None`` removes a key.
    """

    def __init__(self, scenario: Optional[PathLike] = None, **overrides: Any) -> None: ...
    def index(self, base: ArrayLike) -> dict[str, Any]:
        """The layout index at robot base ``base`` (3,) (m, patient frame): the dict of
        ``rehab-layout index --json`` (``velocity``, ``force``, every pose)."""
    def index_many(self, bases: ArrayLike) -> dict[str, npt.NDArray[Any]]:
        """The layout index at the rows of ``bases`` (N, 3), in parallel with the GIL
        released: ``velocity`` and ``force`` (N,), and with collision or torque checks
        ``feasible_poses`` and ``infeasible_poses`` (N,)."""

def optimise(scenario: Optional[PathLike] = None, **overrides: Any) -> dict[str, Any]:
    """The layout search of ``scenario`` (the embedded thesis scenario when ``None``) with
    ``overrides`` (as :class:`Station`): the dict of ``rehab-layout optimise --json``, each
    entry of ``planes`` with its grid under ``"map"``: ``x`` (nx,), ``y`` (ny,), and
    ``velocity``, ``force``, ``excluded`` (and with checks ``feasible_poses``), all
    (nx, ny), cell ``[i, j]`` at ``(x[i], y[j])``."""

def workspace_map(
    robot: Union[str, Robot, None] = None,
    bounds: Optional[ArrayLike] = None,
    step: float = 0.05,
    rotation: Optional[ArrayLike] = None,
    index: str = "yoshikawa",
    direction: Optional[ArrayLike] = None,
    redundancy: str = "seed",
    mount: bool = True,
) -> dict[str, Any]:
    """A manipulability map (CAD&A 2023) of ``index`` ("yoshikawa", "translational",
    "inverse-condition", "force-capacity", "torque-capacity") over the box ``bounds`` =
    (xmin, xmax, ymin, ymax, zmin, zmax) (m, robot base frame; default around its reach) at
    ``step``, the flange held at ``rotation`` (3, 3) (default CAD&A 2023's). ``mount``
    treats the mounting surface as an obstacle. Returns ``points`` (N, 3), ``index`` (N,,
    NaN where unreachable), ``reachable`` (N,), ``joints`` (N, n, NaN where unreachable),
    the axes ``x``, ``y``, ``z``, ``robot``, ``index_name`` and ``geometry``."""

def place(
    robot: Union[str, Robot, None] = None,
    arc: Optional[ArrayLike] = None,
    waypoints: Optional[ArrayLike] = None,
    samples: int = 19,
    slice: str = "auto",
    search: Optional[ArrayLike] = None,
    rotation: Optional[ArrayLike] = None,
    index: str = "yoshikawa",
    direction: Optional[ArrayLike] = None,
    redundancy: str = "seed",
    mount: bool = True,
    force: Optional[float] = None,
) -> dict[str, Any]:
    """The best placement of an exercise trajectory in the workspace (CAD&A 2023): the
    abduction ``arc`` = (radius m, start rad, end rad) in ``samples`` points, or
    ``waypoints`` (N, 2) in the trajectory's plane (m); ``slice`` as the CLI's ``--slice``;
    ``search`` six values as ``--search``; ``force`` (N) holds every sample to the torque
    limits. Returns ``best``, ``worst`` (placements ``a``, ``b``, ``beta`` rad with their
    ``m_min``), ``search`` (the grid), ``best_beta_map`` (na, nb; NaN infeasible),
    ``best_path``, ``slice``; raises :class:`NoSolution` when nothing is feasible."""

def simulate(
    out: PathLike,
    mode: Optional[str] = None,
    reps: Optional[int] = None,
    subject: str = "control",
    seed: int = 1,
    config: Optional[PathLike] = None,
    robot: Optional[str] = None,
    base: Optional[ArrayLike] = None,
    scenario: Optional[PathLike] = None,
    scene: bool = True,
    log_every: int = 1,
    start_ns: Optional[int] = None,
) -> dict[str, Any]:
    """Simulates one exercise session (Sensors 2023's assist/resist law and a simulated
    subject, "control" or "patient") in ``mode`` ("easy", "medium", "hard") and writes its
    MCAP log at ``out`` atomically (only over a regular file). The 3-D scene (unless
    ``scene=False``): ``robot`` (a preset, default ur5e) following the handle or, with
    ``base`` (3,) (m, patient frame), the robot of ``scenario`` (a scenario file, default the
    thesis scenario; ``robot`` overrides it) at ``base`` beside the seated patient, whose arm
    follows the handle. Returns the session's report (the dict of
    ``rehab-layout simulate --json``); the same inputs and ``start_ns`` write the CLI's log
    byte for byte."""

def read_session(path: PathLike) -> dict[str, Any]:
    """A session log's channels as numpy arrays, one dict per topic, each with ``t`` (s):
    ``/handle/pose``, ``/patient/force``, ``/robot/force`` (``x``, ``y``, ``z``),
    ``/exercise/state`` (``phase``, ``repetition``, ``saturated``) and, when present,
    ``/robot/joints`` (``effort_share``); also ``config``, ``start_ns``, ``messages``.
    ``pandas.DataFrame(log["/patient/force"])`` is a table."""

def report(paths: Sequence[PathLike]) -> dict[str, Any]:
    """The clinical metrics of session logs: ``sessions`` as ``rehab-layout report --json``
    and ``modes``, the per-mode summary."""
