# The paper's punish-weight sweep (Fig. 2-a): alpha_collision x agents on UR5 with three static
# obstacles, 300,000 steps per trial with the throughput settings (4 envs, one 512-sample update
# per 4 env steps; ~40 min per trial on one core, so 18 trials take ~6 h on a 2-core machine and
# ~40 min on a Ray cluster with 18 CPUs).
# cara sweep training/sweep_punish_weight.yaml [-o runs/punish] [--address auto]
cara_sweep: 1
name: punish_weight
base: ur5_static3_her_fast.yaml
variants:
  her: {agent: {algo: her_ddpg}, env: {reward: {mode: sparse}}}
  hra2: {agent: {algo: hra, base: ddpg}, env: {reward: {mode: hra2}}}
  hran: {agent: {algo: hra, base: ddpg}, env: {reward: {mode: hran}}}
grid:
  env.reward.alpha_collision: [0.5, 1, 2, 5, 10, 20]
num_cpus: 2
cpus_per_trial: 1
metric: best_val_safe_success
