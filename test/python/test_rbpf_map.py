"""The mapper core through its Python bindings, and the ROS-free environment on its live map. Needs the catkin
build's librl_slam_mapper_c.so (tools/test.sh builds it; devel/setup.bash puts it on the loader's path)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from rl_slam.env.nav_env import NavEnv
from rl_slam.env.rbpf_map import FILTER_ALONE, FILTER_AND_CHANGE_FILTER, NOT_A_STATE, MapperLibraryError, RbpfMap, \
    RbpfMapper, find_filter, load_mapper_config, option_names, status_name
from rl_slam.env.wander import wander
from rl_slam.reward.params import RewardParams
from rl_slam.sim.world import load_world


def drive(env, steps, seed=0):
    """The filter's and the odometry's position errors and the map term at every step of a wander."""
    filter_errors, odometry_errors, infos = zip(*wander(env, steps, seed))
    return np.array(filter_errors), np.array(odometry_errors), np.array([info["terms"].map_term for info in infos])


@pytest.fixture
def env():
    environment = NavEnv(load_world("Env-1"), reward=RewardParams(shaped=True), map_source=RbpfMap(seed=0), seed=0)
    yield environment
    environment.close()


def test_options_are_slam_gmappings_names():
    assert {"particles", "delta", "maxUrange", "lskip", "linearUpdate", "angularUpdate", "seed"} <= set(option_names())
    options, thresholds = load_mapper_config()  # train.launch's config/mapper.yaml
    assert options["angularUpdate"] == 0.5 and options["particles"] == 30
    assert thresholds == {"posterior_update_threshold": 0.25, "occupied_change_threshold": 0.25}


def test_bad_options_are_refused_with_their_name(tmp_path):
    with pytest.raises(MapperLibraryError, match="unknown mapper option 'xmin'"):
        RbpfMapper({"xmin": -10.0})
    with pytest.raises(MapperLibraryError, match="particles must be an integer"):
        RbpfMapper({"particles": 2.5})
    with pytest.raises(MapperLibraryError, match="num_particles must be >= 1"):
        RbpfMapper({"particles": 0})
    config = tmp_path / "mapper.yaml"
    config.write_text("particles: 5\nparticle_count: 5\n")
    with pytest.raises(ValueError, match="unknown mapper parameter 'particle_count'"):
        load_mapper_config(config)
    config.write_text("particles: many\n")
    with pytest.raises(ValueError, match="particles must be a number, got 'many'"):
        load_mapper_config(config)


def test_bad_scans_are_rejected_and_change_nothing():
    mapper = RbpfMapper({"particles": 2, "num_threads": 1})
    ranges = np.full(360, 2.0, np.float32)
    step = 2.0 * math.pi / 360
    assert status_name(mapper.add_scan(0.0, -math.pi, step, np.zeros(0, np.float32), (0.0, 0.0, 0.0))) == \
        "rejected: empty scan"
    assert status_name(mapper.add_scan(0.1, -math.pi, step, np.full(360, np.nan, np.float32), (0.0, 0.0, 0.0))) == \
        "no usable beams"
    assert mapper.add_scan(0.2, -math.pi, step, ranges, (0.0, 0.0, 0.0)) == 0  # integrated
    assert status_name(mapper.add_scan(0.3, -math.pi, step, ranges[:40], (1.0, 0.0, 0.0))) == \
        "rejected: beam count differs from the first scan"
    assert status_name(mapper.add_scan(0.4, -math.pi, step, ranges, (math.inf, 0.0, 0.0))).startswith("rejected")
    with pytest.raises(ValueError, match="non-finite pose"):
        mapper.relocalize((0.0, math.nan, 0.0))
    assert mapper.add_scan(0.5, -math.pi, step, ranges, (0.0, 0.0, 0.0)) == 2  # below the update thresholds
    assert mapper.scans_integrated == 1 and mapper.best_pose() == (0.0, 0.0, 0.0)


def test_rejected_scans_are_counted_and_the_map_kept():
    source = RbpfMap(seed=0, particles=2)
    simulator = SimpleNamespace(pose=(0.0, 0.0, 0.0), time=0.0, odometry=SimpleNamespace(pose=(0.0, 0.0, 0.0)),
                                robot=SimpleNamespace(laser_offset=(0.0, 0.0, 0.2)),
                                scan=lambda name: np.full(360, np.inf, np.float32))
    source.start_episode(simulator)
    simulator.time = 0.1
    source.observe(simulator)
    assert source.scans_rejected == {"no usable beams": 2}
    assert source.occupied_cells().shape == (0, 2) and source.confidence() == 0.5


def test_live_map_holds_the_world_and_corrects_odometry(env):
    filter_errors, odometry_errors, map_terms = drive(env, 800)
    cells = env.map_source.occupied_cells()
    distance_to_surface = np.abs(env.simulator.world.signed_distance(cells))
    assert len(cells) > 300
    assert np.mean(distance_to_surface < 0.1) > 0.95
    assert env.map_source.confidence() > 0.8
    assert np.percentile(filter_errors, 95) < 0.08
    assert np.percentile(filter_errors, 95) < np.percentile(odometry_errors, 95)
    assert np.count_nonzero(map_terms) > 400  # the shaped reward sees the live map


def test_each_episode_starts_at_the_true_pose(env):
    for seed in range(3):
        env.reset(seed=seed)
        for _ in range(20):
            env.step(np.array([0.5, 0.3]))
        env.reset()  # the robot is placed without its odometry seeing it
        estimate, true_pose = env.map_source.pose(env.simulator), env.simulator.pose
        assert math.hypot(estimate[0] - true_pose[0], estimate[1] - true_pose[1]) < 0.05
        assert abs(math.remainder(estimate[2] - true_pose[2], 2 * math.pi)) < 0.05


def test_same_seed_same_map_and_poses():
    runs = []
    for _ in range(2):
        environment = NavEnv(load_world("Env-1"), reward=RewardParams(shaped=True), map_source=RbpfMap(seed=3),
                             seed=3)
        errors, _, terms = drive(environment, 150, seed=3)
        runs.append((errors, terms, environment.map_source.occupied_cells().copy()))
        environment.close()
    for first, second in zip(*runs):
        np.testing.assert_array_equal(first, second)


def test_a_saved_live_map_goes_on_in_another_environment_as_it_would_have(env):
    drive(env, 200)
    state = env.map_source.save_state()
    resumed = NavEnv(load_world("Env-1"), reward=RewardParams(shaped=True), map_source=RbpfMap(seed=7), seed=0)
    resumed.load_state(state)  # a new simulator: its clock and odometry start anew, the filter's seed differs
    try:
        for environment in (env, resumed):
            environment.reset(seed=11)
        for step in range(60):
            action = np.array([0.8, math.sin(step / 7.0)])
            (_, reward, *_, info), (_, resumed_reward, *_, resumed_info) = env.step(action), resumed.step(action)
            assert resumed_reward == reward and resumed_info["map_confidence"] == info["map_confidence"]
        np.testing.assert_array_equal(resumed.map_source.occupied_cells(), env.map_source.occupied_cells())
        assert resumed.map_source.pose(resumed.simulator) == env.map_source.pose(env.simulator)
    finally:
        resumed.close()


def test_mapper_nodes_filter_alone_loads_with_its_posterior_at_once(env):
    # What a run through ROS checkpoints (mapper_node's ~get_state), here cut from a ROS-free state.
    drive(env, 200)
    state = env.map_source.save_state()
    filter_alone = RbpfMap.filter_state(state)
    assert find_filter(filter_alone) == (FILTER_ALONE, filter_alone)
    loaded, whole = RbpfMap(seed=7), RbpfMap(seed=7)
    loaded.load_state(filter_alone)
    whole.load_state(state)
    assert loaded.mapper.save_state() != whole.mapper.save_state()  # the change filter's reference: none yet
    assert (loaded.mapper.scans_integrated, loaded.mapper.best_pose()) == \
        (whole.mapper.scans_integrated, whole.mapper.best_pose())
    confidence, cells = whole.mapper.changed_posterior(0.0, -1.0)  # thresholds that pass any posterior
    assert loaded.confidence() == confidence > 0.5
    np.testing.assert_array_equal(loaded.occupied_cells(), cells)
    # Every form of the state holds the same filter: no scan since, so saving it again gives the same bytes.
    assert RbpfMap.filter_state(filter_alone) == RbpfMap.filter_state(loaded.mapper.save_state()) == filter_alone
    before = loaded.mapper.save_state()
    with pytest.raises(MapperLibraryError, match="damaged"):
        loaded.load_state(filter_alone[:-1])
    assert loaded.mapper.save_state() == before


def test_a_filter_whose_posterior_fails_is_not_kept(env, monkeypatch):
    drive(env, 100)
    filter_alone = RbpfMap.filter_state(env.map_source.save_state())
    target = RbpfMap(seed=7)
    before = target.mapper.save_state()

    def fail(*_):
        raise MapperLibraryError("the mapper failed to build its map posterior")

    monkeypatch.setattr(target.mapper, "changed_posterior", fail)
    with pytest.raises(MapperLibraryError, match="posterior"):
        target.load_state(filter_alone)
    assert target.mapper.save_state() == before and target.confidence() == 0.5


def test_only_mapper_states_have_a_filter_in_them(env):
    drive(env, 50)
    state = env.map_source.mapper.save_state()  # the filter, then the change filter
    kind, filter_alone = find_filter(state)
    assert kind == FILTER_AND_CHANGE_FILTER and find_filter(filter_alone) == (FILTER_ALONE, filter_alone)
    length_prefix = len(filter_alone).to_bytes(8, "little")
    for junk in (b"", b"junk", state[:7], length_prefix + filter_alone[:-1], env.map_source.save_state()):
        assert find_filter(junk) == (NOT_A_STATE, b"")
    for junk in (b"", b"junk", state[:7], length_prefix + b"junk"):
        with pytest.raises(MapperLibraryError, match="not a saved RbpfMap state"):
            RbpfMap.filter_state(junk)


def test_foreign_or_damaged_map_states_are_refused_and_change_nothing(env):
    drive(env, 50)
    state = env.map_source.save_state()
    other = RbpfMap(seed=0, particles=2)
    before = other.save_state()
    with pytest.raises(MapperLibraryError, match="other particle, grid or range options"):
        other.load_state(state)
    for damaged in (b"", b"junk", state[:-1], state[: len(state) // 2]):
        with pytest.raises(MapperLibraryError):
            other.load_state(damaged)
    assert other.save_state() == before
