"""NDT-based LiDAR odometry and graph SLAM over numpy arrays (docs/python.md)."""
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

Points = npt.ArrayLike  # N x 3 or N x 4 (x, y, z[, intensity]), any real dtype
ConfigLike = Union[None, str, Dict[str, Any], "Config"]  # a Config, YAML text or a dict of run --config's keys

class FileError(OSError): ...

class RegisterResult:
    transform: np.ndarray  # 4 x 4, source into target
    converged: bool
    reliable: bool
    verdict: str
    inlier_fraction: float
    median_residual_m: float
    conditioning: float
    second_start_m: float
    second_start_deg: float
    iterations: int
    score: float
    nvtl: float
    matched_fraction: float
    hessian: np.ndarray  # 6 x 6, tx ty tz rx ry rz
    time_s: float
    target_time_s: float
    verify_time_s: float
    source_points: int
    target_points: int

class RunResult:
    times: np.ndarray  # N
    poses: np.ndarray  # N x 4 x 4, after the pose graph
    odometry: np.ndarray  # N x 4 x 4, chained odometry
    reliability: Dict[str, np.ndarray]  # reliability.csv's columns
    sensor: str
    world_frame: str
    keyframes: int
    unreliable_matches: int
    loops_accepted: int
    warnings: List[str]
    map: np.ndarray  # N x 3, map.pcd's points (0.2 m voxel centroids)

class Odometry:
    def __init__(self, mode: Optional[str] = None, config: ConfigLike = None, sensor: str = "auto") -> None: ...
    def register_frame(self, points: Points, timestamp: Optional[float] = None,
                       timestamps: Optional[npt.ArrayLike] = None) -> np.ndarray: ...
    @property
    def poses(self) -> np.ndarray: ...
    @property
    def local_map(self) -> np.ndarray: ...
    @property
    def last_reliable(self) -> bool: ...
    @property
    def last_verdict(self) -> str: ...
    def finish(self) -> RunResult: ...

def register(source: Points, target: Points, guess: Optional[npt.ArrayLike] = None,
             resolutions: Optional[Sequence[float]] = None, voxel: float = 0.2, coarse_stride: int = 4,
             verify: bool = True, threads: int = 1, neighbors: str = "", epsilon: float = 0.01,
             step: float = 0.1, max_iterations: int = 35, min_points: int = 5, eigen_ratio: float = 0.01,
             outlier_ratio: float = 0.55) -> RegisterResult: ...
def run(input: Union[str, Iterable[Any]], mode: Optional[str] = None, config: ConfigLike = None, sensor: str = "auto",
        out: Optional[str] = None) -> RunResult: ...
def urbanization(buildings: str, positions: npt.ArrayLike, origin: Optional[Sequence[float]] = None,
                 height_field: str = "height", default_height: Optional[float] = None, crs: str = "",
                 step_deg: float = 1.0) -> Dict[str, Any]: ...
class SimulatedDrive:
    def __iter__(self) -> "SimulatedDrive": ...
    def __next__(self) -> Tuple[Any, ...]: ...  # (t, points, pose[, point_times])
    def __len__(self) -> int: ...

def simulate(scenario: str, seed: int = 1, duration: Optional[float] = None, lidar: str = "",
             point_times: bool = False) -> SimulatedDrive: ...
def default_config(mode: str = "default") -> Dict[str, Any]: ...
def read_scan(path: str) -> np.ndarray: ...
def read_trajectory(path: str, format: str = "tum", calib: str = "", times: str = "") -> Tuple[np.ndarray, np.ndarray]: ...
def evaluate(estimate: Tuple[npt.ArrayLike, npt.ArrayLike], ground_truth: Tuple[npt.ArrayLike, npt.ArrayLike],
             align: str = "initial", at: str = "gt", max_dt: float = 0.5) -> Dict[str, Any]: ...
def write_trajectory(path: str, times: npt.ArrayLike, poses: npt.ArrayLike) -> None: ...
