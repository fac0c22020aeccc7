"""Type stubs of clamp's native module (clamp._clamp); everything here is re-exported by
``import clamp``. Arrays are row per sample; keyword arguments and defaults are the CLI's."""

from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
#: Whether this build has the C++ side: GTSAM's optimisers (backend="gtsam") and FCL.
HAS_GTSAM: bool

Path = Union[str, PathLike]
ArrayLike = npt.ArrayLike
Array = npt.NDArray[np.float64]

# ---- learning (python/src/learning.rs) ----

class Demonstration:
    """One recorded demonstration: sample times, positions and, when recorded, velocities."""

    def __init__(
        self,
        positions: ArrayLike,
        *,
        times: Optional[ArrayLike] = None,
        dt: Optional[float] = None,
        velocities: Optional[ArrayLike] = None,
        name: str = "demonstration",
    ) -> None:
        """From arrays: ``positions`` ``(T, k)`` and either ``times`` ``(T,)`` (strictly
        increasing, seconds) or a sample period ``dt``; ``velocities`` ``(T, k)`` if recorded."""
    @property
    def name(self) -> str: ...
    @property
    def times(self) -> Array:
        """Sample times, seconds, ``(T,)``."""
    @property
    def positions(self) -> Array:
        """Positions, ``(T, k)``."""
    @property
    def velocities(self) -> Optional[Array]:
        """Velocities, ``(T, k)``, or None when the input had none."""
    @property
    def dims(self) -> int: ...
    @property
    def num_samples(self) -> int: ...
    @property
    def duration(self) -> float: ...
    def __len__(self) -> int: ...

def demonstrations(
    positions: ArrayLike,
    *,
    times: Optional[ArrayLike] = None,
    dt: Optional[float] = None,
    velocities: Optional[ArrayLike] = None,
    names: Optional[Sequence[str]] = None,
) -> List[Demonstration]:
    """Demonstrations from arrays of equal shape: ``positions`` ``(M, T, k)``; ``times``
    ``(T,)`` (shared) or ``(M, T)``, or ``dt``; ``velocities`` ``(M, T, k)``."""

def load_demonstrations(
    paths: Union[Path, Sequence[Path]],
    *,
    dt: Optional[float] = None,
    time_column: str = "t",
    pos_columns: Optional[Sequence[str]] = None,
    vel_columns: Optional[Sequence[str]] = None,
) -> List[Demonstration]:
    """Reads demonstrations as ``clamp learn DEMOS...``: folders of CSV files, CSV, JSON or NPY
    files (docs/demonstrations.md)."""

class TrainingSet:
    """Demonstrations aligned in time and resampled onto N + 1 support states."""

    def __init__(self, states: ArrayLike, dt: float, *, names: Optional[Sequence[str]] = None) -> None:
        """From aligned states ``(M, N + 1, 2k)``, rows [p; ṗ] at t_i = i·dt."""
    @property
    def delta_t(self) -> float: ...
    @property
    def names(self) -> List[str]: ...
    @property
    def dims(self) -> int: ...
    @property
    def num_demos(self) -> int: ...
    @property
    def num_states(self) -> int: ...
    @property
    def states(self) -> Array:
        """``(M, N + 1, 2k)``."""
    @property
    def times(self) -> Array:
        """``(N + 1,)``."""

Demos = Union[Path, Sequence[Path], Sequence[Demonstration], ArrayLike, TrainingSet]

def prepare(
    demos: Demos,
    *,
    align: str = "dtw",
    reference: Optional[int] = None,
    states: Optional[int] = None,
    dt: Optional[float] = None,
    time_column: str = "t",
    pos_columns: Optional[Sequence[str]] = None,
    vel_columns: Optional[Sequence[str]] = None,
) -> TrainingSet:
    """Aligns ("dtw" onto the reference, or "none") and resamples demonstrations, as
    ``clamp learn`` does before learning."""

