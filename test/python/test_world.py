import math

import numpy as np
import pytest

from rl_slam.sim.world import WORLDS_DIR, WorldError, load_world, parse_world


@pytest.mark.parametrize("name", ["Env-1", "Env-2", "Env-3"])
def test_shipped_worlds_load_as_paper_sized_rooms(name):
    world = load_world(name)
    assert world.name == name
    assert world.size == (5.5, 4.0)


def test_env2_is_simpler_and_env3_more_cluttered_than_env1():
    count = {n: len(load_world(n).boxes) + len(load_world(n).cylinders) for n in ("Env-1", "Env-2", "Env-3")}
    assert count["Env-2"] < count["Env-1"] < count["Env-3"]


def test_env1_large_is_env1_scaled_one_and_a_half_times():
    env1, large = load_world("Env-1"), load_world("Env-1-large")
    assert large.size == (8.25, 6.0)
    assert len(large.boxes) == len(env1.boxes) and len(large.cylinders) == len(env1.cylinders)
    for small, big in zip(env1.boxes, large.boxes):  # interior walls (stored as boxes) first, then boxes
        assert np.allclose(big.center, 1.5 * np.asarray(small.center)) and big.yaw == small.yaw
        thin = np.isclose(small.size, env1.wall_thickness)  # a wall keeps its thickness
        assert np.allclose(big.size, np.where(thin, small.size, 1.5 * np.asarray(small.size)))
    for small, big in zip(env1.cylinders, large.cylinders):
        assert np.allclose(big.center, 1.5 * np.asarray(small.center))
        assert big.radius == pytest.approx(1.5 * small.radius)


def test_world_loads_from_a_user_path(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text("size: [3, 2]\ncylinders:\n  - {center: [0, 0], radius: 0.3}\n")
    world = load_world(str(path))
    assert world.name == "mine"
    assert world.cylinders[0].radius == 0.3


@pytest.mark.parametrize("data, message", [
    ({}, "missing required field 'size'"),
    ({"size": [5.5]}, "size: expected a list of 2 numbers"),
    ({"size": [5.5, -4]}, "size: expected a positive number"),
    ({"size": [5, 4], "boxs": []}, "unknown field 'boxs'"),
    ({"size": [5, 4], "boxes": [{"center": [0, 0]}]}, "boxes[0]: missing required field 'size'"),
    ({"size": [5, 4], "boxes": [{"center": [0, 0], "size": [1, 1], "colour": 1}]}, "boxes[0]: unknown field"),
    ({"size": [5, 4], "cylinders": [{"center": [0, 0], "radius": 0}]}, "cylinders[0].radius: expected a positive"),
    ({"size": [5, 4], "cylinders": [{"center": [9, 0], "radius": 0.2}]}, "cylinders[0].center: (9, 0) lies outside"),
    ({"size": [5, 4], "walls": [{"start": [0, 0], "end": [0, 0]}]}, "walls[0]: start and end are the same point"),
    ({"size": [5, 4], "height": "tall"}, "height: expected a finite number"),
    ({"size": [5, 4], "boxes": {"center": [0, 0]}}, "boxes: expected a list"),
    ([1, 2], "expected a mapping"),
])
def test_bad_world_files_name_the_bad_field(data, message):
    with pytest.raises(WorldError) as error:
        parse_world(data, "bad")
    assert message in str(error.value)
    assert str(error.value).startswith("bad: ")


def test_unknown_world_and_bad_yaml_are_clear_errors(tmp_path):
    with pytest.raises(WorldError, match="unknown world 'Env-9'.*Env-1, Env-1-large, Env-2, Env-3"):
        load_world("Env-9")
    with pytest.raises(WorldError, match="does not exist"):
        load_world(str(tmp_path / "missing.yaml"))
    broken = tmp_path / "broken.yaml"
    broken.write_text("size: [5, 4\n")
    with pytest.raises(WorldError, match="broken.yaml: not valid YAML"):
        load_world(str(broken))


def test_shipped_world_files_are_the_ones_in_worlds_dir():
    assert sorted(p.stem for p in WORLDS_DIR.glob("*.yaml")) == ["Env-1", "Env-1-large", "Env-2", "Env-3"]


def test_signed_distance_matches_geometry(box_room):
    # Cylinder centre (-1, 0.8), r 0.25; room interior 4 x 3.
    d = box_room.signed_distance(np.array([[-1.0, 0.2], [-1.0, 0.8], [0.0, -1.0], [0.0, 0.0]]))
    assert d[0] == pytest.approx(0.35)
    assert d[1] == pytest.approx(-0.25)
    assert d[2] == pytest.approx(0.5)  # nearest: the wall at y = -1.5
    # The origin seen from the box (centre (1, 0), yaw 0.3) lies at local (-cos 0.3, sin 0.3): within the box's
    # half width 0.3 along y, so the nearest point is on the face at local x = -0.2.
    assert d[3] == pytest.approx(math.cos(0.3) - 0.2)
