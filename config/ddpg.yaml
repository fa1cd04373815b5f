# DDPG hyper-parameters (src/rl_slam/agent/params.py documents each); these are the paper's. Keys must be
# DDPGParams fields: a typo is an error, not a silently ignored setting. Episode length (the paper's 1000 steps in
# training) is the simulator's: sim_bridge_node's ~episode/max_steps.
hidden_units: 512          # 3 hidden layers of 512, actor and critic
hidden_layers: 3
max_linear_speed: 0.25     # m/s: sigmoid head x this
max_angular_speed: 1.0     # rad/s: tanh head x this
actor_lr: 0.0001
critic_lr: 0.001
critic_weight_decay: 0.01  # L2 regularisation of the critic
gamma: 0.99
tau: 0.001
policy_average_tau: 0.0    # 0: training delivers the target actor (> 0: a moving average of the actor at this rate)
init_final_layer: 0.003    # output layers uniform in [-3e-3, 3e-3]
ou_theta: 0.15
ou_sigma: 0.2
# Not in the paper; off here (see README "Training" for what they change, measured):
saturation_penalty: 0.0    # actor-loss penalty on head pre-activations beyond +-saturation_band
saturation_band: 2.5
turn_smoothness: 0.0       # actor-loss penalty on the change of the turn rate from the last executed one
twin_critics: false        # TD3 (Fujimoto et al. 2018): clipped double Q,
target_noise: 0.0          #   target policy smoothing (std, clipped to +-target_noise_clip),
target_noise_clip: 0.5
policy_delay: 1            #   and actor/target updates every policy_delay critic updates
critic_layer_norm: false   # LayerNorm after each hidden layer of the critics, before its ReLU
n_step: 1                  # the paper: one-step TD targets
replay_priority_alpha: 0.0 # the paper: uniform replay (> 0: loss-adjusted prioritized replay, LAP, Huber loss)
replay_size: 100000
batch_size: 64
learning_starts: 1000      # random-action steps before the first update (ours; the paper does not say)
demonstration_steps: 0     # the paper: none (> 0: episodes that begin within this many steps follow the baseline)
updates_per_step: 1        # gradient updates per step (0.5: one every second step)