def learn(
    demos: Demos,
    *,
    align: str = "dtw",
    reference: Optional[int] = None,
    states: Optional[int] = None,
    dt: Optional[float] = None,
    time_column: str = "t",
    pos_columns: Optional[Sequence[str]] = None,
    vel_columns: Optional[Sequence[str]] = None,
    lambda_: float = 1e-10,
    coupling: str = "per-axis",
    variance_floor: float = 1e-6,
    leave_one_out: bool = True,
    auto: bool = False,
    demo_scenes: Optional[Union[Path, Sequence[Path]]] = None,
    obstacle_epsilon: Optional[float] = None,
    obstacle_sigma: Optional[float] = None,
) -> "Skill":
    """Learns a skill, as ``clamp learn``. ``demos``: paths, a list of Demonstration, an
    ``(M, T, k)`` array with ``dt``, or a TrainingSet. ``auto`` chooses λ and the coupling by
    leave-one-out reproduction. ``demo_scenes``: the scene (or field) file every demonstration
    was recorded in, or a list with one per demonstration; samples closer than
    ``obstacle_epsilon`` (default 0.3 m) to its obstacles weigh less (σ ``obstacle_sigma``,
    default 0.001), as ``clamp learn --demo-scene(s)``."""

class Skill:
    """A learned skill: CLAMP's Gaussian-process prior over the end effector's trajectory.
    States are rows [p; ṗ] of 2k values at t_i = i·Δt."""

    @staticmethod
    def load(path: Path) -> "Skill":
        """Reads a skill file written by ``clamp learn`` or :meth:`save`."""
    def save(self, path: Path) -> None:
        """Writes the skill file ``clamp learn --out`` writes."""
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(text: str) -> "Skill": ...
    @property
    def dims(self) -> int: ...
    @property
    def delta_t(self) -> float: ...
    @property
    def num_states(self) -> int: ...
    @property
    def num_intervals(self) -> int: ...
    @property
    def num_demos(self) -> int: ...
    @property
    def lambda_(self) -> float: ...
    @property
    def coupling(self) -> str: ...
    @property
    def duration(self) -> float: ...
    @property
    def times(self) -> Array: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def demo_scores(self) -> List[Dict[str, Any]]:
        """[{"name", "log_likelihood", "leave_one_out"}] per demonstration."""
    @property
    def leave_one_out(self) -> Array:
        """``(M,)``, NaN where a demonstration has no leave-one-out score."""
    @property
    def demonstrations(self) -> Optional[TrainingSet]: ...
    @property
    def initial_mean(self) -> Array:
        """μ₀, ``(2k,)``."""
    @property
    def initial_covariance(self) -> Array:
        """Q₀, ``(2k, 2k)``."""
    @property
    def transitions(self) -> Array:
        """Φ_i, ``(N, 2k, 2k)``."""
    @property
    def biases(self) -> Array:
        """u_i, ``(N, 2k)``."""
    @property
    def noise_covariances(self) -> Array:
        """Q_i, ``(N, 2k, 2k)``."""
    @property
    def mean(self) -> Array:
        """The prior mean, ``(N + 1, 2k)``."""
    @property
    def mean_positions(self) -> Array:
        """``(N + 1, k)``."""
    def marginal_covariances(self) -> Array:
        """``(N + 1, 2k, 2k)``."""
    def precision(self) -> Array:
        """The dense precision of the whole trajectory, ``(2k(N + 1), 2k(N + 1))``."""
    def sample(self, count: int = 1, *, seed: int = 1) -> Array:
        """``(count, N + 1, 2k)``; the draws of ``clamp prior --samples COUNT --seed SEED``."""
    def log_likelihood(self, states: ArrayLike) -> float:
        """log N(X; μ, K) of ``states`` ``(N + 1, 2k)``."""
    def transition_log_likelihood(self, states: ArrayLike) -> float:
        """The motion's log-likelihood without the first state's term (the check's score)."""
    def summary(self) -> Dict[str, Any]:
        """What ``clamp prior --json`` prints."""
    def update(
        self,
        demos: Demos,
        *,
        dt: Optional[float] = None,
        time_column: str = "t",
        pos_columns: Optional[Sequence[str]] = None,
        vel_columns: Optional[Sequence[str]] = None,
        weights: Optional[ArrayLike] = None,
        leave_one_out: bool = True,
    ) -> "Skill":
        """The skill with ``demos`` added, as ``clamp learn --update``: equal to learning from
        all demonstrations at once. ``weights`` ``(M, N)`` weighs each new demonstration per
        interval."""
    def plot(
        self,
        path: Path,
        *,
        samples: int = 0,
        seed: int = 1,
        width: int = 1800,
        height: Optional[int] = None,
    ) -> None:
        """Draws the prior (the paper's Figure 4) as ``clamp prior --plot``, .png or .svg."""

# ---- robots (python/src/robots.rs) ----

