# Fetch, 3 dynamic obstacles, HER+DDPG with the throughput settings (4 envs, one 512-sample
# update per 4 env steps), observation in the robot-independent tcp frame (transfer benchmark).
cara_training: 1
name: fetch_dynamic3_her_fast_tcpframe
env:
  robot: fetch
  n_obstacles: 3
  dynamic: true
  observation_frame: tcp
  reward:
    mode: sparse
    alpha_goal: 1.0
    alpha_collision: 1.0
agent:
  algo: her_ddpg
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
  strategy: dynamic3
