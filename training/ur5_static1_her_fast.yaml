# UR5, 1 static obstacle, HER+DDPG with the throughput settings (4 envs, one 512-sample update per
# 4 env steps): the fast arm of the equal-final-success check against ur5_static1_her.yaml
# (1 env, one 256-sample update per env step, as SB3 defaults). docs/results.md section 2.
cara_training: 1
name: ur5_static1_her_fast
env:
  robot: ur5
  n_obstacles: 1
  dynamic: false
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
  action_noise: 0.1
total_steps: 300000
epoch_steps: 5000
n_envs: 4
seed: 0
validation:
  episodes: 100
  seed: 10000
  batch: 25