def builtin_robots() -> Dict[str, str]:
    """The built-in robots, {name: description}, in the order ``clamp --help`` lists them."""

class Robot:
    """A robot model: joints, limits, body spheres, collision shapes and kinematics."""

    def __init__(
        self,
        robot: Path,
        *,
        base_link: Optional[str] = None,
        tip_link: Optional[str] = None,
        hold: Optional[Mapping[str, float]] = None,
        package: Optional[Mapping[str, Path]] = None,
    ) -> None:
        """A built-in name, a robot file (.json) or a URDF (.urdf), as ``--robot``."""
    @property
    def name(self) -> str: ...
    @property
    def dof(self) -> int:
        """n, the number of planned joints."""
    @property
    def workspace_dim(self) -> int:
        """k: 2 for planar robots, 3 otherwise."""
    @property
    def warnings(self) -> List[str]: ...
    @property
    def joint_names(self) -> List[str]:
        """The planned joints, base to tip."""
    @property
    def joint_kinds(self) -> List[str]:
        """"revolute" or "prismatic" per joint."""
    @property
    def link_names(self) -> List[str]:
        """The link frame each joint moves."""
    @property
    def lower_limits(self) -> Optional[Array]:
        """``(n,)``, -inf for a joint without; None when no joint has one."""
    @property
    def upper_limits(self) -> Optional[Array]:
        """``(n,)``, inf for a joint without; None when no joint has one."""
    @property
    def velocity_limits(self) -> Optional[Array]:
        """``(n,)``, inf for a joint without; None when no joint has one."""
    @property
    def acceleration_limits(self) -> Optional[Array]:
        """``(n,)``, inf for a joint without; None when no joint has one (URDF has no field)."""
    def with_limits(
        self,
        *,
        velocity: Union[float, ArrayLike, None] = None,
        acceleration: Union[float, ArrayLike, None] = None,
    ) -> "Robot":
        """The robot with its velocity and/or acceleration limits replaced, as ``--max-velocity``
        and ``--max-acceleration``: one value for every joint or one per joint, each > 0."""
    @property
    def held_joints(self) -> Dict[str, float]:
        """Joints not planned, {joint: value held at}."""
    @property
    def num_spheres(self) -> int:
        """S, the number of body spheres."""
    @property
    def sphere_radii(self) -> Array:
        """``(S,)``, metres."""
    @property
    def sphere_links(self) -> npt.NDArray[np.uintp]:
        """``(S,)``, the link index each sphere rides on."""
    def fk(self, q: ArrayLike) -> Array:
        """The end-effector position p(q), ``(k,)``."""
    def fk_report(self, q: ArrayLike, vel: Optional[ArrayLike] = None) -> Dict[str, Any]:
        """What ``clamp fk --json`` prints, the same keys and numbers."""
    def link_origins(self, q: ArrayLike) -> Array:
        """Every link frame's world origin, ``(n, 3)``."""
    def sphere_centers(self, q: ArrayLike) -> Array:
        """Every body sphere's world centre, ``(S, 3)``."""
    def tool_pose(self, q: ArrayLike) -> Dict[str, Any]:
        """{"link", "position", "quaternion_xyzw", "rpy"} of the tool frame."""
    def jacobian(self, q: ArrayLike) -> Array:
        """∂p/∂q of the end-effector position, ``(k, n)``."""
    def sphere_jacobians(self, q: ArrayLike) -> Array:
        """∂c_s/∂q of every body sphere's centre, ``(S, 3, n)``."""
    def ik(self, position: ArrayLike, seed: Optional[ArrayLike] = None) -> Array:
        """``(n,)`` reaching ``position`` ``(k,)`` by the IK of ``reproduce --start-pos``."""

# ---- obstacles (python/src/obstacles.rs) ----

def dataset_names() -> List[str]:
    """The datasets ``Scene.dataset`` and ``--dataset`` know."""

