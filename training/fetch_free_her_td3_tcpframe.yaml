# Transfer benchmark: obstacle-free fetch reach, HER + TD3, observation in the robot-independent 'tcp' frame.
cara_training: 1
name: fetch_free_her_td3_tcpframe
env: {robot: fetch, n_obstacles: 0, dynamic: false, reward: {mode: sparse}, observation_frame: tcp}
agent:
  algo: her_td3
  net_arch: [256, 256, 256]
  action_noise: 0.1
  hyperparameters: {learning_rate: 0.001, batch_size: 256, learning_starts: 1000, gamma: 0.95}
total_steps: 20000
epoch_steps: 2000
n_envs: 1
seed: 0
validation: {episodes: 100, seed: 10000, batch: 25}
