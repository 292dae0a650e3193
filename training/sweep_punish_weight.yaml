# The paper's punish-weight sweep: alpha_collision x agents on UR5 with three static obstacles.
# cara sweep training/sweep_punish_weight.yaml [-o runs/punish] [--address auto]
cara_sweep: 1
name: punish_weight
base: ur5_static3_her.yaml
variants:
  her: {agent: {algo: her_ddpg}, env: {reward: {mode: sparse}}}
  hra2: {agent: {algo: hra, base: ddpg}, env: {reward: {mode: hra2}}}
  hran: {agent: {algo: hra, base: ddpg}, env: {reward: {mode: hran}}}
grid:
  env.reward.alpha_collision: [0.5, 1, 2, 5, 10, 20]
num_cpus: 2
cpus_per_trial: 1
metric: best_val_safe_success