class Scene:
    """Obstacles as shapes (docs/scenes.md), or a GPMP2 dataset's boxes on its grid."""

    def __init__(self, scene: Mapping[str, Any], *, base: Path = "") -> None:
        """From a dict in the scene-file format; mesh paths relative to ``base``."""
    @staticmethod
    def from_dict(scene: Mapping[str, Any], *, base: Path = "") -> "Scene":
        """The same as ``Scene(scene, base=base)``."""
    @staticmethod
    def load(path: Path) -> "Scene":
        """Reads a JSON scene file, as ``--scene``."""
    @staticmethod
    def dataset(name: str) -> "Scene":
        """A GPMP2 dataset by name, as ``--dataset``."""
    @property
    def dims(self) -> int:
        """2 or 3."""
    @property
    def num_shapes(self) -> int: ...
    @property
    def bounds(self) -> Optional[Array]:
        """``(2, d)``, rows min and max; None without obstacles."""
    @property
    def grid(self) -> Optional[Dict[str, Any]]:
        """{"origin", "cell_size", "dims"} of the scene's own grid, or None."""
    @property
    def method(self) -> str:
        """"exact" or "occupancy"."""
    @property
    def dataset_name(self) -> Optional[str]: ...
    def field(
        self,
        *,
        cell_size: float = 0.01,
        margin: float = 0.2,
        include: Optional[ArrayLike] = None,
    ) -> "Field":
        """The signed distance field, as ``clamp sdf --scene`` (``include``: ``(2, d)``)."""

class Field:
    """A signed distance field on a 2-D or 3-D grid, interpolated as GPMP2 does."""

    @staticmethod
    def load(path: Path) -> "Field":
        """Reads clamp's binary format, .npy (+ .npy.json) or GPMP2's .vol."""
    @staticmethod
    def from_array(values: ArrayLike, origin: ArrayLike, cell_size: float) -> "Field":
        """``values[i, j(, k)]`` is node (i, j(, k)) at ``origin + (i, j(, k)) * cell_size``."""
    def save(self, path: Path) -> None:
        """Writes the field as ``clamp sdf --out``, the format by the extension."""
    @property
    def dims(self) -> int:
        """2 or 3."""
    @property
    def origin(self) -> Array:
        """Node 0, ``(d,)``."""
    @property
    def upper(self) -> Array:
        """The last node, ``(d,)``."""
    @property
    def cell_size(self) -> float: ...
    @property
    def shape(self) -> List[int]:
        """Nodes per axis, x first."""
    @property
    def values(self) -> Array:
        """The node values, ``shape``, indexed x first."""
    def distance(self, points: ArrayLike) -> Union[float, Array]:
        """A float for one point ``(d,)``, ``(P,)`` for ``(P, d)``."""
    def gradient(self, points: ArrayLike) -> Array:
        """``(d,)`` for one point ``(d,)``, ``(P, d)`` for ``(P, d)``."""
    def probe(self, point: ArrayLike) -> Dict[str, Any]:
        """What ``clamp sdf --probe POINT --json`` reports: point, distance, gradient, in_range."""

class Environment:
    """A problem's obstacles: the signed distance field and, where there is one, the scene."""

    def __init__(self, field: Field, scene: Optional[Scene] = None) -> None:
        """From a field and, optionally, the scene it was built from."""
    @staticmethod
    def load(
        *,
        scene: Optional[Path] = None,
        dataset: Optional[str] = None,
        sdf: Optional[Path] = None,
        robot: Union[Robot, str, None] = None,
        grid_margin: float = 0.2,
        grid_covers_reach: bool = False,
    ) -> "Environment":
        """Exactly one of ``scene``, ``dataset`` or ``sdf``, as ``--scene``, ``--dataset``,
        ``--sdf``."""
    @property
    def field(self) -> Field: ...
    @property
    def scene(self) -> Optional[Scene]:
        """None for a saved field."""

# ---- reproduce, plan (python/src/solving.rs) ----

