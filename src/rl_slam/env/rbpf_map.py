"""The reward's map from the real mapper, without ROS: the C++ RBPF core (librl_slam_mapper_c.so, through ctypes)
fed the simulator's 360-beam scan and drifting odometry at every step, as mapper_node is fed through ROS.

The map and the pose then come about as in train.launch: the filter's pose for the goal distance, its best map's
occupied cells and confidence P, handed on only when they changed by more than the mapper's thresholds
(~posterior_update_threshold, ~occupied_change_threshold), and the filter relocalized at each episode's start,
as the bridge's initial pose does. The library is found through RL_SLAM_MAPPER_LIBRARY, else the loader's path
(LD_LIBRARY_PATH: devel/setup.bash puts the workspace's lib/ on it), else each CMAKE_PREFIX_PATH entry's lib/.
"""

from __future__ import annotations

import ctypes
import io
import logging
import os
import zipfile
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
import yaml

from rl_slam.package_paths import shipped_dir
from rl_slam.sim.lidar import MAPPER_LIDAR, LidarParams
from rl_slam.sim.odometry import Pose2D, compose, relative
from rl_slam.sim.simulator import Simulator

from .map_source import MapSource

LIBRARY_NAME = "librl_slam_mapper_c.so"
INTEGRATED_STATUSES = (0, 1)  # core::AddScanStatus kIntegrated, kIntegratedAfterReset
BELOW_UPDATE_THRESHOLDS = 2
# mapper_node's own settings that the posterior filter uses, with the node's defaults (src/ros/param_loading.h); the
# rest of the node's (frames, map publication) mean nothing without ROS.
POSTERIOR_THRESHOLDS = {"posterior_update_threshold": 0.25, "occupied_change_threshold": 0.25}
NODE_ONLY_OPTIONS = ("base_frame", "odom_frame", "map_frame", "map_update_interval", "transform_tolerance",
                     "throttle_scans")

# rl_slam_mapper_find_filter's kinds of state (include/rl_slam/mapper_c.h).
NOT_A_STATE, FILTER_ALONE, FILTER_AND_CHANGE_FILTER = 0, 1, 2

_log = logging.getLogger(__name__)
_library: Optional[ctypes.CDLL] = None


class MapperLibraryError(RuntimeError):
    """The mapper library is missing, or refused its options."""


def _candidate_paths() -> List[str]:
    override = os.environ.get("RL_SLAM_MAPPER_LIBRARY")
    if override:
        return [override]
    prefixes = [p for p in os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep) if p]
    return [LIBRARY_NAME] + [str(Path(prefix) / "lib" / LIBRARY_NAME) for prefix in prefixes]


def load_library() -> ctypes.CDLL:
    global _library
    if _library is not None:
        return _library
    errors = []
    for candidate in _candidate_paths():
        try:
            library = ctypes.CDLL(candidate)
            break
        except OSError as exc:
            errors.append(str(exc))
    else:
        raise MapperLibraryError(f"{LIBRARY_NAME} not found (build the workspace with catkin_make and source "
                                 f"devel/setup.bash, or set RL_SLAM_MAPPER_LIBRARY): {errors[0]}")
    c_double_p = ctypes.POINTER(ctypes.c_double)
    signatures = {
        "rl_slam_mapper_create": (ctypes.c_void_p, [ctypes.POINTER(ctypes.c_char_p), c_double_p, ctypes.c_int,
                                                    ctypes.c_char_p, ctypes.c_size_t]),
        "rl_slam_mapper_destroy": (None, [ctypes.c_void_p]),
        "rl_slam_mapper_option_name": (ctypes.c_char_p, [ctypes.c_int]),
        "rl_slam_mapper_add_scan": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_double, ctypes.c_double,
                                                   ctypes.c_double, ctypes.POINTER(ctypes.c_float), ctypes.c_int,
                                                   ctypes.c_double, ctypes.c_double, ctypes.c_double]),
        "rl_slam_mapper_status_name": (ctypes.c_char_p, [ctypes.c_int]),
        "rl_slam_mapper_relocalize": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_double, ctypes.c_double,
                                                     ctypes.c_double]),
        "rl_slam_mapper_reset": (None, [ctypes.c_void_p]),
        "rl_slam_mapper_best_pose": (None, [ctypes.c_void_p, c_double_p]),
        "rl_slam_mapper_scans_integrated": (ctypes.c_longlong, [ctypes.c_void_p]),
        "rl_slam_mapper_update_posterior": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_double, ctypes.c_double,
                                                           c_double_p, ctypes.POINTER(ctypes.c_int)]),
        "rl_slam_mapper_copy_occupied": (None, [ctypes.c_void_p, c_double_p, ctypes.c_int]),
        "rl_slam_mapper_save_state": (ctypes.c_size_t, [ctypes.c_void_p]),
        "rl_slam_mapper_copy_state": (None, [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_size_t]),
        "rl_slam_mapper_load_state": (ctypes.c_int, [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_size_t,
                                                     ctypes.c_char_p, ctypes.c_size_t]),
        "rl_slam_mapper_find_filter": (ctypes.c_int, [ctypes.c_char_p, ctypes.c_size_t,
                                                      ctypes.POINTER(ctypes.c_size_t),
                                                      ctypes.POINTER(ctypes.c_size_t)]),
    }
    for name, (restype, argtypes) in signatures.items():
        function = getattr(library, name)
        function.restype, function.argtypes = restype, argtypes
    _library = library
    return library


