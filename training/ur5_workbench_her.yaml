# RL quick start (README): the bundled UR5 workbench layout with a person moving at random in its
# access areas (strategy `human_only`: a person in every episode, half of the persons at a hazard
# zone of the assessment, no boxes) -- the seed paper's final experiment. cara train assesses the layout first (or reuses reports/ur5_workbench/ when it is
# up to date) and trains HER + TD3 with the throughput settings (4 envs, one 512-sample update
# per 4 env steps). Validation: 50 evenly spaced episodes of the layout's validation split.
cara_training: 1
name: ur5_workbench_her
env:
  layout: ../layouts/ur5_workbench.yaml
  robot: ur5
  task: screw_driving
  n_obstacles: 0
  human: true
  strategy: human_only
  reward: {mode: sparse}
agent:
  algo: her_td3
  net_arch: [256, 256, 256]
  action_noise: 0.1
  # The 187 person-capsule inputs outweigh the 9 goal and TCP inputs without it: the actor
  # saturated at one constant action in the first 1,000 updates (docs/results.md, section 5).
  normalize_observations: true
  hyperparameters: {learning_rate: 0.001, batch_size: 512, learning_starts: 1000, gamma: 0.95,
                    train_freq: 1, gradient_steps: 1}
total_steps: 12000
epoch_steps: 2000
n_envs: 4
seed: 0
validation: {episodes: 50, seed: 0, batch: 25}
