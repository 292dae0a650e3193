# Paper grid: UR5, 3 dynamic obstacle(s), HER (punish weight alpha_collision = 1; swept in sweep_punish_weight.yaml).
cara_training: 1
name: ur5_dynamic3_her
env:
  robot: ur5
  n_obstacles: 3
  dynamic: true
  reward:
    mode: sparse
    alpha_goal: 1.0
    alpha_collision: 1.0
agent:
  algo: her_ddpg
  hyperparameters:
    learning_rate: 0.001
    batch_size: 256
    learning_starts: 1000
  action_noise: 0.1
total_steps: 300000
epoch_steps: 5000
n_envs: 1
seed: 0
validation:
  episodes: 100
  seed: 10000
  batch: 25
  strategy: dynamic3