def option_names() -> List[str]:
    """The option names the core accepts: slam_gmapping's parameter names, plus seed, num_threads and
    backward_time_reset."""
    library = load_library()
    names = []
    while (name := library.rl_slam_mapper_option_name(len(names))) is not None:
        names.append(name.decode())
    return names


def status_name(status: int) -> str:
    return load_library().rl_slam_mapper_status_name(status).decode()


def find_filter(state: bytes) -> Tuple[int, bytes]:
    """(FILTER_ALONE, state) for a filter alone (core::RbpfMapper::SaveState's bytes: what mapper_node's
    ~get_state gives and ~set_state takes), (FILTER_AND_CHANGE_FILTER, the filter) for RbpfMapper.save_state's,
    (NOT_A_STATE, b"") for other bytes. Whether the filter is undamaged only loading it tells."""
    offset, length = ctypes.c_size_t(), ctypes.c_size_t()
    kind = load_library().rl_slam_mapper_find_filter(state, len(state), ctypes.byref(offset), ctypes.byref(length))
    if kind == NOT_A_STATE:
        return kind, b""
    return kind, state if kind == FILTER_ALONE else state[offset.value:offset.value + length.value]


class RbpfMapper:
    """One core::RbpfMapper with mapper_node's posterior change filter. Poses are the laser's (x, y, theta)."""

    def __init__(self, options: Mapping[str, float]) -> None:
        self._handle = None
        self._lib = load_library()
        names = (ctypes.c_char_p * len(options))(*(name.encode() for name in options))
        values = (ctypes.c_double * len(options))(*(float(value) for value in options.values()))
        error = ctypes.create_string_buffer(512)
        self._handle = self._lib.rl_slam_mapper_create(names, values, len(options), error, len(error))
        if not self._handle:
            raise MapperLibraryError(f"mapper options refused: {error.value.decode()}")

    def add_scan(self, timestamp: float, angle_min: float, angle_increment: float, ranges: np.ndarray,
                 laser_in_odom: Pose2D) -> int:
        """Returns the core's AddScanStatus (0 or 1: integrated; status_name() says what another one means)."""
        ranges = np.ascontiguousarray(ranges, dtype=np.float32)
        return self._lib.rl_slam_mapper_add_scan(
            self._handle, timestamp, angle_min, angle_increment, ranges.ctypes.data_as(ctypes.POINTER(ctypes.c_float)),
            ranges.size, *laser_in_odom)

    def relocalize(self, laser_in_map: Pose2D) -> None:
        """The next scan puts every particle at `laser_in_map`. Raises ValueError for a non-finite pose."""
        if self._lib.rl_slam_mapper_relocalize(self._handle, *laser_in_map) != 0:
            raise ValueError(f"relocalization refused: non-finite pose {tuple(laser_in_map)}")

    def reset(self) -> None:
        self._lib.rl_slam_mapper_reset(self._handle)

    def save_state(self) -> bytes:
        """The whole filter (core::RbpfMapper::SaveState) and the posterior change filter's reference, for
        load_state in this or another process."""
        size = self._lib.rl_slam_mapper_save_state(self._handle)
        if size == 0:
            raise MapperLibraryError("the mapper failed to save its state")
        buffer = ctypes.create_string_buffer(size)
        self._lib.rl_slam_mapper_copy_state(self._handle, buffer, size)
        return buffer.raw

    def load_state(self, state: bytes) -> None:
        """Replaces the filter by one save_state gave, or by a filter alone (mapper_node's ~get_state; the change
        filter then passes the next posterior). Raises MapperLibraryError, changing nothing, for bytes that are not
        a mapper's state, are damaged, or come from a filter with other particle, grid or range options."""
        error = ctypes.create_string_buffer(512)
        if self._lib.rl_slam_mapper_load_state(self._handle, state, len(state), error, len(error)) != 0:
            raise MapperLibraryError(f"mapper state refused: {error.value.decode()}")

    def best_pose(self) -> Pose2D:
        pose = (ctypes.c_double * 3)()
        self._lib.rl_slam_mapper_best_pose(self._handle, pose)
        return (pose[0], pose[1], pose[2])

    @property
    def scans_integrated(self) -> int:
        return int(self._lib.rl_slam_mapper_scans_integrated(self._handle))

    def changed_posterior(self, confidence_threshold: float,
                          occupied_change_threshold: float) -> Optional[Tuple[float, np.ndarray]]:
        """(P, occupied cell centres (N, 2)) if the best map passed the change filter, else None."""
        confidence, count = ctypes.c_double(), ctypes.c_int()
        passed = self._lib.rl_slam_mapper_update_posterior(self._handle, confidence_threshold,
                                                           occupied_change_threshold, ctypes.byref(confidence),
                                                           ctypes.byref(count))
        if passed < 0:
            raise MapperLibraryError("the mapper failed to build its map posterior")
        if not passed:
            return None
        cells = np.empty((count.value, 2), dtype=np.float64)
        self._lib.rl_slam_mapper_copy_occupied(self._handle, cells.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
                                               count.value)
        return confidence.value, cells

    def close(self) -> None:
        if self._handle:
            self._lib.rl_slam_mapper_destroy(self._handle)
            self._handle = None

    def __del__(self) -> None:
        self.close()


