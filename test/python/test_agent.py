import copy
import dataclasses
import math
import os
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml
from torch import nn

from rl_slam.agent.ddpg import CHECKPOINT_FORMAT, CheckpointError, DDPGAgent, configure_torch, save_atomically
from rl_slam.agent.networks import Actor, Critic
from rl_slam.agent.noise import OrnsteinUhlenbeckNoise
from rl_slam.agent.params import DDPGParams, load_params
from rl_slam.agent.replay_buffer import NStepWriter, PrioritizedReplayBuffer, ReplayBuffer, SumTree
from rl_slam.env.nav_env import observation_scale
from rl_slam.eval.runner import load_actor, policy_agent
from rl_slam.sim.lidar import AGENT_LIDAR

configure_torch()
REPO = Path(__file__).resolve().parents[2]
ENV_SH = REPO / "tools" / "env.sh"
SMALL = DDPGParams(hidden_units=32, replay_size=500, batch_size=16, learning_starts=16)


def test_the_set_up_environment_keeps_blas_to_one_thread():
    """A threaded OpenBLAS (numpy's wheel; Debian 13's libopenblas0-pthread, through which its torch multiplies)
    starts a thread per core that configure_torch() does not govern; tools/env.sh, which the README's commands
    source, stops it."""
    environment = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    count = "import os, numpy, torch; print(len(os.listdir('/proc/self/task')))"
    shell = subprocess.run(["bash", "-c", f'source "{ENV_SH}" && exec python3 -c "{count}"'],
                           env=environment, capture_output=True, text=True, timeout=60)
    if shell.returncode != 0:
        pytest.skip(f"tools/env.sh needs the set-up's workspace: {shell.stderr.strip()[-200:]}")
    assert shell.stdout.split()[-1] == "1"


