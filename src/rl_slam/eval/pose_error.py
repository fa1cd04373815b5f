"""How far the mapper's pose is from the truth, step by step: the filter's correction of odometry (map -> odom)
composed with odometry, the pose the reward server uses, against ground truth at the same stamp."""

from __future__ import annotations

from typing import Dict, Optional, Tuple

import numpy as np

from rl_slam.sim.odometry import Pose2D, compose


class PoseErrorLog:
    """Collects the three streams by stamp (any order, any one may miss a stamp); summary() scores the stamps that
    all three have."""

    def __init__(self) -> None:
        self._truth: Dict[int, Pose2D] = {}
        self._odometry: Dict[int, Pose2D] = {}
        self._corrections: Dict[int, Tuple[Pose2D, bool]] = {}

    def add_truth(self, stamp_ns: int, pose: Pose2D) -> None:
        self._truth[stamp_ns] = pose

    def add_odometry(self, stamp_ns: int, pose: Pose2D) -> None:
        self._odometry[stamp_ns] = pose

    def add_correction(self, stamp_ns: int, map_to_odom: Pose2D, integrated: bool) -> None:
        self._corrections[stamp_ns] = (map_to_odom, integrated)

    @property
    def corrections(self) -> int:
        return len(self._corrections)

    def summary(self) -> Optional[Dict[str, float]]:
        """steps (stamps with all three), integrated (fraction of them whose scan the filter integrated), and the
        median, 95th percentile and maximum of the filter's and of odometry's position error (m); None if no stamp
        has all three."""
        stamps = sorted(set(self._truth) & set(self._odometry) & set(self._corrections))
        if not stamps:
            return None
        filter_errors, odometry_errors, integrated = [], [], 0
        for stamp in stamps:
            map_to_odom, was_integrated = self._corrections[stamp]
            odometry, truth = self._odometry[stamp], self._truth[stamp]
            estimate = compose(map_to_odom, odometry)
            filter_errors.append(np.hypot(estimate[0] - truth[0], estimate[1] - truth[1]))
            odometry_errors.append(np.hypot(odometry[0] - truth[0], odometry[1] - truth[1]))
            integrated += was_integrated
        summary = {"steps": len(stamps), "integrated": integrated / len(stamps)}
        for name, errors in (("filter", filter_errors), ("odometry", odometry_errors)):
            summary[f"{name}_median_m"] = float(np.median(errors))
            summary[f"{name}_p95_m"] = float(np.percentile(errors, 95))
            summary[f"{name}_max_m"] = float(np.max(errors))
        return summary
