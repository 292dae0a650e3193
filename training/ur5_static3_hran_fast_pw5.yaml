# UR5, 3 static obstacles, HRA-n (DDPG base), punish weight alpha_collision = 5, with the
# throughput settings (4 envs, one 512-sample update per 4 env steps).
cara_training: 1
name: ur5_static3_hran_fast_pw5
env:
  robot: ur5
  n_obstacles: 3
  dynamic: false
  reward:
    mode: hran
    alpha_goal: 1.0
    alpha_collision: 5.0
agent:
  algo: hra
  base: ddpg
  hyperparameters:
    learning_rate: 0.001
    batch_size: 512
    learning_starts: 1000
    train_freq: 1
    gradient_steps: 1
  action_noise: 0.1
total_steps: 300000
epoch_steps: 5000
n_envs: 4
seed: 0
validation:
  episodes: 100
  seed: 10000
  batch: 25
  strategy: static3