class Trajectory:
    """Joint positions and velocities on N + 1 support states at t_i = i·Δt."""

    def __init__(self, positions: ArrayLike, velocities: ArrayLike, dt: float) -> None:
        """From ``positions`` and ``velocities``, both ``(N + 1, n)``, and Δt in seconds."""
    @staticmethod
    def load(path: Path) -> "Trajectory":
        """Reads a trajectory CSV (t, q1..qn, qd1..qdn; other columns ignored)."""
    def save(self, path: Path, robot: Union[Robot, str, None] = None) -> None:
        """Writes what ``clamp reproduce --out`` writes (with a robot, its end effector too)."""
    def end_effector(self, robot: Union[Robot, str]) -> Array:
        """The end effector's position at every support state, ``(N + 1, k)``."""
    @property
    def positions(self) -> Array:
        """``(N + 1, n)``."""
    @property
    def velocities(self) -> Array:
        """``(N + 1, n)``."""
    @property
    def times(self) -> Array:
        """``(N + 1,)``, seconds."""
    @property
    def delta_t(self) -> float: ...
    @property
    def num_states(self) -> int: ...
    @property
    def dof(self) -> int: ...
    def __len__(self) -> int: ...
    @property
    def duration(self) -> float:
        """N·Δt, seconds."""
    def sample(self, rate: float) -> "DenseTrajectory":
        """The GP mean at ``rate`` Hz (t = k / rate and the last state), as ``--rate``."""
    def sample_at(self, times: ArrayLike) -> "DenseTrajectory":
        """The GP mean at ``times`` (s, increasing, within [0, duration])."""
    def retime(
        self,
        robot: Union[Robot, str],
        *,
        velocity_scaling: float = 1.0,
        acceleration_scaling: float = 1.0,
        allow_speedup: bool = False,
    ) -> "Retiming":
        """Uniformly slowed (or sped up) to the robot's limits on the GP mean, as ``--retime``."""
    def peaks(self) -> Dict[str, Array]:
        """Exact peak |q̇| and |q̈| per joint on the GP mean: ``velocity``, ``velocity_time``,
        ``acceleration``, ``acceleration_time``, each ``(n,)``."""

class DenseTrajectory:
    """Positions, velocities and accelerations at increasing times (a controller's samples)."""

    def __init__(
        self,
        times: ArrayLike,
        positions: ArrayLike,
        velocities: ArrayLike,
        accelerations: ArrayLike,
        *,
        joint_names: Optional[Sequence[str]] = None,
    ) -> None:
        """From ``times`` ``(T,)`` and three ``(T, n)`` arrays, T ≥ 2."""
    @staticmethod
    def load(path: Path) -> "DenseTrajectory":
        """Reads .csv, .json (clamp's or ROS) or .yaml/.yml (ROS), with the file's joint names."""
    @staticmethod
    def from_string(text: str, format: str) -> "DenseTrajectory":
        """Parses ``to_string``'s text; ``format`` is "csv", "json", "ros-yaml" or "ros-json"."""
    def save(
        self, path: Path, format: Optional[str] = None, joint_names: Optional[Sequence[str]] = None
    ) -> None:
        """Writes what ``--export`` writes; the format from the file name by default."""
    def to_string(self, format: str, joint_names: Optional[Sequence[str]] = None) -> str:
        """The text ``save`` writes in ``format``."""
    def with_joint_names(self, joint_names: Sequence[str]) -> "DenseTrajectory":
        """The same samples with the joints named."""
    def peaks(self) -> Dict[str, Array]:
        """Peak |q̇| and |q̈| per joint among the samples: ``velocity``, ``velocity_time``,
        ``acceleration``, ``acceleration_time``, each ``(n,)``."""
    def animate(
        self,
        robot: Union[Robot, str],
        path: Path,
        *,
        scene: Union[Scene, Path, None] = None,
        dataset: Optional[str] = None,
        title: Optional[str] = None,
        fps: float = 20.0,
        width: int = 640,
        height: int = 480,
        max_frames: int = 400,
    ) -> Dict[str, Any]:
        """A GIF (or an MP4, through ffmpeg) of the robot moving, as ``--animate``."""
    def view(
        self,
        robot: Union[Robot, str],
        path: Path,
        *,
        scene: Union[Scene, Path, None] = None,
        dataset: Optional[str] = None,
        title: Optional[str] = None,
    ) -> Dict[str, Any]:
        """A self-contained HTML page to orbit and scrub the motion, as ``--view``."""
    @property
    def times(self) -> Array:
        """``(T,)``, seconds."""
    @property
    def positions(self) -> Array:
        """``(T, n)``."""
    @property
    def velocities(self) -> Array:
        """``(T, n)``."""
    @property
    def accelerations(self) -> Array:
        """``(T, n)``."""
    @property
    def rate(self) -> Optional[float]:
        """Hz when the samples are equally spaced (but a shorter last step), else None."""
    @property
    def duration(self) -> float:
        """The last sample's time, seconds."""
    @property
    def dof(self) -> int: ...
    @property
    def joint_names(self) -> List[str]:
        """One per joint, or empty."""
    def __len__(self) -> int: ...

