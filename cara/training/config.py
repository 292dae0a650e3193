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

``env`` is :class:`cara.envs.config.EnvConfig` itself (every key of it may be given; its own
checks apply, with their key paths under ``env``). Read through :mod:`cara.config`, the one
reader of cara's configuration files. Units: steps are environment steps (summed over
vectorised envs).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator
from pydantic_core import PydanticCustomError

from cara.config import (
    YamlDocument,
    parse_key_path,
    read_yaml_document,
    require_mapping,
    validate_model,
)
from cara.envs.config import EnvConfig
from cara.errors import CaraError, ConfigError
from cara.shield.config import ShieldConfig

__all__ = [
    "ALGOS",
    "MAX_OBSTACLES",
    "AgentSection",
    "LagrangianSection",
    "ShapingSection",
    "TrainConfig",
    "TrainScenariosSection",
    "load_config",
]

#: Most obstacle slots a training config may ask for.
MAX_OBSTACLES = 8

#: her_ddpg: the paper's baseline (HER + DDPG, sparse reward); her_td3, her_sac: HER with TD3 /
#: SAC; hra: HRA-HER (reward mode hra2 or hran; base ddpg or td3); ppo: on-policy baseline.
ALGOS = ("her_ddpg", "her_td3", "her_sac", "hra", "ppo")


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class LagrangianSection(_Model):
    """Lagrangian constraint on the per-step cost (``info["cost"]``, safety-gymnasium's
    convention: 1 on a step with a collision). A cost critic is learned beside the reward
    critic and the actor maximises ``Q_r - lambda Q_c``; the multiplier follows the measured
    episode cost (sum of ``info["cost"]`` over an episode) by projected dual ascent,
    ``lambda <- clip(lambda + lr (J_c - cost_limit), 0, max)`` (cara.training.lagrangian)."""

    cost_limit: float = Field(
        ge=0, description="allowed mean episode cost (colliding steps per episode)"
    )
    lr: float = Field(0.05, gt=0, description="multiplier step per unit of (episode cost - limit)")
    init: float = Field(0.0, ge=0, description="multiplier at the start")
    max: float = Field(100.0, gt=0, description="upper bound of the multiplier")


class ShapingSection(_Model):
    """Dense, potential-based distance shaping (cara.training.shaping): the learner's reward
    gets ``F = gamma Phi(s') - Phi(s)`` with ``Phi(s) = -weight max(0, 1 - d(s) / distance_m)``,
    ``d`` the arm-obstacle distance ``info["min_obstacle_distance_m"]`` (Phi(s') = 0 when the
    episode terminates). gamma is the agent's discount."""

    weight: float = Field(gt=0, description="potential at contact (reward units)")
    distance_m: float = Field(0.10, gt=0, le=1.0, description="distance where the potential starts")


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
    lagrangian: LagrangianSection | None = Field(
        None, description="cost constraint (her_ddpg, her_td3, hra): cara.training.lagrangian"
    )
    shaping: ShapingSection | None = Field(
        None, description="dense distance shaping (off-policy agents): cara.training.shaping"
    )
    normalize_observations: bool = Field(
        False,
        description="normalise every observation entry by its running mean and std inside "
        "the networks (cara.training.normalize; HER baselines do)",
    )


