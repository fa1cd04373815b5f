import math

import numpy as np
import pytest

from rl_slam.sim.odometry import PERFECT_ODOMETRY, OdometryNoise, WheelOdometry, compose, relative


def drive(odometry, true_poses):
    odometry.reset(true_poses[0])
    for before, after in zip(true_poses, true_poses[1:]):
        odometry.update(before, after)
    return odometry.pose


def straight_line(length, step=0.025):
    return [(x, 0.0, 0.0) for x in np.arange(0.0, length + 1e-9, step)]


def test_noise_free_odometry_is_exact():
    circle = [(math.cos(a), math.sin(a), a + math.pi / 2) for a in np.linspace(0, 2 * math.pi, 200)]
    pose = drive(WheelOdometry(PERFECT_ODOMETRY, np.random.default_rng(0)), circle)
    assert pose == pytest.approx((1.0, 0.0, math.pi / 2), abs=1e-9)
    assert PERFECT_ODOMETRY.label == "perfect"
    # Any noise term, random or systematic, makes it drift.
    assert OdometryNoise().label == "drifting"
    assert OdometryNoise(0.0, 0.0, 0.0, rotation_scale_error=0.01).label == "drifting"


def test_drift_statistics_match_the_noise_model():
    noise = OdometryNoise(translation_std=0.02, rotation_per_translation_std=0.02, rotation_std=0.0)
    length = 4.0
    rng = np.random.default_rng(1)
    finals = np.array([drive(WheelOdometry(noise, rng), straight_line(length)) for _ in range(400)])
    along, lateral, heading = finals[:, 0] - length, finals[:, 1], finals[:, 2]
    # Variance grows linearly with the distance: std = k * sqrt(length), whatever the step size.
    assert heading.std() == pytest.approx(0.02 * math.sqrt(length), rel=0.12)
    assert along.std() == pytest.approx(0.02 * math.sqrt(length), rel=0.12)
    # A heading random walk integrates into a lateral error with variance k^2 L^3 / 3.
    assert lateral.std() == pytest.approx(0.02 * math.sqrt(length ** 3 / 3), rel=0.15)
    assert abs(along.mean()) < 0.006 and abs(heading.mean()) < 0.006


def test_drift_does_not_depend_on_the_step_size():
    noise = OdometryNoise(translation_std=0.03, rotation_per_translation_std=0.0, rotation_std=0.0)
    spread = {}
    for step in (0.01, 0.1):
        rng = np.random.default_rng(2)
        spread[step] = np.std([drive(WheelOdometry(noise, rng), straight_line(2.0, step))[0] for _ in range(400)])
    assert spread[0.01] == pytest.approx(spread[0.1], rel=0.15)


def test_rotation_noise_and_systematic_errors():
    turn = [(0.0, 0.0, a) for a in np.linspace(0.0, math.pi / 2, 50)]
    biased = OdometryNoise(0.0, 0.0, 0.0, translation_scale_error=0.05, rotation_scale_error=-0.1)
    assert drive(WheelOdometry(biased, np.random.default_rng(0)), turn)[2] == pytest.approx(0.9 * math.pi / 2)
    assert drive(WheelOdometry(biased, np.random.default_rng(0)), straight_line(2.0))[0] == pytest.approx(2.1)
    noisy = OdometryNoise(0.0, 0.0, rotation_std=0.05)
    rng = np.random.default_rng(3)
    headings = [drive(WheelOdometry(noisy, rng), turn)[2] for _ in range(400)]
    assert np.std(headings) == pytest.approx(0.05 * math.sqrt(math.pi / 2), rel=0.12)


def test_compose_and_relative_are_inverse():
    a, b = (1.0, -2.0, 0.7), (0.3, 0.4, -2.9)
    assert compose(a, relative(a, b)) == pytest.approx(b)
