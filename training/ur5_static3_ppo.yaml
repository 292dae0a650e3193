# Paper grid: UR5, 3 static obstacle(s), PPO (punish weight alpha_collision = 1; swept in sweep_punish_weight.yaml).
cara_training: 1
name: ur5_static3_ppo
env:
  robot: ur5
  n_obstacles: 3
  dynamic: false
  reward:
    mode: sparse
    alpha_goal: 1.0
    alpha_collision: 1.0
agent:
  algo: ppo
  hyperparameters:
    n_steps: 2048
    batch_size: 256
    learning_rate: 0.0003
total_steps: 300000
epoch_steps: 5000
n_envs: 1
seed: 0
validation:
  episodes: 100
  seed: 10000
  batch: 25
  strategy: static3