class TrainScenariosSection(_Model):
    """The training episodes' scenario mix (cara.training.curriculum): ``candidates``
    scenarios from the env's own generator (``cara.scenarios``, split ``train``, winnable),
    each classified by rolling out the straight line (``StraightLinePolicy``) in the env;
    a reset draws a straight-line-blocked one with probability ``blocked_share`` and another
    candidate otherwise. ``null`` (the default): the env's own sampler, fresh draws."""

    blocked_share: float = Field(ge=0, le=1, description="share of blocked training episodes")
    candidates: int = Field(3000, ge=1, description="scenarios drawn and classified at start")
    seed: int = Field(1, ge=0, description="generator seed (not the validation's or a split's)")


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
    env: EnvConfig = EnvConfig()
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
    shield: ShieldConfig | None = Field(
        None,
        description="act through the safety shield (cara.shield) in training and validation: "
        "true (default settings), false (none, the default) or a mapping of its settings "
        "(cara.shield.ShieldConfig)",
    )
    train_scenarios: TrainScenariosSection | None = None

    @field_validator("shield", mode="before")
    @classmethod
    def _shield_flag(cls, value):
        """``true``: the default settings, ``false``: no shield; a mapping is validated as
        :class:`ShieldConfig` (its issues at ``shield.KEY``)."""
        if isinstance(value, bool):
            return ShieldConfig() if value else None
        if value is None or isinstance(value, (dict, ShieldConfig)):
            return value
        raise PydanticCustomError(
            "cara",
            "not a shield setting",
            {"found": repr(value), "expected": "true, false or a mapping of shield settings"},
        )

    @field_validator("env", mode="wrap")
    @classmethod
    def _env_checks(cls, value, handler):
        """EnvConfig's own checks (a :class:`ConfigError` from its ``__post_init__``) as
        validation errors at their key path under ``env``, like every other field's."""
        try:
            env = handler(value)
        except CaraError as exc:
            sub = parse_key_path(exc.key_path)
            raise PydanticCustomError(
                "cara",
                exc.message,
                {
                    "found": exc.found,
                    "expected": exc.expected,
                    "loc": sub[1:] if sub[:1] == ("env",) else sub,
                },
            ) from None
        if env.n_obstacles > MAX_OBSTACLES:
            raise PydanticCustomError(
                "cara",
                "too many obstacle slots",
                {
                    "found": repr(env.n_obstacles),
                    "expected": f"at most {MAX_OBSTACLES}",
                    "loc": ("n_obstacles",),
                },
            )
        return env

    def check(self, file: str | Path | None = None) -> TrainConfig:
        """Cross-field checks (reward mode vs algorithm; a layout run's scenarios)."""
        mode = self.env.reward.mode
        algo = self.agent.algo
        if self.env.layout is not None and self.train_scenarios is not None:
            raise ConfigError(
                "a layout run draws its scenarios from the layout's hazard zones",
                file=file,
                key_path="train_scenarios",
                found="train_scenarios with env.layout",
                expected="no train_scenarios (env.layout_scenarios sets the layout set's size)",
            )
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
        for key, allowed, why in (
            ("lagrangian", ("her_ddpg", "her_td3", "hra"), "has no cost critic"),
            ("shaping", ("her_ddpg", "her_td3", "her_sac", "hra"), "has no replay buffer"),
        ):
            if getattr(self.agent, key) is not None and algo not in allowed:
                raise ConfigError(
                    f"{algo} {why} (agent.{key})",
                    file=file,
                    key_path=f"agent.{key}",
                    found=repr(algo),
                    expected=f"agent.algo {' | '.join(allowed)} (or no {key} section)",
                )
        return self


def parse_config(
    data: Any,
    file: str | Path | None = None,
    overrides: dict | None = None,
    doc: YamlDocument | None = None,
) -> TrainConfig:
    """Validate a mapping as a :class:`TrainConfig` (``overrides`` merged at the top level;
    ``doc``: the YAML document ``data`` came from, for line numbers)."""
    data = require_mapping(
        data, file, ConfigError, expected="a YAML mapping", what="training config", doc=doc
    )
    if overrides:
        data = _merge(data, overrides)
    cfg = validate_model(data, TrainConfig, ConfigError, file=file, doc=doc, what="training config")
    return cfg.check(file)


def _merge(base: dict, extra: dict) -> dict:
    out = dict(base)
    for k, v in extra.items():
        out[k] = (
            _merge(out.get(k, {}), v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
        )
    return out


def read_mapping(path: str | Path, what: str) -> tuple[Path, YamlDocument, dict]:
    """``(absolute path, document, mapping)`` of a training or sweep YAML file; ConfigError
    naming the file, the line and what was found."""
    path, doc = read_yaml_document(path, ConfigError, what=what)
    data = require_mapping(
        doc.data, path, ConfigError, expected="a YAML mapping", what=what, doc=doc
    )
    return path, doc, data


def load_config(path: str | Path, overrides: dict | None = None) -> TrainConfig:
    """Read and validate a training config YAML file."""
    path, doc, data = read_mapping(path, "training config")
    cfg = parse_config(data, path, overrides, doc=doc)
    scen = cfg.validation.scenarios
    if scen is not None and not Path(scen).is_absolute():
        val = cfg.validation.model_copy(update={"scenarios": str(path.parent / scen)})
        cfg = cfg.model_copy(update={"validation": val})
    lay = cfg.env.layout
    if lay is not None and not Path(lay).is_absolute():
        env = dataclasses.replace(cfg.env, layout=str((path.parent / lay).resolve()))
        cfg = cfg.model_copy(update={"env": env})
    return cfg
