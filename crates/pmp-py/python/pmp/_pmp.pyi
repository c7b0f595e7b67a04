"""Type stubs of the extension module ``pmp._pmp`` (re-exported by ``pmp``)."""

import os
import pathlib
from typing import Any, Callable, Dict, List, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]

class InputError(ValueError):
    """Bad input to pmp: a malformed file, an unknown name, a value out of range."""

class GestureError(RuntimeError):
    """A gesture that failed while it ran (a field's error, a diverging integration)."""

class Robot:
    """A robot: a URDF file or a built-in model. Pickles as its URDF text (or built-in name)."""

    @staticmethod
    def from_urdf(path: PathLike) -> "Robot":
        """Loads a URDF file (relative mesh paths resolve in its folder).

        Raises FileNotFoundError for a missing file, InputError for a malformed one."""
    @staticmethod
    def from_urdf_str(text: str, base_dir: Optional[PathLike] = None) -> "Robot":
        """Parses URDF text; relative mesh paths resolve in ``base_dir`` if given."""
    @staticmethod
    def paper_arm(left: bool = False) -> "Robot":
        """The paper's 7-DoF arm (appendix A2), right arm; ``left=True`` for its mirror image."""
    @property
    def name(self) -> str:
        """The robot's name (``<robot name>``, or the built-in model's)."""
    @property
    def root(self) -> str:
        """The root link (a built-in model: its base frame)."""
    @property
    def links(self) -> List[str]:
        """Every link (a built-in model: every frame)."""
    @property
    def tips(self) -> List[str]:
        """The leaf links: the usual chain tips."""
    @property
    def source(self) -> Optional[str]:
        """What a scenario's ``robot`` key says: ``builtin:NAME`` or the URDF path (None for text)."""
    @property
    def path(self) -> Optional[pathlib.Path]:
        """The file the robot was loaded from (absolute), if any."""
    @property
    def warnings(self) -> List[str]:
        """What loading the URDF warned about: defects that were read past."""
    def chain(self, tip: str, base: Optional[str] = None) -> "Chain":
        """The chain from ``base`` (default: the root link) to ``tip``; positions, rotations
        and Jacobians are in ``base``'s frame. Raises InputError for an unknown link."""

