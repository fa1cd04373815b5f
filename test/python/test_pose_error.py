import math

import pytest

from rl_slam.eval.pose_error import PoseErrorLog


def test_the_filter_pose_is_the_correction_composed_with_odometry():
    log = PoseErrorLog()
    log.add_correction(10, (1.0, 0.0, math.pi / 2), True)  # odometry's frame turned a quarter left in the map
    log.add_odometry(10, (1.0, 0.0, 0.0))  # 1 m ahead in odom: (1, 1) in the map
    log.add_truth(10, (1.0, 1.1, math.pi / 2))
    summary = log.summary()
    assert summary["steps"] == 1 and summary["integrated"] == 1.0
    assert summary["filter_median_m"] == pytest.approx(0.1)
    assert summary["odometry_median_m"] == pytest.approx(1.1)


def test_only_stamps_with_all_three_streams_count_in_any_order():
    log = PoseErrorLog()
    for stamp, error in ((1, 0.0), (2, 0.2), (3, 0.4), (4, 1.0)):
        log.add_truth(stamp, (error, 0.0, 0.0))
        log.add_correction(stamp, (0.0, 0.0, 0.0), stamp % 2 == 0)
    for stamp in (3, 1, 2):  # stamp 4 never gets odometry: its large error is not scored
        log.add_odometry(stamp, (0.0, 0.0, 0.0))
    log.add_odometry(5, (0.0, 0.0, 0.0))  # nor stamp 5, which has only odometry
    summary = log.summary()
    assert summary["steps"] == 3
    assert summary["integrated"] == pytest.approx(1 / 3)
    assert summary["filter_median_m"] == pytest.approx(0.2)
    assert summary["filter_max_m"] == pytest.approx(0.4)
    assert summary["filter_p95_m"] == pytest.approx(0.38)


def test_no_common_stamp_gives_no_summary():
    log = PoseErrorLog()
    log.add_truth(1, (0.0, 0.0, 0.0))
    log.add_odometry(2, (0.0, 0.0, 0.0))
    assert log.summary() is None
