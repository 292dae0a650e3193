# Issue #18 item 1, Fetch with 3 static obstacles: Lagrangian HER+TD3 on the per-step cost
# (info["cost"]; cost critic, multiplier from the measured episode cost against cost_limit),
# potential-based distance shaping, and half the training episodes straight-line-blocked
# (cara.training.curriculum). Update schedule of the *_fast configs (4 envs, one 512-sample
# update per 4 env steps). Without agent.shaping / train_scenarios: the constraint alone.
cara_training: 1
name: fetch_static3_lag
env:
  robot: fetch
  n_obstacles: 3
  dynamic: false
  reward:
    mode: sparse
    alpha_goal: 1.0
    alpha_collision: 1.0          # the paper's punish weight; lambda adds to it through Q_cost
agent:
  algo: her_td3
  hyperparameters:
    learning_rate: 0.001
    batch_size: 512
    learning_starts: 1000
    train_freq: 1
    gradient_steps: 1
  action_noise: 0.1
  lagrangian:
    cost_limit: 0.5               # mean colliding steps per 100-step training episode
    lr: 0.05
    init: 0.0
    max: 100.0
  shaping:
    weight: 0.5                   # Phi = -0.5 at contact, 0 beyond 0.10 m
    distance_m: 0.10
train_scenarios:
  blocked_share: 0.5
  candidates: 3000
  seed: 1
total_steps: 300000
epoch_steps: 5000
n_envs: 4
seed: 0
validation:
  episodes: 100
  seed: 10000
  batch: 25
  strategy: static3
