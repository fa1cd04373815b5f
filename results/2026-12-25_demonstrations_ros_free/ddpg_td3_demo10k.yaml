# The paper's agent with the changes that made it learn at all here (README "Training": measured on Env-1):
# no critic weight decay, tau 0.005, a saturation penalty on the actor's heads, and TD3's clipped double Q,
# target policy smoothing and delayed actor updates (Fujimoto et al. 2018); 3-step returns; layer-normalised
# critics; a penalty on changes of the turn rate; and, delivered as the policy, a slow moving average of the actor.
# Everything else as config/ddpg.yaml.
#   roslaunch rl_slam train.launch config:=$(rospack find rl_slam)/config/ddpg_td3.yaml
hidden_units: 512
hidden_layers: 3
max_linear_speed: 0.25
max_angular_speed: 1.0
actor_lr: 0.0001
critic_lr: 0.001
critic_weight_decay: 0.0   # paper: 0.01 (with it the critic learned no action dependence in 6000 updates)
gamma: 0.99                # 0.995 learned later and no better (results/2026-12-21_discount)
tau: 0.005                 # paper: 0.001 (values propagate about 5x faster)
policy_average_tau: 0.0002 # deliver a slower average of the actor (about its last 5000 updates), not the target actor
init_final_layer: 0.003
ou_theta: 0.15
ou_sigma: 0.2
saturation_penalty: 1.0
saturation_band: 2.5
turn_smoothness: 0.5       # paper: none (turn-rate changes per step about halved, success level: README "Training")
twin_critics: true
target_noise: 0.2
target_noise_clip: 0.5
policy_delay: 2
critic_layer_norm: true    # paper: none (README "Training", "Layer-normalised critics")
n_step: 3                  # paper: 1 (rewards of the next 3 steps before bootstrapping)
replay_size: 100000
batch_size: 64
learning_starts: 1000
updates_per_step: 1
demonstration_steps: 10000