class Controller:
    """A scenario's gesture as a control loop, timed to its bodies' rate limits. Each
    ``tick(q, qd=None)`` takes the robot's measured joints (every body's, in scene order) and
    returns the commanded (q, qd, qdd) for the end of the tick, the limits kept. A measured
    posture more than ``follow_tolerance`` (rad) from the internal model pulls the model toward
    it by ``pull`` of the excess per tick. Raises InputError for a bad scenario or measurement."""

    def __init__(
        self, scenario: Union[str, "os.PathLike[str]"], dt: float = 0.001, follow_tolerance: float = 0.01, pull: float = 0.1
    ) -> None: ...
    def tick(
        self, q: ArrayLike, qd: Optional[ArrayLike] = None
    ) -> Tuple[FloatArray, FloatArray, FloatArray]: ...
    @property
    def time(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def clamped(self) -> int: ...
    @property
    def pulled(self) -> int: ...

class Observer:
    """Intention reading sample by sample: the chain's own body as the model of a partner's,
    its tip the observed hand. ``candidates`` is an (N, 3) array of goals (m, in the chain's
    base frame, at least two, distinct); ``start`` the partner's posture if known (else the
    observer infers its own at the 5th sample); ``noise`` the observation's σ per coordinate (m).
    Each ``push(t, x)`` adds a hand position observed at time ``t`` (s, later than the last) and
    returns the posterior over the candidates, or None before 5 samples. Raises InputError for
    bad candidates or samples."""

    def __init__(
        self, chain: "Chain", candidates: ArrayLike, start: Optional[ArrayLike] = None, noise: float = 0.002
    ) -> None: ...
    def push(self, t: float, x: ArrayLike) -> Optional[FloatArray]: ...
    @property
    def posterior(self) -> Optional[FloatArray]: ...
    @property
    def best(self) -> Optional[int]: ...
    @property
    def samples(self) -> int: ...

class Chain:
    """A base-to-tip chain of a robot: forward kinematics and Jacobians. Pickles as its robot,
    base and tip."""

    @property
    def dof(self) -> int:
        """Degrees of freedom: the length of q."""
    @property
    def joint_names(self) -> List[str]:
        """The joints of q, in order."""
    @property
    def lower(self) -> List[float]:
        """Lower joint limits (rad or m; -inf for a continuous joint)."""
    @property
    def upper(self) -> List[float]:
        """Upper joint limits (rad or m; +inf for a continuous joint)."""
    @property
    def velocity_limits(self) -> List[float]:
        """Velocity limits (rad/s or m/s) in q's order, from the URDF's ``<limit velocity>``;
        +inf where none is given (a URDF's 0 means "not given", as urdfdom reads it)."""
    @property
    def effort_limits(self) -> List[float]:
        """Effort limits (N m or N) in q's order, from ``<limit effort>``; +inf where none is
        given (0 means "not given")."""
    @property
    def has_inertia(self) -> bool:
        """Whether the chain's moving bodies have mass properties (URDF ``<inertial>``s)."""
    def rnea(
        self,
        q: ArrayLike,
        v: ArrayLike,
        a: ArrayLike,
        gravity: Tuple[float, float, float] = (0.0, 0.0, -9.81),
    ) -> FloatArray:
        """Inverse dynamics (recursive Newton-Euler): the joint torques (dof,) that give q the
        velocity v and acceleration a under ``gravity`` (m/s^2, base frame). Links on fixed or
        locked joints are lumped into the bodies that carry them: Pinocchio's ``rnea`` on the
        robot with the chain's other joints locked at 0. (N, dof) in and out for a batch.
        Raises InputError for a wrong length or a non-finite value."""
    def gravity_torques(
        self, q: ArrayLike, gravity: Tuple[float, float, float] = (0.0, 0.0, -9.81)
    ) -> FloatArray:
        """The torques (dof,) that hold q at rest against ``gravity``; (N, dof) for a batch."""
    @property
    def mid(self) -> List[float]:
        """The middle of every joint range (0 for a continuous joint): the default start."""
    @property
    def base(self) -> Optional[str]:
        """The base link (None: the robot's root)."""
    @property
    def tip(self) -> str:
        """The tip link or frame."""
    @property
    def robot(self) -> Robot:
        """The robot this chain was cut from."""
    @property
    def warnings(self) -> List[str]:
        """What loading the chain's joints warned about."""
    def fk(self, q: ArrayLike) -> Tuple[FloatArray, FloatArray]:
        """The tip's position (3,) and rotation (3, 3) at q (dof,); for q (N, dof), positions
        (N, 3) and rotations (N, 3, 3). Raises InputError for a wrong length or a non-finite q."""
    def jacobian(self, q: ArrayLike) -> FloatArray:
        """The geometric Jacobian (6, dof) at q: rows vx vy vz wx wy wz (linear rows first),
        axes of the base's frame, the linear rows at the tip's origin; (N, 6, dof) for a batch."""
    def random_targets(self, count: int, seed: int = 1) -> Tuple[FloatArray, FloatArray]:
        """``count`` reachable pose targets, positions (count, 3) and rotations (count, 3, 3):
        the tip's pose at postures drawn uniformly inside the limits (``pmp reach --random``)."""

def reach(
    chain: Chain,
    positions: ArrayLike,
    rotations: Optional[ArrayLike] = None,
    mode: Literal["pose", "position"] = "pose",
    *,
    start: Union[Literal["mid", "zero"], ArrayLike, None] = None,
    duration: Optional[float] = None,
    tolerance: Optional[float] = None,
    attempts: Optional[int] = None,
    budget: Optional[int] = None,
    gains: Union[Mapping[str, float], Sequence[float], None] = None,
    threads: Optional[int] = None,
    chunk: Optional[int] = None,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> Dict[str, Any]:
    """Reaches the chain's tip to each target by a covert PMP gesture (``pmp reach --help``
    explains the method and the defaults), on ``threads`` threads (default: every core)
    without holding the GIL.

    ``positions`` (N, 3) in metres in the chain's base frame, ``rotations`` (N, 3, 3) in pose
    mode; one target (3,) gives results without the batch axis. ``start``: "mid" (default),
    "zero" or a posture. ``gains``: a dict of k1, k2, k3, k4, k_rom, gamma, or the six values.

    Returns a dict of arrays, one entry per target: ``reached`` (bool), ``q`` (N, dof),
    ``position_error_m``, ``orientation_error_rad`` (NaN in position mode), ``within_limits``
    (bool), ``micros``, ``evaluations``, ``attempts``; ``errors`` (a list: None, or why the
    gesture failed) and ``wall_micros`` (the whole batch).

    The batch runs in chunks: ``chunk`` targets each (default: about 20 ms of work each, sized
    by the rate measured so far). Between two chunks, on the calling thread, ``progress(done,
    total)`` is called if given, and Python's signal handlers run: Ctrl-C raises
    ``KeyboardInterrupt`` within one chunk, with a note of how many targets were done."""

def run_scenario(
    path: PathLike,
    out: Optional[PathLike] = None,
    *,
    trajectory_rate: Optional[float] = None,
    trajectory_out: Optional[PathLike] = None,
) -> Tuple[Any, ...]:
    """Runs a scenario file (``scenarios/README.md``): ``(report, record)``, report.json as a
    dict and record.csv's columns as float64 arrays under its headers (NaN for an empty cell).
    With ``out``, also writes report.json and record.csv there, as ``pmp run`` does.

    With ``trajectory_rate`` (Hz) or ``trajectory_out`` (a ``.csv`` or ``.json`` file, written
    as ``pmp run --trajectory`` writes it; 1000 Hz if no rate is given), returns ``(report,
    record, trajectory)``: ``{body: {"joint_names": [...], "t": (N,), "positions": (N, dof),
    "velocities": (N, dof), "accelerations": (N, dof)}}``, the gesture resampled at that rate
    (quintic Hermite through the recorded q, q̇), its last point at the gesture's end. A rate
    that is not positive and finite, or another extension, raises InputError before the run.

    Raises InputError for a malformed scenario, GestureError for a gesture that failed,
    FileNotFoundError for a missing file. The run checks Python's signals every 20 ms of
    work: Ctrl-C raises ``KeyboardInterrupt`` (noted with the gesture time reached); so do
    :class:`Scene`'s ``run`` and the timing run of :class:`Controller`."""

def run_scenario_str(
    toml_text: str,
    base_dir: PathLike = ".",
    out: Optional[PathLike] = None,
    *,
    trajectory_rate: Optional[float] = None,
    trajectory_out: Optional[PathLike] = None,
) -> Tuple[Any, ...]:
    """Runs a scenario given as TOML text; relative paths resolve in ``base_dir``. The
    trajectory arguments are :func:`run_scenario`'s."""

def _restore_robot(builtin: str, text: Optional[str], dir: Optional[PathLike], path: Optional[PathLike]) -> Robot: ...
def _restore_chain(robot: Robot, tip: str, base: Optional[str]) -> Chain: ...
def _scene_toml(json_text: str) -> str: ...
def _signal_checks() -> int:
    """How many times pmp's long calls have checked Python's signals in this process."""
def _run_scene(
    toml_text: str,
    base_dir: PathLike,
    fields: List[Tuple[Any, ...]],
    out: Optional[PathLike] = None,
    trajectory_rate: Optional[float] = None,
    trajectory_out: Optional[PathLike] = None,
) -> Tuple[Any, ...]: ...
