# Throughput settings on the obstacle-free UR5 benchmark: 4 vector envs, one 512-sample update
# per 4 env steps (docs/training.md, "Speed"). Compare its curve with ur5_free_her_td3.yaml.
cara_training: 1
name: ur5_free_her_td3_fast
env: {robot: ur5, n_obstacles: 0, dynamic: false, reward: {mode: sparse}}
agent:
  algo: her_td3
  net_arch: [256, 256, 256]
  action_noise: 0.1
  hyperparameters: {learning_rate: 0.001, batch_size: 512, learning_starts: 1000, gamma: 0.95,
                    train_freq: 1, gradient_steps: 1}
total_steps: 20000
epoch_steps: 2000
n_envs: 4
seed: 0
validation: {episodes: 100, seed: 10000, batch: 25}