class Retiming:
    """What ``Trajectory.retime`` did."""

    @property
    def trajectory(self) -> Trajectory:
        """The retimed support states."""
    @property
    def factor(self) -> float:
        """New duration / old duration."""
    @property
    def duration_before(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def shortest_factor(self) -> float:
        """The smallest factor within every limit."""
    @property
    def limiting(self) -> Optional[Dict[str, Any]]:
        """``joint``, ``name``, ``kind`` ("velocity"/"acceleration"), ``peak``, ``limit``,
        ``time``; None for a trajectory that does not move."""

class Solve:
    """One reproduction or plan: the trajectory, the report, the check and any failure."""

    @property
    def trajectory(self) -> Trajectory:
        """The optimiser's answer."""
    @property
    def initial(self) -> Trajectory:
        """Where the optimiser started."""
    @property
    def report(self) -> Dict[str, Any]:
        """What ``--report`` writes: the same keys and numbers."""
    @property
    def check(self) -> Optional[Dict[str, Any]]:
        """What ``clamp check --json`` prints, or None when not asked for."""
    @property
    def end_effector(self) -> Optional[Array]:
        """``(N + 1, k)``; None without a robot."""
    @property
    def failure(self) -> Optional[str]:
        """None, or "in_collision", "outside_limits", "orientation_outside_tolerance" (CLI exit
        3), "not_converged" (exit 4)."""
    @property
    def failure_message(self) -> Optional[str]:
        """The failure as the CLI words it."""
    @property
    def converged(self) -> bool: ...
    @property
    def iterations(self) -> int: ...
    @property
    def initial_error(self) -> float: ...
    @property
    def final_error(self) -> float: ...

Init = Union[str, Tuple[str, ArrayLike, ArrayLike]]

def reproduce(
    skill: Union[Skill, Path],
    robot: Union[Robot, str],
    environment: Optional[Environment] = None,
    *,
    start_conf: Optional[ArrayLike] = None,
    start_pos: Optional[ArrayLike] = None,
    seed_conf: Optional[ArrayLike] = None,
    goal_pos: Optional[ArrayLike] = None,
    goal_conf: Optional[ArrayLike] = None,
    via: Optional[Sequence[Tuple[float, ArrayLike]]] = None,
    init: Optional[Init] = None,
    keep_orientation: Optional[str] = None,
    orientation_tolerance: float = 5.0,
    epsilon: float = 0.05,
    cost_sigma: float = 0.05,
    obs_check_inter: int = 0,
    self_collision: str = "auto",
    self_epsilon: float = 0.02,
    self_cost_sigma: float = 0.05,
    joint_limits: bool = True,
    limit_margin: float = 0.01,
    velocity_limit_margin: float = 0.01,
    qc: float = 1.0,
    fix_sigma: float = 1e-6,
    solver: str = "corrected",
    optimizer: str = "lm",
    max_iter: Optional[int] = None,
    lambda_initial: Optional[float] = None,
    backend: str = "gtsam",
    cross_check: bool = False,
    check: bool = True,
    scene: Optional[Path] = None,
    dataset: Optional[str] = None,
    sdf: Optional[Path] = None,
    grid_margin: float = 0.2,
    grid_covers_reach: bool = False,
    plot: Optional[Path] = None,
) -> Solve:
    """``clamp reproduce``: the skill from a new start; ``init`` None/"track" or
    ("straight", qa, qb)."""

def plan(
    robot: Union[Robot, str, None],
    start_conf: ArrayLike,
    goal_conf: Optional[ArrayLike] = None,
    environment: Optional[Environment] = None,
    *,
    goal_pos: Optional[ArrayLike] = None,
    goal_pose: Optional[ArrayLike] = None,
    keep_orientation: Optional[str] = None,
    orientation_tolerance: float = 5.0,
    start_vel: Optional[ArrayLike] = None,
    goal_vel: Optional[ArrayLike] = None,
    epsilon: float = 0.2,
    cost_sigma: float = 0.1,
    obs_check_inter: int = 5,
    self_collision: str = "auto",
    self_epsilon: float = 0.02,
    self_cost_sigma: float = 0.05,
    joint_limits: bool = True,
    limit_margin: float = 0.01,
    velocity_limit_margin: float = 0.01,
    total_time: float = 1.0,
    steps: int = 10,
    qc: Union[float, Sequence[float], None] = None,
    prior_sigma: float = 1e-4,
    optimizer: str = "dogleg",
    max_iter: int = 50,
    rel_thresh: float = 1e-2,
    lambda_initial: float = 100.0,
    delta_initial: float = 0.2,
    backend: str = "gtsam",
    cross_check: bool = False,
    check: bool = True,
    scene: Optional[Path] = None,
    dataset: Optional[str] = None,
    sdf: Optional[Path] = None,
    grid_margin: float = 0.2,
    grid_covers_reach: bool = False,
    vehicle_dynamics: Optional[float] = None,
) -> Solve:
    """``clamp plan`` with GPMP2's defaults; ``qc`` None is 1 (Qc = I); the goal is
    ``goal_conf`` and/or the tool's ``goal_pos`` (k,) or ``goal_pose`` (x, y, z, roll, pitch,
    yaw); ``keep_orientation`` "x", "y", "z" or "all" holds the start's tool orientation.
    A robot on a mobile base (docs/mobile.md) takes x, y, θ then its arm's joints;
    ``vehicle_dynamics`` σ keeps it from sliding sideways (GPMP2's VehicleDynamicsFactor)."""

def batch(
    skill: Union[Skill, Path],
    robot: Union[Robot, str],
    scenarios: Union[Path, Sequence[Mapping[str, Any]]],
    out_dir: Path,
    *,
    epsilon: float = 0.05,
    cost_sigma: float = 0.05,
    obs_check_inter: int = 0,
    self_collision: str = "auto",
    self_epsilon: float = 0.02,
    self_cost_sigma: float = 0.05,
    joint_limits: bool = True,
    limit_margin: float = 0.01,
    velocity_limit_margin: float = 0.01,
    qc: float = 1.0,
    fix_sigma: float = 1e-6,
    solver: str = "corrected",
    optimizer: str = "lm",
    max_iter: Optional[int] = None,
    lambda_initial: Optional[float] = None,
    backend: str = "gtsam",
    cross_check: bool = False,
    grid_margin: float = 0.2,
    grid_covers_reach: bool = False,
) -> Dict[str, Any]:
    """``clamp reproduce --batch FILE --out-dir DIR``: returns what summary.json holds."""

# ---- check (python/src/checking.rs) ----

def check(
    robot: Union[Robot, str],
    trajectory: Union[Trajectory, DenseTrajectory, Path],
    *,
    scene: Optional[Path] = None,
    dataset: Optional[str] = None,
    environment: Optional[Environment] = None,
    skill: Union[Skill, Path, None] = None,
    states_per_interval: int = 10,
    min_clearance: float = 0.0,
    engine: Optional[str] = None,
    self_collision: str = "auto",
    keep_orientation: Optional[str] = None,
    orientation_tolerance: float = 5.0,
) -> Dict[str, Any]:
    """``clamp check``: returns what ``clamp check --json`` prints. A ``DenseTrajectory`` (or an
    exported file) is checked sample by sample; ``skill`` is then refused."""

# ---- evaluate, batch (python/src/evaluating.rs) ----

def evaluate(
    demos: Union[Path, Sequence[Path], Sequence[Demonstration], ArrayLike],
    *,
    align: str = "dtw",
    reference: Optional[int] = None,
    states: Optional[int] = None,
    dt: Optional[float] = None,
    time_column: str = "t",
    pos_columns: Optional[Sequence[str]] = None,
    vel_columns: Optional[Sequence[str]] = None,
    lambda_: float = 1e-10,
    coupling: str = "per-axis",
    variance_floor: float = 1e-6,
    robot: Union[Robot, str, None] = None,
    seed_conf: Optional[ArrayLike] = None,
    goal: bool = False,
    loo: bool = False,
    basis: int = 30,
    grid: Union[Mapping[str, Sequence[Any]], Sequence[str], None] = None,
    nested: bool = False,
) -> Dict[str, Any]:
    """Leave-one-out evaluation with the mean and ProMP baselines, as ``clamp evaluate --json``:
    the dict with robot, goal, promp_basis, evaluations ([{settings, evaluation}]), default and
    best. ``nested=True``: nested leave-one-out of the settings search, as ``clamp evaluate
    --nested --json`` (default, candidates, margin, folds, auto_mean, default_mean,
    relative_difference)."""

def demo(
    out: Path = "clamp-demo",
    *,
    backend: str = "rust",
    solver: str = "corrected",
    cross_check: bool = False,
) -> Dict[str, Any]:
    """The built-in box-closing example, as ``clamp demo --out OUT``: writes its files into
    ``out`` and returns summary.json's dict."""
