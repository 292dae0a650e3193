"""Training configurations (``training/*.yaml``), validated with precise errors.

A config names the environment, the agent and the budget::

    cara_training: 1
    name: ur5_static3_hra2
    env: {robot: ur5, n_obstacles: 3, dynamic: false, reward: {mode: hra2, alpha_collision: 1.0}}
    agent: {algo: hra, base: ddpg, hyperparameters: {learning_rate: 0.001, batch_size: 256}}
    total_steps: 300000
    epoch_steps: 5000          # the paper's epoch
    n_envs: 1
    seed: 0
    validation: {episodes: 100, seed: 10000}

Units: steps are environment steps (summed over vectorised envs).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from cara.errors import ConfigError, Issue
from cara.robots.builtin import BUILTIN_MODEL_IDS

__all__ = ["ALGOS", "EnvSection", "RewardSection", "AgentSection", "TrainConfig", "load_config"]

#: her_ddpg: the paper's baseline (HER + DDPG, sparse reward); her_td3, her_sac: HER with TD3 /
#: SAC; hra: HRA-HER (reward mode hra2 or hran; base ddpg or td3); ppo: on-policy baseline.
ALGOS = ("her_ddpg", "her_td3", "her_sac", "hra", "ppo")


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class RewardSection(_Model):
    mode: Literal["sparse", "hra2", "hran"] = "sparse"
    alpha_goal: float = Field(1.0, ge=0)
    alpha_collision: float = Field(1.0, ge=0, description="the paper's punish weight")
    distance_threshold: float = Field(0.05, gt=0, description="metres")


class EnvSection(_Model):
    robot: Literal[BUILTIN_MODEL_IDS] = "ur5"  # type: ignore[valid-type]
    n_obstacles: int = Field(3, ge=0, le=8)
    dynamic: bool = False
    human: bool = False
    step_size: float = Field(0.05, gt=0, description="metres per unit action")
    reward: RewardSection = RewardSection()
    observation_frame: Literal["cell", "base", "tcp"] = Field(
        "cell", description="cara.envs.config.OBSERVATION_FRAMES"
    )


class AgentSection(_Model):
    algo: Literal["her_ddpg", "her_td3", "her_sac", "hra", "ppo"]
    base: Literal["ddpg", "td3"] = Field(
        "ddpg", description="for hra: the actor-critic it builds on"
    )
    n_sampled_goal: int = Field(4, ge=0)
    goal_selection_strategy: Literal["future", "final", "episode"] = "future"
    net_arch: list[int] = [256, 256, 256]
    action_noise: float = Field(0.1, ge=0, description="Gaussian exploration noise (off-policy)")
    hyperparameters: dict[str, Any] = {}


class ValidationSection(_Model):
    """Fixed validation episodes, the same every epoch.

    Without ``scenarios`` the episodes are the env's internal sampler (the built-in cell's
    workspace) reset with seeds ``seed, seed + 1, ...``; with ``scenarios`` (a ``.npz`` written
    by ``cara scenarios --split validation`` or :func:`cara.scenarios.save_scenarios`, e.g. the
    5 cm goal grid) the first ``episodes`` scenarios of that file are used (all when
    ``episodes`` is larger); with ``strategy`` (and no file) the validation split of that
    ``cara.scenarios`` strategy on the env's built-in cell (5 cm goal grid,
    :mod:`cara.training.validation`), ``episodes`` of them at evenly spaced indices (all when
    ``episodes`` is larger). ``batch`` envs run in lockstep with one batched policy call per
    step.
    """

    episodes: int = Field(100, ge=1)
    seed: int = 10_000
    batch: int = Field(25, ge=1, description="validation envs stepped in lockstep")
    scenarios: str | None = Field(None, description="scenario file (.npz); relative to the config")
    strategy: str | None = Field(
        None,
        description="cara.scenarios strategy (static3, dynamic3, ...): its 5 cm validation grid "
        "for the env's built-in cell (cara.training.validation)",
    )


class TrainConfig(_Model):
    cara_training: Literal[1] = 1
    name: str
    env: EnvSection = EnvSection()
    agent: AgentSection
    total_steps: int = Field(gt=0)
    epoch_steps: int = Field(5000, gt=0)
    n_envs: int = Field(1, ge=1)
    vec_env: Literal["dummy", "subproc"] = "dummy"
    seed: int = 0
    device: str = "cpu"
    torch_threads: int = Field(
        1, ge=1, description="torch intra-op threads (1: no oversubscription of shared cores)"
    )
    validation: ValidationSection = ValidationSection()

    def check(self, file: str | Path | None = None) -> TrainConfig:
        """Cross-field checks (reward mode vs algorithm)."""
        mode = self.env.reward.mode
        algo = self.agent.algo
        if algo == "hra" and mode == "sparse":
            raise ConfigError(
                "HRA needs a decomposed reward",
                file=file,
                key_path="env.reward.mode",
                found=repr(mode),
                expected="'hra2' or 'hran' with agent.algo 'hra'",
            )
        if algo != "hra" and mode != "sparse":
            raise ConfigError(
                f"{algo} trains on the scalar reward",
                file=file,
                key_path="env.reward.mode",
                found=repr(mode),
                expected="'sparse' (or agent.algo: hra)",
            )
        return self


def _loc(loc) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def parse_config(
    data: Any, file: str | Path | None = None, overrides: dict | None = None
) -> TrainConfig:
    """Validate a mapping as a :class:`TrainConfig` (``overrides`` merged at the top level)."""
    if not isinstance(data, dict):
        raise ConfigError(
            "a training config must be a mapping",
            file=file,
            found=type(data).__name__,
            expected="a YAML mapping",
        )
    if overrides:
        data = _merge(data, overrides)
    try:
        return TrainConfig.model_validate(data).check(file)
    except ValidationError as exc:
        issues = [
            Issue(_loc(e["loc"]), e["msg"], found=repr(e.get("input"))[:80]) for e in exc.errors()
        ]
        raise ConfigError(file=file, issues=issues) from None


def _merge(base: dict, extra: dict) -> dict:
    out = dict(base)
    for k, v in extra.items():
        out[k] = (
            _merge(out.get(k, {}), v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
        )
    return out


def read_yaml(path: Path):
    """The YAML document of ``path`` (safe loader); ConfigError naming the file and line."""
    try:
        return yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError("no such file", file=path) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise ConfigError(
            f"not valid YAML: {getattr(exc, 'problem', exc)}",
            file=path,
            line=mark.line + 1 if mark else None,
        ) from None


def load_config(path: str | Path, overrides: dict | None = None) -> TrainConfig:
    """Read and validate a training config YAML file."""
    path = Path(path)
    cfg = parse_config(read_yaml(path), path, overrides)
    scen = cfg.validation.scenarios
    if scen is not None and not Path(scen).is_absolute():
        val = cfg.validation.model_copy(update={"scenarios": str(path.parent / scen)})
        cfg = cfg.model_copy(update={"validation": val})
    return cfg
