"""RL training on the safe-reach environments: the only package that imports torch.

- :mod:`cara.training.buffers` -- HER replay buffer that stores per-obstacle contact forces
  and relabels only the goal-dependent reward component.
- :mod:`cara.training.hra` -- HRA: a TD3/DDPG critic with one head per reward component.
- :mod:`cara.training.config` -- training and sweep configurations (YAML).
- :mod:`cara.training.run` -- :func:`train`, checkpoints, resume, logs, summary.
- :mod:`cara.training.sweep` -- Ray Tune sweeps.

Stable-baselines3 model and checkpoint files are pickle-based: load only files you trust.
"""

__all__ = ["train"]


def __getattr__(name: str):
    if name == "train":
        from cara.training.run import train

        return train
    raise AttributeError(name)