def load_mapper_config(path: Union[str, Path, None] = None) -> Tuple[Dict[str, float], Dict[str, float]]:
    """A mapper_node parameter file (default: config/mapper.yaml, train.launch's) as (the core's options, the
    posterior thresholds). Raises ValueError naming a parameter the mapper does not know."""
    path = Path(path) if path is not None else shipped_dir("config") / "mapper.yaml"
    data = yaml.safe_load(path.read_text()) or {}
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected parameter: value lines")
    core_names = set(option_names())
    options, thresholds = {}, dict(POSTERIOR_THRESHOLDS)
    for name, value in data.items():
        if (name in core_names or name in thresholds) and (isinstance(value, bool)
                                                           or not isinstance(value, (int, float))):
            raise ValueError(f"{path}: {name} must be a number, got {value!r}")
        if name in core_names:
            options[name] = value
        elif name in thresholds:
            thresholds[name] = float(value)
        elif name not in NODE_ONLY_OPTIONS:
            raise ValueError(f"{path}: unknown mapper parameter '{name}'")
    return options, thresholds


class RbpfMap(MapSource):
    """The live map of the RBPF mapper, as the reward server sees it through ROS (README "mapper_node")."""

    def __init__(self, config: Union[str, Path, None] = None, seed: int = 0, lidar: LidarParams = MAPPER_LIDAR,
                 **options: float) -> None:
        """config: a mapper_node parameter file (default config/mapper.yaml); options override it by name. The
        mapper runs on one thread (the learner has the other core), its seed `seed`."""
        file_options, thresholds = load_mapper_config(config)
        self.mapper = RbpfMapper({**file_options, "seed": seed, "num_threads": 1, **options})
        self._confidence_threshold = thresholds["posterior_update_threshold"]
        self._occupied_change_threshold = thresholds["occupied_change_threshold"]
        self.lidars = {"mapper": lidar}
        self._lidar = lidar
        self._cells = np.zeros((0, 2))
        self._confidence = 0.5  # an unknown map until the first posterior
        self._map_to_odom: Pose2D = (0.0, 0.0, 0.0)
        self.scans_rejected: Dict[str, int] = {}

    def start_episode(self, simulator: Simulator) -> None:
        # The robot was placed without odometry seeing it: its true start is the filter's, as the bridge's initial
        # pose tells mapper_node.
        self.mapper.relocalize(compose(simulator.pose, self._laser_mount(simulator)))
        self.observe(simulator)

    def observe(self, simulator: Simulator) -> None:
        laser_in_odom = compose(simulator.odometry.pose, self._laser_mount(simulator))
        status = self.mapper.add_scan(simulator.time, self._lidar.angle_min, self._lidar.angle_increment,
                                      simulator.scan("mapper"), laser_in_odom)
        if status in INTEGRATED_STATUSES:
            self._map_to_odom = compose(self.mapper.best_pose(), relative(laser_in_odom, (0.0, 0.0, 0.0)))
            posterior = self.mapper.changed_posterior(self._confidence_threshold, self._occupied_change_threshold)
            if posterior is not None:
                self._confidence, self._cells = posterior
        elif status != BELOW_UPDATE_THRESHOLDS:
            name = status_name(status)
            if name not in self.scans_rejected:
                _log.warning("RbpfMap: scan not used: %s", name)
            self.scans_rejected[name] = self.scans_rejected.get(name, 0) + 1

    def save_state(self) -> Optional[bytes]:
        """The filter, the posterior change filter and the posterior the reward uses: a run resumed from them in
        another process gets the rewards this one would have."""
        stream = io.BytesIO()
        np.savez(stream, mapper=np.frombuffer(self.mapper.save_state(), dtype=np.uint8), cells=self._cells,
                 confidence=self._confidence, map_to_odom=np.asarray(self._map_to_odom))
        return stream.getvalue()

    def load_state(self, state: bytes) -> None:
        """Takes what save_state gave, or mapper_node's filter (~get_state: the checkpoint of a run through ROS,
        `mapper_state save`), whose posterior is then taken at once. Raises MapperLibraryError, changing nothing,
        for a state that is neither or does not fit this mapper."""
        if find_filter(state)[0] == FILTER_ALONE:
            previous = self.mapper.save_state()
            self.mapper.load_state(state)
            try:
                posterior = self.mapper.changed_posterior(self._confidence_threshold, self._occupied_change_threshold)
            except MapperLibraryError:
                self.mapper.load_state(previous)
                raise
            if posterior is not None:
                self._confidence, self._cells = posterior
            return
        mapper, cells, confidence, map_to_odom = self._read(state)
        self.mapper.load_state(mapper)
        self._cells, self._confidence, self._map_to_odom = cells, confidence, map_to_odom

    @classmethod
    def filter_state(cls, state: bytes) -> bytes:
        """The filter alone (what mapper_node's ~set_state takes) in what save_state gave, in RbpfMapper.save_state's
        bytes, or in a filter alone (itself). Raises MapperLibraryError for bytes that are none of these."""
        kind, filter_alone = find_filter(state)
        if kind == NOT_A_STATE:
            kind, filter_alone = find_filter(cls._read(state)[0])
            if kind == NOT_A_STATE:
                raise MapperLibraryError("not a saved RbpfMap state (no filter in it)")
        return filter_alone

    @staticmethod
    def _read(state: bytes) -> Tuple[bytes, np.ndarray, float, Pose2D]:
        """What save_state wrote: the mapper's state, the posterior's cells and P, and map_to_odom."""
        if not zipfile.is_zipfile(io.BytesIO(state)):  # np.load would take other bytes for a pickle it refuses
            raise MapperLibraryError("not a saved RbpfMap state (not an npz archive)")
        try:
            with np.load(io.BytesIO(state), allow_pickle=False) as saved:
                mapper, cells = saved["mapper"].tobytes(), saved["cells"].reshape(-1, 2)
                confidence, map_to_odom = float(saved["confidence"]), tuple(float(v) for v in saved["map_to_odom"])
            if len(map_to_odom) != 3:
                raise ValueError(f"map_to_odom of {len(map_to_odom)} values")
        except Exception as exc:  # numpy raises many types for a damaged archive; all mean the same here
            raise MapperLibraryError(f"not a saved RbpfMap state ({type(exc).__name__}: {exc})") from None
        return mapper, cells, confidence, map_to_odom

    def occupied_cells(self) -> np.ndarray:
        return self._cells

    def confidence(self) -> float:
        return self._confidence

    def pose(self, simulator: Simulator) -> Tuple[float, float, float]:
        return compose(self._map_to_odom, simulator.odometry.pose)

    def close(self) -> None:
        self.mapper.close()

    @staticmethod
    def _laser_mount(simulator: Simulator) -> Pose2D:
        x, y, _ = simulator.robot.laser_offset
        return (x, y, 0.0)
