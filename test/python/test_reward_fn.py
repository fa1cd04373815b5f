import math

import numpy as np
import pytest

from rl_slam.reward.landscape import write_reward_landscape
from rl_slam.reward.params import RewardParams
from rl_slam.reward.reward_fn import compute_reward, occupied_cells_in_view
from rl_slam.sim.outcome import Outcome
from rl_slam.sim.world import load_world

SHAPED = RewardParams(shaped=True, decay_rate=0.25, dense_scale=0.1)
STANDARD = RewardParams(shaped=False, decay_rate=0.25, dense_scale=0.1)


def test_standard_dense_term_is_a_penalty_growing_with_distance():
    terms = compute_reward(2.0, Outcome.RUNNING, np.array([0.5]), 1.0, STANDARD)
    assert terms.distance_term == pytest.approx(1.0 - math.exp(0.5))
    assert terms.map_term == 0.0
    assert terms.total == pytest.approx(0.1 * (1.0 - math.exp(0.5)))
    assert compute_reward(3.0, Outcome.RUNNING, np.array([]), 1.0, STANDARD).total < terms.total < 0.0
    assert compute_reward(0.0, Outcome.RUNNING, np.array([]), 1.0, STANDARD).total == 0.0


def test_shaped_reward_subtracts_the_map_term():
    c = np.array([0.5, 1.0, 1.5])
    terms = compute_reward(2.0, Outcome.RUNNING, c, 0.8, SHAPED)
    expected_map = 0.8 * np.exp(-c).mean()
    assert terms.map_term == pytest.approx(expected_map)
    assert terms.total == pytest.approx(0.1 * (1.0 - math.exp(0.5) - expected_map))
    assert terms.occupied_in_view == 3


def test_map_term_grows_with_confidence_and_nearness():
    near = compute_reward(1.0, Outcome.RUNNING, np.array([0.3]), 1.0, SHAPED).map_term
    far = compute_reward(1.0, Outcome.RUNNING, np.array([1.8]), 1.0, SHAPED).map_term
    half = compute_reward(1.0, Outcome.RUNNING, np.array([0.3]), 0.5, SHAPED).map_term
    assert near > far > 0
    assert half == pytest.approx(near / 2)
    assert compute_reward(1.0, Outcome.RUNNING, np.array([]), 1.0, SHAPED).map_term == 0.0  # k = 0


@pytest.mark.parametrize("event, expected", [(Outcome.REACHED, 100.0), (Outcome.COLLIDED, -100.0)])
def test_terminal_events_replace_the_dense_term(event, expected):
    assert compute_reward(0.1, event, np.array([0.3]), 1.0, SHAPED).total == expected


def test_timeout_keeps_the_dense_term_and_adds_its_reward():
    params = RewardParams(shaped=False, timeout_reward=-5.0)
    terms = compute_reward(1.0, Outcome.TIMED_OUT, np.array([]), 1.0, params)
    assert terms.total == pytest.approx(params.dense_scale * (1 - math.exp(params.decay_rate)) - 5.0)


def test_standing_still_is_never_worse_than_crashing():
    # Bootstrapped at gamma 0.99, a step penalty p repeated forever is worth p / 0.01: keep it above r_crashed.
    worst_step = compute_reward(math.hypot(5.5, 4.0), Outcome.RUNNING, np.array([0.2] * 10), 1.0, SHAPED).total
    assert worst_step / (1 - 0.99) > SHAPED.collision_reward


def test_occupied_cells_in_view_respects_fov_and_range():
    cells = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [3.0, 0.0], [0.1, 0.0], [0.5, 0.5]])
    distances = occupied_cells_in_view(cells, (0.0, 0.0, 0.0), SHAPED)
    # ahead (1 m), left at exactly 90 deg (in a 180 deg view), the diagonal; not behind, too far or too near.
    assert sorted(np.round(distances, 4)) == sorted(np.round([1.0, 1.0, math.hypot(0.5, 0.5)], 4))
    turned = occupied_cells_in_view(cells, (0.0, 0.0, math.pi), SHAPED)
    assert np.round(turned, 4).tolist() == [1.0, 1.0]  # behind becomes ahead; left stays at the edge


@pytest.mark.parametrize("distance, confidence", [(float("nan"), 1.0), (-1.0, 1.0), (1.0, 1.5)])
def test_bad_inputs_are_rejected(distance, confidence):
    with pytest.raises(ValueError):
        compute_reward(distance, Outcome.RUNNING, np.array([]), confidence, SHAPED)


@pytest.mark.parametrize("goal, reason", [((0.3, 0.4), "inside an obstacle"), ((9.0, 0.0), "outside the room"),
                                          ((math.nan, 0.0), "must be finite")])
def test_reward_landscape_refuses_a_goal_no_robot_could_reach(tmp_path, goal, reason):
    with pytest.raises(ValueError, match=reason):
        write_reward_landscape(load_world("Env-1"), goal, tmp_path / "landscape.png")
    assert not (tmp_path / "landscape.png").exists()