def test_two_threads_multiplying_at_once_get_the_products_one_thread_gets():
    """Training multiplies on two threads at once: the learner's gradient steps beside the next batch's targets
    (rl_slam.agent.train). Debian 13's serial OpenBLAS build is not safe for that: 6 of 40,000 of these products
    came out wrong, by up to 62, and two runs of the same seed parted after 4k-6k steps; its pthread build, which
    the set-up installs, gave none wrong in 200,000."""
    generator = torch.Generator().manual_seed(0)
    shapes = [((64, 44), (44, 128)), ((64, 130), (130, 128)), ((128, 64), (64, 130)), ((64, 128), (128, 128)),
              ((128, 64), (64, 44)), ((64, 128), (128, 2))]  # the 128-unit networks' products at batch 64
    factors = [(torch.randn(a, generator=generator), torch.randn(b, generator=generator)) for a, b in shapes]
    alone = [a @ b for a, b in factors]
    wrong = []

    def multiply(offset):
        configure_torch()
        for i in range(20_000):
            k = (i + offset) % len(factors)
            if not torch.equal(factors[k][0] @ factors[k][1], alone[k]):
                wrong.append(shapes[k])

    threads = [threading.Thread(target=multiply, args=(offset,)) for offset in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert not wrong, (f"{len(wrong)} of 40,000 products differ from the same product on one thread: {wrong[:3]} "
                       "(Debian 13's serial OpenBLAS does this: select the pthread build, README 'What the set-up "
                       "does')")


def test_configured_torch_leaves_numpy_no_subnormal_warning():
    """Flushing denormals before numpy has worked out float32's limits made Debian 13's numpy warn twice in every
    process that trains or evaluates."""
    code = ("import sys; sys.path.insert(0, %r)\n"
            "import numpy, gymnasium\n"
            "from rl_slam.agent.ddpg import configure_torch\n"
            "configure_torch()\n"
            "gymnasium.spaces.Box(numpy.zeros(2, numpy.float32), numpy.ones(2, numpy.float32))\n"
            "numpy.finfo(numpy.float32), numpy.finfo(numpy.float64)\n" % str(REPO / "src"))
    result = subprocess.run([sys.executable, "-W", "error::UserWarning", "-c", code], capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 0, result.stderr[-500:]


def test_a_thread_that_configures_torch_acts_without_a_second_openmp_thread():
    """OpenMP's thread count is per thread: a policy acting in an action server's thread that had not called
    configure_torch() ran a second, spinning OpenMP thread (7-14x the CPU time; in a fresh process, as in a node)."""
    code = ("import os, sys, threading; sys.path.insert(0, %r)\n"
            "import numpy\n"
            "from rl_slam.agent.ddpg import DDPGAgent, configure_torch\n"
            "from rl_slam.agent.params import DDPGParams\n"
            "configure_torch()\n"
            "agent = DDPGAgent(44, DDPGParams(), seed=0)\n"
            "def act():\n"
            "    configure_torch()\n"
            "    before = len(os.listdir('/proc/self/task'))\n"
            "    agent.act(numpy.ones(44, numpy.float32), explore=False)\n"
            "    print(len(os.listdir('/proc/self/task')) - before)\n"
            "worker = threading.Thread(target=act)\n"
            "worker.start(); worker.join()\n" % str(REPO / "src"))
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr[-500:]
    assert result.stdout.split()[-1] == "0"


def test_networks_have_the_papers_shape_and_ranges():
    params = DDPGParams()
    actor, critic = Actor(44, params), Critic(44, params)
    linears = [m for m in actor.modules() if isinstance(m, torch.nn.Linear)]
    assert [(m.in_features, m.out_features) for m in linears] == [(44, 512), (512, 512), (512, 512), (512, 2)]
    critic_linears = [m for m in critic.modules() if isinstance(m, torch.nn.Linear)]
    # The action (2) joins at the second layer.
    assert [(m.in_features, m.out_features) for m in critic_linears] == [(44, 512), (514, 512), (512, 512),
                                                                         (512, 1)]
    out = actor(torch.randn(1000, 44) * 10)
    assert out[:, 0].min() >= 0 and out[:, 0].max() <= 1
    assert out[:, 1].min() >= -1 and out[:, 1].max() <= 1
    assert critic(torch.randn(5, 44), out[:5]).shape == (5,)


def test_layer_normalised_critics_keep_the_papers_linear_layers_and_their_initialisation():
    params = dataclasses.replace(SMALL, critic_layer_norm=True)
    torch.manual_seed(0)
    normalised = Critic(44, params)
    torch.manual_seed(0)
    plain = Critic(44, SMALL)
    norms = [m for m in normalised.modules() if isinstance(m, torch.nn.LayerNorm)]
    assert len(norms) == SMALL.hidden_layers and not any(isinstance(m, torch.nn.LayerNorm) for m in plain.modules())
    linears = [[m.weight for m in critic.modules() if isinstance(m, torch.nn.Linear)] for critic in (normalised, plain)]
    assert all(torch.equal(a, b) for a, b in zip(*linears))
    # Each hidden layer's pre-activations are normalised over its units, whatever the scale of the input.
    state, action = torch.randn(8, 44) * 100, torch.rand(8, 2)
    hidden = normalised.first_norm(normalised.first(state / normalised.input_scale))
    assert torch.allclose(hidden.mean(-1), torch.zeros(8), atol=1e-5)
    assert torch.allclose(hidden.std(-1, unbiased=False), torch.ones(8), atol=1e-3)
    assert normalised(state, action).shape == (8,)
    agent = DDPGAgent(44, dataclasses.replace(params, twin_critics=True), seed=0)
    assert sum(isinstance(m, torch.nn.LayerNorm) for m in agent.twin_critic_target.modules()) == SMALL.hidden_layers


def test_initialisation_bounds():
    actor = Actor(44, DDPGParams())
    hidden = [m for m in actor.modules() if isinstance(m, torch.nn.Linear)][:-1]
    for layer in hidden:
        bound = 1 / math.sqrt(layer.in_features)
        assert layer.weight.abs().max() <= bound and layer.weight.abs().max() > 0.9 * bound
        assert layer.bias.abs().max() <= bound
    assert actor.head.weight.abs().max() <= 3e-3 and actor.head.bias.abs().max() <= 3e-3


def test_networks_see_the_observation_divided_by_its_scale_and_keep_it_in_their_weights():
    scale = observation_scale()
    assert scale.shape == (44,) and scale[0] == 2.0 and scale[40] == 5.0 and scale[42] == 0.25
    torch.manual_seed(0)
    scaled = Actor(44, DDPGParams(hidden_units=16), scale)
    torch.manual_seed(0)
    plain = Actor(44, DDPGParams(hidden_units=16))
    state = torch.rand(3, 44) * torch.as_tensor(scale)
    assert torch.allclose(scaled(state), plain(state / torch.as_tensor(scale)))
    exported = Actor(44, DDPGParams(hidden_units=16))
    exported.load_state_dict(scaled.state_dict())  # an exported actor takes physical observations
    assert torch.allclose(exported(state), scaled(state))
    with pytest.raises(ValueError, match="positive"):
        Actor(44, DDPGParams(hidden_units=16), np.zeros(44))


def test_actions_are_scaled_and_clipped():
    agent = DDPGAgent(44, SMALL, seed=0)
    for _ in range(200):
        action = agent.act(np.random.default_rng(0).normal(size=44).astype(np.float32), explore=True)
        assert 0 <= action[0] <= 1 and -1 <= action[1] <= 1
    assert agent.to_velocity(np.array([1.0, -1.0])).tolist() == [0.25, -1.0]


def fill(agent, n=200, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        agent.buffer.add(rng.normal(size=44), rng.uniform([0, -1], [1, 1]), rng.normal(), rng.normal(size=44),
                         rng.random() < 0.1)


def test_one_update_lowers_the_critic_loss_on_a_fixed_batch():
    agent = DDPGAgent(44, SMALL, seed=0)
    fill(agent)
    batch = agent.buffer.sample(64)
    before = agent.critic_loss(batch)
    agent.update(batch)
    assert agent.critic_loss(batch) < before


def test_soft_target_update_moves_by_tau():
    agent = DDPGAgent(44, DDPGParams(hidden_units=8, tau=0.1, replay_size=100, batch_size=8), seed=0)
    fill(agent, 50)
    before = [p.clone() for p in agent.critic_target.parameters()]
    agent.update()
    for old, target, online in zip(before, agent.critic_target.parameters(), agent.critic.parameters()):
        assert torch.allclose(target, 0.9 * old + 0.1 * online, atol=1e-6)


def test_same_seed_same_first_actions_other_seed_other_actions():
    state = np.linspace(-1, 1, 44).astype(np.float32)
    first = [DDPGAgent(44, SMALL, seed=3).act(state, explore=True) for _ in range(2)]
    other = DDPGAgent(44, SMALL, seed=4).act(state, explore=True)
    np.testing.assert_array_equal(first[0], first[1])
    assert not np.array_equal(first[0], other)


def test_replay_buffer_wraps_around_and_keeps_terminals():
    buffer = ReplayBuffer(5, 3, 2, np.random.default_rng(0))
    for i in range(8):
        buffer.add(np.full(3, i), np.zeros(2), float(i), np.full(3, i + 1), terminal=(i == 6))
    assert len(buffer) == 5
    assert sorted(buffer.rewards.tolist()) == [3.0, 4.0, 5.0, 6.0, 7.0]
    assert buffer.terminals[buffer.rewards == 6.0].tolist() == [1.0]
    assert buffer.terminals.sum() == 1.0
    batch = buffer.sample(100)
    assert set(batch["rewards"].tolist()) <= {3.0, 4.0, 5.0, 6.0, 7.0}
    np.testing.assert_array_equal(batch["next_states"][:, 0], batch["states"][:, 0] + 1)


def test_sum_tree_draws_slots_in_proportion_to_their_priorities():
    tree = SumTree(10)  # 16 leaves: six stay empty
    tree.set(np.arange(10), np.arange(1.0, 11.0))
    tree.set([3, 3], [20.0, 4.0])  # the last of repeated slots holds
    assert tree.total == 55.0 and tree.get(3) == 4.0
    rng = np.random.default_rng(0)
    drawn = np.bincount(np.concatenate([tree.sample(64, rng) for _ in range(4000)]), minlength=16)
    assert drawn[10:].sum() == 0  # a slot without priority is never drawn
    np.testing.assert_allclose(drawn[:10] / drawn.sum(), np.arange(1, 11) / 55.0, atol=0.003)
    tree.set(np.arange(10), 0.0)
    tree.set([7], 1.0)
    assert set(tree.sample(32, rng).tolist()) == {7}


def test_lap_buffer_draws_by_max_of_td_error_power_alpha_and_one_and_new_transitions_at_the_largest():
    buffer = PrioritizedReplayBuffer(8, 1, 2, np.random.default_rng(0), alpha=0.5)
    for i in range(4):
        buffer.add(np.array([i]), np.zeros(2), float(i), np.array([i + 1]), terminal=False)
    np.testing.assert_array_equal(buffer.priorities(np.arange(4)), 1.0)
    buffer.update_priorities(np.array([0, 1, 2]), np.array([0.25, -16.0, 4.0]))
    np.testing.assert_array_equal(buffer.priorities(np.arange(4)), [1.0, 4.0, 2.0, 1.0])
    buffer.add(np.array([4]), np.zeros(2), 4.0, np.array([5]), terminal=True)
    assert buffer.priorities(4) == 4.0  # the largest so far
    batch = buffer.sample(5000)
    np.testing.assert_array_equal(batch["rewards"], batch["index"].astype(np.float32))
    assert np.bincount(batch["index"], minlength=5)[1] / 5000 == pytest.approx(4 / 12, abs=0.02)

    restored = PrioritizedReplayBuffer(8, 1, 2, np.random.default_rng(0), alpha=0.5)
    restored.load_state_dict(buffer.state_dict())
    np.testing.assert_array_equal(restored.priorities(np.arange(5)), buffer.priorities(np.arange(5)))
    restored.add(np.array([5]), np.zeros(2), 5.0, np.array([6]), terminal=False)
    assert restored.priorities(5) == 4.0
    uniform = ReplayBuffer(8, 1, 2, np.random.default_rng(0))
    uniform.add(np.array([0]), np.zeros(2), 0.0, np.array([1]), terminal=False)
    restored.load_state_dict(uniform.state_dict())  # a checkpoint of uniform replay: every priority 1
    assert len(restored) == 1 and restored.priorities(0) == 1.0


def test_lap_agent_learns_with_huber_loss_and_sets_priorities_only_when_updates_finish(tmp_path):
    params = dataclasses.replace(SMALL, replay_priority_alpha=0.4, twin_critics=True)
    agent = DDPGAgent(44, params, seed=0)
    fill(agent)
    assert isinstance(agent.buffer, PrioritizedReplayBuffer)
    prepared = agent.prepare_update()
    with torch.no_grad():
        errors = [(critic(prepared.states, prepared.actions) - prepared.target_q).abs()
                  for critic in (agent.critic, agent.twin_critic)]
        huber = torch.nn.functional.smooth_l1_loss(agent.critic(prepared.states, prepared.actions), prepared.target_q)
    losses = agent.learn_from(prepared)
    assert losses["critic_loss"] == pytest.approx(huber.item(), rel=1e-5)
    np.testing.assert_array_equal(agent.buffer.priorities(np.arange(200)), 1.0)  # the sampling thread's view
    agent.finish_updates()
    expected = np.maximum(torch.max(*errors).numpy() ** 0.4, 1.0)
    np.testing.assert_allclose(agent.buffer.priorities(prepared.index), expected, rtol=1e-5)

    for _ in range(5):
        agent.update()
    agent.save(tmp_path / "ck.pt")
    restored = DDPGAgent(44, params, seed=99)
    restored.load(tmp_path / "ck.pt")
    np.testing.assert_array_equal(restored.buffer.priorities(np.arange(200)), agent.buffer.priorities(np.arange(200)))
    assert agent.update() == restored.update()


def n_step_episode(n_step, end):
    """Five steps with rewards 1..5 through an NStepWriter; the last one ends the episode with `end`."""
    buffer = ReplayBuffer(10, 1, 2, np.random.default_rng(0))
    writer = NStepWriter(buffer, n_step, gamma=0.5)
    for t in range(5):
        last = t == 4
        writer.add(np.array([t]), np.zeros(2), float(t + 1), np.array([t + 1]),
                   terminated=last and end == "terminal", truncated=last and end == "truncated")
    n = len(buffer)
    keys = ("states", "rewards", "next_states", "terminals", "steps")
    return {key: getattr(buffer, key)[:n].tolist() for key in keys}


def test_n_step_returns_sum_discounted_rewards_and_shorten_at_the_end():
    episode = n_step_episode(3, "terminal")
    assert [s[0] for s in episode["states"]] == [0, 1, 2, 3, 4]
    assert episode["rewards"] == [1 + 0.5 * 2 + 0.25 * 3, 2 + 0.5 * 3 + 0.25 * 4, 3 + 0.5 * 4 + 0.25 * 5,
                                  4 + 0.5 * 5, 5]
    assert [s[0] for s in episode["next_states"]] == [3, 4, 5, 5, 5]
    assert episode["steps"] == [3, 3, 3, 2, 1]
    assert episode["terminals"] == [0, 0, 1, 1, 1]  # every sum that reaches the collision or goal is terminal
    truncated = n_step_episode(3, "truncated")
    assert truncated["rewards"] == episode["rewards"] and truncated["terminals"] == [0] * 5  # time-outs bootstrap
    one_step = n_step_episode(1, "terminal")
    assert one_step["rewards"] == [1, 2, 3, 4, 5] and one_step["steps"] == [1] * 5
    assert [s[0] for s in one_step["next_states"]] == [1, 2, 3, 4, 5]


def test_critic_target_discounts_by_the_steps_of_each_transition():
    agent = DDPGAgent(44, dataclasses.replace(SMALL, gamma=0.9), seed=0)
    rng = np.random.default_rng(0)
    batch = {"states": rng.normal(size=(4, 44)).astype(np.float32), "actions": np.zeros((4, 2), np.float32),
             "rewards": np.ones(4, np.float32), "next_states": rng.normal(size=(4, 44)).astype(np.float32),
             "terminals": np.array([0, 0, 0, 1], np.float32), "steps": np.array([1, 2, 3, 3], np.float32)}
    with torch.no_grad():
        next_q = agent.critic_target(torch.as_tensor(batch["next_states"]),
                                     agent.actor_target(torch.as_tensor(batch["next_states"])))
    expected = 1 + torch.tensor([0.9, 0.81, 0.729, 0.0]) * next_q
    torch.testing.assert_close(agent._target_q(batch), expected)


def test_ou_noise_statistics():
    noise = OrnsteinUhlenbeckNoise(2, theta=0.15, sigma=0.2, rng=np.random.default_rng(0))
    samples = np.array([noise.sample() for _ in range(50000)])[1000:]
    assert np.abs(samples.mean(axis=0)).max() < 0.05
    stationary_std = 0.2 / math.sqrt(2 * 0.15 - 0.15 ** 2)  # AR(1): sigma / sqrt(1 - (1 - theta)^2)
    np.testing.assert_allclose(samples.std(axis=0), stationary_std, rtol=0.1)
    lag1 = np.corrcoef(samples[:-1, 0], samples[1:, 0])[0, 1]
    assert lag1 == pytest.approx(0.85, abs=0.02)
    noise.reset()
    assert noise.state.tolist() == [0.0, 0.0]


def test_checkpoint_round_trip_restores_everything(tmp_path):
    agent = DDPGAgent(44, SMALL, seed=0)
    fill(agent)
    for _ in range(5):
        agent.update()
    map_state = bytes(range(256)) * 3  # an environment's state (a live map) travels as it was given
    agent.save(tmp_path / "ck.pt", {"episodes": 7}, environment_state=map_state)
    restored = DDPGAgent(44, SMALL, seed=99)
    assert restored.load(tmp_path / "ck.pt") == ({"episodes": 7}, map_state)
    state = np.ones(44, dtype=np.float32)
    np.testing.assert_array_equal(agent.act(state, explore=True), restored.act(state, explore=True))
    assert agent.update() == restored.update()  # same buffer, same sampling RNG, same optimiser state
    assert len(restored.buffer) == 200 and restored.updates == agent.updates


def test_the_delivered_policy_is_the_target_actor_from_a_checkpoint_or_an_export(tmp_path):
    agent = DDPGAgent(44, SMALL, seed=0, observation_scale=observation_scale(AGENT_LIDAR, 0.25, 1.0))
    fill(agent)
    for _ in range(20):
        agent.update()
    states = np.random.default_rng(1).normal(size=(8, 44)).astype(np.float32)
    with torch.no_grad():
        expected = agent.actor_target(torch.as_tensor(states)).numpy()
        online = agent.actor(torch.as_tensor(states)).numpy()
    assert not np.allclose(expected, online)  # the two differ after updates: the test can tell them apart
    agent.save(tmp_path / "checkpoint.pt")
    save_atomically(agent.policy_state_dict(), tmp_path / "actor.pt")
    (tmp_path / "params.yaml").write_text(yaml.safe_dump(dataclasses.asdict(SMALL)))
    for loaded in (load_actor(tmp_path / "checkpoint.pt"), load_actor(tmp_path / "actor.pt", tmp_path / "params.yaml"),
                   policy_agent(SMALL, agent.policy_state_dict())):
        actions = np.stack([loaded.act(state, explore=False) for state in states])
        np.testing.assert_allclose(actions, np.clip(expected, [0, -1], [1, 1]), atol=1e-6)
    (tmp_path / "junk.pt").write_bytes(b"junk")
    with pytest.raises(ValueError, match="not an actor or checkpoint written by training"):
        load_actor(tmp_path / "junk.pt")


def test_an_exported_actor_keeps_the_speeds_it_was_trained_for(tmp_path):
    fast = dataclasses.replace(SMALL, max_linear_speed=0.375, max_angular_speed=0.8)
    save_atomically(DDPGAgent(44, fast, seed=0).policy_state_dict(), tmp_path / "actor.pt")
    (tmp_path / "shape.yaml").write_text("hidden_units: 32\n")  # the network's shape; its caps are 0.25 and 1
    loaded = load_actor(tmp_path / "actor.pt", tmp_path / "shape.yaml")
    assert (loaded.params.max_linear_speed, loaded.params.max_angular_speed) == (0.375, 0.8)
    np.testing.assert_allclose(loaded.to_velocity(np.array([1.0, -1.0])), [0.375, -0.8])


def test_a_policy_average_moves_at_its_own_rate_and_is_what_training_delivers(tmp_path):
    params = dataclasses.replace(SMALL, policy_average_tau=0.01, policy_delay=2, twin_critics=True)
    agent = DDPGAgent(44, params, seed=0)
    fill(agent)
    average_before = [p.clone() for p in agent.actor_average.parameters()]
    agent.update()  # critics only: the average waits for the actor
    assert all(torch.equal(a, b) for a, b in zip(average_before, agent.actor_average.parameters()))
    agent.update()
    for before, actor, average in zip(average_before, agent.actor.parameters(), agent.actor_average.parameters()):
        torch.testing.assert_close(average, before + 0.01 * (actor.detach() - before))
    for _ in range(20):
        agent.update()
    delivered = agent.policy_state_dict()
    assert all(torch.equal(delivered[k], v) for k, v in agent.actor_average.state_dict().items())
    assert not all(torch.equal(delivered[k], v) for k, v in agent.actor_target.state_dict().items())
    agent.save(tmp_path / "checkpoint.pt")
    restored = DDPGAgent(44, params, seed=1)
    restored.load(tmp_path / "checkpoint.pt")
    assert all(torch.equal(delivered[k], v) for k, v in restored.policy_state_dict().items())
    from_checkpoint = load_actor(tmp_path / "checkpoint.pt").actor.state_dict()
    assert all(torch.equal(delivered[k], v) for k, v in from_checkpoint.items())
    without = dataclasses.replace(params, policy_average_tau=0.0)
    DDPGAgent(44, without).save(tmp_path / "without.pt")
    with pytest.raises(CheckpointError, match="without a policy average"):
        DDPGAgent(44, params).load(tmp_path / "without.pt")
    with pytest.raises(ValueError, match="policy_average_tau"):
        dataclasses.replace(params, policy_average_tau=-0.1)


def test_td3_options_delay_the_actor_and_checkpoint_the_twin_critic(tmp_path):
    params = dataclasses.replace(SMALL, twin_critics=True, target_noise=0.2, policy_delay=2)
    agent = DDPGAgent(44, params, seed=0)
    fill(agent)
    actor_before = [p.clone() for p in agent.actor.parameters()]
    assert math.isnan(agent.update()["actor_loss"])  # critics only
    assert all(torch.equal(a, b) for a, b in zip(actor_before, agent.actor.parameters()))
    assert not math.isnan(agent.update()["actor_loss"])
    assert not all(torch.equal(a, b) for a, b in zip(actor_before, agent.actor.parameters()))
    agent.save(tmp_path / "ck.pt")
    restored = DDPGAgent(44, params, seed=5)
    restored.load(tmp_path / "ck.pt")
    assert torch.equal(restored.twin_critic.head.weight, agent.twin_critic.head.weight)
    assert agent.update()["critic_loss"] == restored.update()["critic_loss"]  # target noise restored too


def test_the_twin_critic_learning_on_its_own_thread_takes_the_step_it_would_take_alone():
    params = dataclasses.replace(SMALL, twin_critics=True, critic_layer_norm=True, policy_delay=1)
    agent = DDPGAgent(44, params, seed=0)
    fill(agent)
    prepared = agent.prepare_update()
    alone = copy.deepcopy(agent.twin_critic)
    alone_optimizer = torch.optim.Adam(alone.parameters(), **agent.twin_critic_optimizer.defaults)
    alone_optimizer.load_state_dict(agent.twin_critic_optimizer.state_dict())
    nn.functional.mse_loss(alone(prepared.states, prepared.actions), prepared.target_q).backward()
    alone_optimizer.step()
    agent.learn_from(prepared)  # the critic's and the actor's steps meanwhile on this thread
    assert all(torch.equal(a, b) for a, b in zip(alone.parameters(), agent.twin_critic.parameters()))
    assert agent.twin_critic_cpu_s > 0


def test_saturation_penalty_pulls_saturated_heads_back():
    def preactivation_after_updates(penalty):
        agent = DDPGAgent(44, dataclasses.replace(SMALL, saturation_penalty=penalty, actor_lr=1e-2), seed=0)
        fill(agent)
        with torch.no_grad():
            agent.actor.head.bias.fill_(8.0)  # both heads deep in saturation
        for _ in range(50):
            agent.update()
        return agent.actor.preactivation(torch.as_tensor(agent.buffer.states[:50])).abs().mean().item()

    assert preactivation_after_updates(1.0) < preactivation_after_updates(0.0) - 0.5


def test_turn_smoothness_pulls_the_turn_rate_towards_the_last_one():
    def distance_to_last_turn_after_updates(weight):
        agent = DDPGAgent(44, dataclasses.replace(SMALL, turn_smoothness=weight, actor_lr=1e-3), seed=0)
        fill(agent)
        agent.buffer.states[:, -1] = 0.8 * SMALL.max_angular_speed  # every state last turned at w = 0.8 rad/s
        for _ in range(50):
            agent.update()
        turn = agent.actor(torch.as_tensor(agent.buffer.states[:200]))[:, 1]
        return (turn - 0.8).abs().mean().item()

    assert distance_to_last_turn_after_updates(5.0) < 0.1 < distance_to_last_turn_after_updates(0.0)


def test_corrupt_or_foreign_checkpoints_give_a_clear_error(tmp_path):
    agent = DDPGAgent(44, SMALL, seed=0)
    (tmp_path / "bad.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError, match="not a readable checkpoint"):
        agent.load(tmp_path / "bad.pt")
    with pytest.raises(CheckpointError, match="no such checkpoint"):
        agent.load(tmp_path / "missing.pt")
    torch.save({"format": CHECKPOINT_FORMAT, "state_dim": 10, "params": {"hidden_units": 32}}, tmp_path / "other.pt")
    with pytest.raises(CheckpointError, match="does not fit"):
        agent.load(tmp_path / "other.pt")
    DDPGAgent(44, dataclasses.replace(SMALL, twin_critics=True), seed=0).save(tmp_path / "td3.pt")
    with pytest.raises(CheckpointError, match="twin_critics = True does not fit"):
        agent.load(tmp_path / "td3.pt")
    DDPGAgent(44, dataclasses.replace(SMALL, critic_layer_norm=True), seed=0).save(tmp_path / "norm.pt")
    with pytest.raises(CheckpointError, match="critic_layer_norm = True does not fit"):
        agent.load(tmp_path / "norm.pt")


def test_checkpoints_from_before_critic_layer_norm_load_as_the_papers_critics(tmp_path):
    agent = DDPGAgent(44, SMALL, seed=0)
    agent.save(tmp_path / "old.pt")
    state = torch.load(tmp_path / "old.pt", weights_only=True)
    del state["params"]["critic_layer_norm"]  # what checkpoints written before that field hold
    torch.save(state, tmp_path / "old.pt")
    DDPGAgent(44, SMALL, seed=1).load(tmp_path / "old.pt")
    with pytest.raises(CheckpointError, match="critic_layer_norm = False does not fit"):
        DDPGAgent(44, dataclasses.replace(SMALL, critic_layer_norm=True), seed=0).load(tmp_path / "old.pt")


def test_checkpoint_loading_never_runs_code(tmp_path):
    class Payload:
        def __reduce__(self):
            return (exec, ("open(%r, 'w').write('pwned')" % str(tmp_path / "pwned"),))

    torch.save({"format": CHECKPOINT_FORMAT, "payload": Payload()}, tmp_path / "evil.pt")
    with pytest.raises(CheckpointError):
        DDPGAgent(44, SMALL, seed=0).load(tmp_path / "evil.pt")
    assert not (tmp_path / "pwned").exists()


def test_params_file_overrides_and_rejects_unknown_keys(tmp_path):
    path = tmp_path / "ddpg.yaml"
    path.write_text("actor_lr: 0.0005\nbatch_size: 32\n")
    params = load_params(path)
    assert params.actor_lr == 0.0005 and params.batch_size == 32 and params.tau == 0.001
    path.write_text("actor_learning_rate: 0.1\n")
    with pytest.raises(ValueError, match="unknown DDPG parameter 'actor_learning_rate'"):
        load_params(path)
    with pytest.raises(ValueError, match="batch_size must be int"):
        load_params(None, batch_size=3.5)
    assert load_params(None, updates_per_step=2).updates_per_step == 2.0
    with pytest.raises(ValueError, match="updates_per_step must be a positive number"):
        load_params(None, updates_per_step=0)


def test_ddpg_learns_pendulum():
    """The learning machinery end to end on a task DDPG is known to solve: the swing-up torque is the actor's
    tanh head (x 2 N m). A random policy scores about -1,200 per episode, a solved one about -150. With 128-unit
    networks the last five episodes scored -256 on average (agent seed 0) and -99 (seed 1), in 50 s on a slow
    machine, where 256-unit ones took 2.5 times as long."""
    import gymnasium

    env = gymnasium.make("Pendulum-v1")
    agent = DDPGAgent(3, DDPGParams(hidden_units=128, tau=0.005, critic_weight_decay=0.0, learning_starts=1000,
                                    replay_size=50000), seed=0)
    returns = []
    for episode in range(40):
        state, _ = env.reset(seed=episode)
        agent.noise.reset()
        total, done = 0.0, False
        while not done:
            action = agent.act(state, explore=True)
            next_state, reward, terminated, truncated, _ = env.step([2.0 * action[1]])
            agent.buffer.add(state, action, reward, next_state, terminated)
            state, total, done = next_state, total + reward, terminated or truncated
            if len(agent.buffer) >= agent.params.learning_starts:
                agent.update()
        returns.append(total)
    assert np.mean(returns[:5]) < -900
    assert np.mean(returns[-5:]) > -400, returns
