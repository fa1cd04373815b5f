import math

import numpy as np
import pytest

from rl_slam.sim.lidar import AGENT_LIDAR, LidarParams, to_observation


def analytic_ranges(world, origin, yaw, angles):
    """Independent ray casting: exact intersections with every box's edges and every circle."""
    out = []
    for angle in angles:
        d = np.array([math.cos(yaw + angle), math.sin(yaw + angle)])
        best = math.inf
        for box in world.all_boxes():
            c, s = math.cos(box.yaw), math.sin(box.yaw)
            axes = np.array([[c, s], [-s, c]])  # rows: box x and y axes
            o = axes @ (np.asarray(origin) - box.center)
            v = axes @ d
            t_near, t_far = -math.inf, math.inf
            for k in range(2):
                half = box.size[k] / 2
                if abs(v[k]) < 1e-12:
                    if abs(o[k]) > half:
                        t_near = math.inf
                    continue
                t1, t2 = sorted(((-half - o[k]) / v[k], (half - o[k]) / v[k]))
                t_near, t_far = max(t_near, t1), min(t_far, t2)
            if t_near <= t_far and t_near > 0:
                best = min(best, t_near)
        for cyl in world.cylinders:
            f = np.asarray(origin) - cyl.center
            b = f @ d
            disc = b * b - (f @ f - cyl.radius ** 2)
            if disc >= 0 and -b - math.sqrt(disc) > 0:
                best = min(best, -b - math.sqrt(disc))
        out.append(best)
    return np.array(out)


@pytest.mark.parametrize("pose", [(0.0, 0.0, 0.0), (-0.4, -0.6, 2.0), (1.5, 1.1, -2.4)])
def test_noise_free_ranges_match_analytic_distances(box_room, make_sim, pose):
    params = LidarParams(num_beams=720, fov=2 * math.pi, min_range=0.05, max_range=10.0, noise_std=0.0)
    sim = make_sim(box_room, lidars={"dense": params})
    sim.teleport(pose)
    laser = sim.lidars["dense"]
    c, s = math.cos(pose[2]), math.sin(pose[2])
    origin = (pose[0] + c * laser.mount_xy[0] - s * laser.mount_xy[1],
              pose[1] + s * laser.mount_xy[0] + c * laser.mount_xy[1])
    angles = params.angles()
    expected = analytic_ranges(box_room, origin, pose[2], angles)
    # Beams that graze a corner or meet a surface at a shallow angle (range changing faster than 3 m/rad) are
    # ill-posed: a sub-millimetre difference of shape moves their range by centimetres. Leave them out.
    delta = 2e-3
    slope = np.abs(analytic_ranges(box_room, origin, pose[2], angles - delta)
                   - analytic_ranges(box_room, origin, pose[2], angles + delta)) / (2 * delta)
    well_posed = slope < 3.0
    assert well_posed.mean() > 0.75
    measured = sim.scan("dense")
    # Cylinders are 48-sided prisms touching the circle: at most 0.2 % of the radius outside it.
    np.testing.assert_allclose(measured[well_posed], expected[well_posed], atol=1.5e-3)


def test_agent_lidar_is_the_papers_view():
    assert AGENT_LIDAR.num_beams == 40
    assert AGENT_LIDAR.angle_max - AGENT_LIDAR.angle_min == pytest.approx(math.pi)
    assert (AGENT_LIDAR.min_range, AGENT_LIDAR.max_range) == (0.2, 2.0)


def test_full_circle_scan_does_not_repeat_its_first_beam():
    params = LidarParams(num_beams=360, fov=2 * math.pi)
    assert params.angle_increment == pytest.approx(math.radians(1.0))
    assert params.angle_max == pytest.approx(math.pi - math.radians(1.0))


def test_out_of_range_readings_follow_rep_117(box_room, make_sim):
    params = LidarParams(num_beams=40, fov=math.pi, min_range=0.3, max_range=1.0, noise_std=0.0)
    sim = make_sim(box_room, lidars={"agent": params})
    sim.teleport((-1.0, 0.35, math.pi / 2))  # facing the cylinder 0.2 m ahead of the laser
    ranges = sim.scan("agent")
    assert np.isneginf(ranges[len(ranges) // 2])  # too close: -inf
    assert np.isposinf(ranges).any()  # nothing within 1 m along some beams: +inf
    finite = ranges[np.isfinite(ranges)]
    assert np.all((finite >= 0.3) & (finite <= 1.0))
    observation = to_observation(ranges, params)
    assert observation.min() >= 0.3 and observation.max() <= 1.0
    assert observation[len(ranges) // 2] == pytest.approx(0.3)


def test_gaussian_noise_has_the_configured_spread(box_room, make_sim):
    params = LidarParams(num_beams=100, fov=0.2, min_range=0.05, max_range=10.0, noise_std=0.03)
    sim = make_sim(box_room, lidars={"noisy": params}, seed=4)
    sim.teleport((-1.5, -1.0, -math.pi / 2))  # facing the wall 0.5 m away
    errors = np.concatenate([sim.scan("noisy") - analytic_ranges(box_room, (-1.5, -1.02), -math.pi / 2, params.angles())
                             for _ in range(50)])
    assert abs(errors.mean()) < 0.003
    assert errors.std() == pytest.approx(0.03, rel=0.05)


@pytest.mark.parametrize("kwargs, message", [
    ({"num_beams": 0}, "num_beams"), ({"fov": 7.0}, "fov"), ({"min_range": 3.0, "max_range": 2.0}, "min_range"),
    ({"noise_std": -1.0}, "noise_std")])
def test_invalid_lidar_params_are_rejected(kwargs, message):
    with pytest.raises(ValueError, match=message):
        LidarParams(**kwargs)
