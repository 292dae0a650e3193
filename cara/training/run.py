"""``train(config)``: build envs and agent, learn with per-epoch validation, checkpoints, resume.

Output folder layout (``runs/<name>/`` by default)::

    logs/runNNN/          SB3 logger per start (progress.csv + TensorBoard events), incl.
                          the epoch metrics (epoch/val_safe_success ...); a resume adds run001 ...
    epochs.csv            one row per epoch: steps, train and validation safe success ...
    checkpoint/           model.zip, replay_buffer.pkl, state.json (latest epoch; resume)
    model.zip             final model            summary.json   final figures
    learning_curve.png    validation safe success rate per epoch

``model.zip`` and ``replay_buffer.pkl`` are stable-baselines3 files (pickle-based): load only
files you trust. ``state.json`` and ``summary.json`` are plain JSON.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import signal
import threading
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from cara.config import validate_model
from cara.errors import ConfigError
from cara.io import atomic_write_figure, atomic_write_json, atomic_write_text
from cara.training.config import TrainConfig, load_config

__all__ = [
    "EpochRecord",
    "TrainSummary",
    "make_env",
    "make_model",
    "quiet_logger",
    "train",
    "training_scenarios",
]


@dataclass(frozen=True)
class EpochRecord:
    """Metrics after one epoch (``epoch_steps`` env steps). Rates in [0, 1]."""

    epoch: int
    steps: int
    train_safe_success: float
    train_episodes: int
    val_safe_success: float
    val_success: float
    val_collision: float
    wall_s: float


@dataclass(frozen=True)
class TrainSummary:
    name: str
    algo: str
    steps: int
    epochs: int
    status: str  # completed | interrupted
    final_val_safe_success: float | None
    best_val_safe_success: float | None
    steps_per_s: float
    wall_s: float
    output: str
    model: str | None
    records: tuple[EpochRecord, ...] = field(default_factory=tuple)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["records"] = [asdict(r) for r in self.records]
        return d


def make_env(cfg: TrainConfig, seed: int | None = None, scenarios=None):
    """One safe-reach env for ``cfg.env`` (not vectorised): the built-in cell of
    ``env.robot``, or with ``env.layout`` the layout's robot and task on scenarios from its
    hazard zones (:mod:`cara.training.layout_source`); ``scenarios``: its scenario source
    (None: the env's own sampler or the layout's set; a
    :class:`cara.training.curriculum.ScenarioMix`, ...); with ``cfg.shield`` (a
    :class:`cara.shield.ShieldConfig`) the env acts through a :class:`cara.shield.Shield` (its
    motion filter)."""
    from cara.envs.safe_reach import SafeReachEnv

    e = cfg.env
    if e.layout is not None and scenarios is None:
        from cara.training.layout_source import layout_env, layout_source

        src = layout_source(e, log=_quiet)
        env = layout_env(src, e, seed=cfg.seed, n=e.layout_scenarios)
    else:
        env = SafeReachEnv(config=e, scenarios=scenarios)
    if cfg.shield:
        from cara.shield import install_shield

        install_shield(env, cfg.shield)
    if seed is not None:
        env.reset(seed=seed)
    return env


def checkpoint_config(state: dict, path: Path) -> TrainConfig:
    """The config a checkpoint's ``state.json`` was written with, validated again (so a file
    written before ``env`` held every EnvConfig key compares equal to the same config now)."""
    return validate_model(
        state.get("config"), TrainConfig, ConfigError, file=path, what="checkpoint config"
    )


def training_scenarios(cfg: TrainConfig):
    """The training envs' scenario source: None (the env's own sampler) or, with
    ``train_scenarios``, the :class:`cara.training.curriculum.ScenarioMix` (deterministic in
    its seed: a resumed run rebuilds the same mix). The straight line is classified without
    the shield (blocked means: the unfiltered straight motion touches a box)."""
    ts = cfg.train_scenarios
    if ts is None:
        return None
    from cara.training.curriculum import training_mix

    bare = make_env(cfg.model_copy(update={"shield": False}))
    return training_mix(bare, ts.blocked_share, ts.candidates, ts.seed)


def _quiet(*_args) -> None:
    """A log function that prints nothing (the layout source of every env after the first)."""


def _vec_env(cfg: TrainConfig, scenarios=None):
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    fns = [_EnvFactory(cfg, cfg.seed + i, scenarios) for i in range(cfg.n_envs)]
    if cfg.vec_env == "subproc" and cfg.n_envs > 1:
        return SubprocVecEnv(fns, start_method="forkserver")
    return DummyVecEnv(fns)


@dataclass(frozen=True)
class _EnvFactory:
    """Picklable env constructor for SubprocVecEnv."""

    cfg: TrainConfig
    seed: int
    scenarios: object = None

    def __call__(self):
        from stable_baselines3.common.monitor import Monitor

        env = make_env(self.cfg, scenarios=self.scenarios)
        env.reset(seed=self.seed)
        return Monitor(env, info_keywords=("is_success", "collided"))


_OFF_POLICY_DEFAULTS = dict(
    learning_rate=1e-3,
    buffer_size=1_000_000,
    batch_size=256,
    gamma=0.95,
    tau=0.05,
    learning_starts=1000,
)


def quiet_logger():
    """An SB3 logger that writes nothing anywhere. SB3 configures its own logger at
    ``learn()`` unless one was set, and that one creates an empty ``/tmp/SB3-<date>`` folder
    every time, even at ``verbose=0``; :func:`make_model` sets this one (``train`` then
    replaces it with the run folder's)."""
    from stable_baselines3.common.logger import Logger

    return Logger(folder=None, output_formats=[])


def make_model(cfg: TrainConfig, venv):
    """The stable-baselines3 model for ``cfg.agent`` on ``venv`` (with :func:`quiet_logger`)."""
    model = _make_model(cfg, venv)
    model.set_logger(quiet_logger())
    return model


def _make_model(cfg: TrainConfig, venv):
    import torch as th
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.noise import NormalActionNoise

    from cara.training.buffers import ComponentHerReplayBuffer
    from cara.training.hra import HRA, HRAMultiInputPolicy

    a = cfg.agent
    hp = dict(a.hyperparameters)
    common = dict(seed=cfg.seed, device=cfg.device, verbose=0)
    act_dim = venv.action_space.shape[0]
    features = {}
    if a.normalize_observations:
        from cara.training.normalize import RunningNormExtractor

        features = dict(features_extractor_class=RunningNormExtractor)
    if a.algo == "ppo":
        kw = dict(n_steps=1024, batch_size=256, gamma=0.98, learning_rate=3e-4)
        kw.update(hp)
        return PPO(
            "MultiInputPolicy",
            venv,
            policy_kwargs=dict(net_arch=list(a.net_arch), **features),
            **kw,
            **common,
        )
    kw = dict(_OFF_POLICY_DEFAULTS)
    # The buffer never needs more rows than the run has steps (a 1e6-row buffer costs memory
    # and a ~0.6 GB replay_buffer.pkl per checkpoint); a longer resumed run wraps it (FIFO).
    kw["buffer_size"] = min(kw["buffer_size"], max(cfg.total_steps, 10_000))
    kw.update(hp)
    # HER samples only complete episodes: the first ends after max_steps steps of every env.
    kw["learning_starts"] = max(
        int(kw["learning_starts"]), venv.num_envs * int(venv.get_attr("config", [0])[0].max_steps)
    )
    buffer_kwargs = dict(
        n_sampled_goal=a.n_sampled_goal, goal_selection_strategy=a.goal_selection_strategy
    )
    n_components = int(venv.get_attr("n_components", indices=[0])[0])
    if a.shaping is not None:
        from cara.training.shaping import head_weights

        buffer_kwargs["shaping"] = dict(
            weight=a.shaping.weight,
            distance_m=a.shaping.distance_m,
            gamma=float(kw["gamma"]),
            heads=head_weights(cfg.env.reward.mode, n_components).tolist(),
        )
    extra = {}
    if a.lagrangian is not None:
        buffer_kwargs["cost"] = True
        extra["lagrangian"] = a.lagrangian.model_dump()
    noise = (
        NormalActionNoise(np.zeros(act_dim), a.action_noise * np.ones(act_dim))
        if a.action_noise
        else None
    )
    if a.algo == "her_sac":
        return SAC(
            "MultiInputPolicy",
            venv,
            replay_buffer_class=ComponentHerReplayBuffer,
            replay_buffer_kwargs=buffer_kwargs,
            policy_kwargs=dict(net_arch=list(a.net_arch), **features),
            **kw,
            **common,
        )
    n_heads = n_components if a.algo == "hra" else 1
    n_heads += 1 if a.lagrangian is not None else 0  # the cost critic
    base = "ddpg" if a.algo == "her_ddpg" else ("td3" if a.algo == "her_td3" else a.base)
    if base == "ddpg":
        kw.setdefault("policy_delay", 1)
        kw.setdefault("target_policy_noise", 0.0)
        kw.setdefault("target_noise_clip", 0.0)
        n_critics = 1
    else:
        n_critics = 2
    # The critic networks as one batched network and Adam's fused CPU kernel: the same
    # maths as separate networks and per-tensor Adam, fewer ops per update (docs/training.md).
    policy_kwargs = dict(
        net_arch=list(a.net_arch),
        n_heads=n_heads,
        n_critics=n_critics,
        activation_fn=th.nn.ReLU,
        ensemble_critic=True,
        optimizer_kwargs=dict(fused=True),
        **features,
    )
    return HRA(
        HRAMultiInputPolicy,
        venv,
        replay_buffer_class=ComponentHerReplayBuffer,
        replay_buffer_kwargs=buffer_kwargs,
        policy_kwargs=policy_kwargs,
        action_noise=noise,
        **extra,
        **kw,
        **common,
    )


def _validation(cfg: TrainConfig) -> tuple[list, dict]:
    """The validation envs (``validation.batch`` of them) and the episodes for ``evaluate``."""
    v = cfg.validation
    if cfg.env.layout is not None and v.scenarios is None:
        from cara.training.layout_source import layout_source, layout_validation

        src = layout_source(cfg.env, log=_quiet)
        scen = layout_validation(src, v.strategy, v.episodes, v.seed)
        episodes = {"scenarios": scen}
    elif v.scenarios is not None:
        from cara.scenarios import load_scenarios

        scen = load_scenarios(v.scenarios)
        episodes = {"scenarios": [scen[i] for i in range(min(v.episodes, len(scen)))]}
    elif v.strategy is not None:
        from cara.training.validation import validation_scenarios

        scen = validation_scenarios(make_env(cfg), v.strategy, v.episodes, seed=v.seed)
        episodes = {"scenarios": scen}
    else:
        episodes = {"seeds": [v.seed + i for i in range(v.episodes)]}
    n = min(v.batch, len(next(iter(episodes.values()))))
    return [make_env(cfg) for _ in range(n)], episodes


def _model_class(cfg: TrainConfig):
    from stable_baselines3 import PPO, SAC

    from cara.training.hra import HRA

    return {"ppo": PPO, "her_sac": SAC}.get(cfg.agent.algo, HRA)


def _save_checkpoint(model, out: Path, records: list[EpochRecord], cfg: TrainConfig) -> None:
    ck = out / "checkpoint"
    ck.mkdir(parents=True, exist_ok=True)
    tmp = ck / ".model.tmp.zip"  # SB3 keeps a name that ends in .zip
    model.save(tmp)
    os.replace(tmp, ck / "model.zip")
    if hasattr(model, "replay_buffer") and model.replay_buffer is not None:
        tmpb = ck / ".replay_buffer.tmp.pkl"
        model.save_replay_buffer(tmpb)
        os.replace(tmpb, ck / "replay_buffer.pkl")
    atomic_write_json(
        ck / "state.json",
        {
            "steps": int(model.num_timesteps),
            "records": [asdict(r) for r in records],
            "config": cfg.model_dump(),
        },
    )


def _write_epochs_csv(out: Path, records: list[EpochRecord]) -> None:
    buf = io.StringIO()
    fields = list(EpochRecord.__dataclass_fields__)
    w = csv.DictWriter(buf, fieldnames=fields)
    w.writeheader()
    for r in records:
        w.writerow(asdict(r))
    atomic_write_text(out / "epochs.csv", buf.getvalue())


def _plot(out: Path, records: list[EpochRecord], title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    steps = [r.steps for r in records]
    ax.plot(steps, [r.val_safe_success for r in records], label="validation safe success")
    ax.plot(
        steps, [r.train_safe_success for r in records], label="training safe success", alpha=0.6
    )
    ax.set_xlabel("environment steps")
    ax.set_ylabel("rate")
    ax.set_ylim(0, 1)
    ax.set_title(title)
    ax.legend(loc="lower right")
    fig.tight_layout()
    atomic_write_figure(out / "learning_curve.png", fig)


@contextlib.contextmanager
def _stop_signals():
    """While training: SIGTERM (a ``kill``, a scheduler's pre-emption) and SIGINT stop it like
    Ctrl-C (checkpoint, status ``interrupted``), also when SIGINT was ignored because the
    process was started in the background. Main thread only (elsewhere a no-op); the previous
    handlers come back afterwards."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    previous = {sig: signal.getsignal(sig) for sig in (signal.SIGTERM, signal.SIGINT)}
    signal.signal(signal.SIGTERM, stop)
    if previous[signal.SIGINT] in (signal.SIG_IGN, signal.SIG_DFL, None):
        signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler if handler is not None else signal.SIG_DFL)


def train(
    config: TrainConfig | str | Path,
    *,
    output: str | Path | None = None,
    resume: bool = True,
    progress_bar: bool = False,
    total_steps: int | None = None,
) -> TrainSummary:
    """Train the agent of ``config``; resume from ``output/checkpoint`` when it exists.

    Every ``epoch_steps`` env steps the policy is evaluated (deterministically) on the fixed
    validation episodes (``validation.episodes`` seeds from ``validation.seed``: the same
    scenarios every epoch), a checkpoint is written, and a row is added to ``epochs.csv``.
    Ctrl-C, SIGINT or SIGTERM writes a checkpoint and returns a summary with status
    ``interrupted``; running it again resumes.
    """
    import torch as th
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.logger import configure

    from cara.verify import evaluate

    cfg = config if isinstance(config, TrainConfig) else load_config(config)
    if total_steps is not None:
        cfg = cfg.model_copy(update={"total_steps": int(total_steps)})
    # Torch's default intra-op pool takes every core; on a shared machine (and next to the
    # env stepping) that oversubscribes them and was the main cause of 2-3 steps/s.
    th.set_num_threads(cfg.torch_threads)
    out = Path(output) if output is not None else Path("runs") / cfg.name
    if cfg.env.layout is not None:  # the hazard zones first (reused or assessed), then the envs
        from cara.training.layout_source import layout_source

        layout_source(cfg.env)  # a bad layout is refused before the run folder exists
    out.mkdir(parents=True, exist_ok=True)
    venv = _vec_env(cfg, training_scenarios(cfg))
    records: list[EpochRecord] = []
    state_path = out / "checkpoint" / "state.json"
    if resume and state_path.exists():
        state = json.loads(state_path.read_text())
        before = checkpoint_config(state, state_path)
        for section in ("agent", "env"):
            if getattr(before, section) != getattr(cfg, section):
                raise ConfigError(
                    f"the checkpoint was written by a different {section} config",
                    file=state_path,
                    key_path=f"config.{section}",
                    found=repr(state.get("config", {}).get(section))[:120],
                    expected=f"the same {section} section, or --no-resume",
                )
        model = _model_class(cfg).load(
            out / "checkpoint" / "model.zip", env=venv, device=cfg.device
        )
        buf = out / "checkpoint" / "replay_buffer.pkl"
        if buf.exists() and hasattr(model, "load_replay_buffer"):
            model.load_replay_buffer(buf)
        records = [EpochRecord(**r) for r in state["records"]]
    else:
        model = make_model(cfg, venv)
    # SB3's CSV logger truncates its file: each start (fresh or resumed) logs to its own
    # folder so a resume keeps the earlier progress.csv and TensorBoard events.
    logs = out / "logs"
    start_no = len(list(logs.glob("run*"))) if logs.exists() else 0
    model.set_logger(configure(str(logs / f"run{start_no:03d}"), ["csv", "tensorboard"]))
    val_envs, val_kwargs = _validation(cfg)
    t_start = time.perf_counter()
    steps_start = int(model.num_timesteps)

    class _Epochs(BaseCallback):
        def __init__(self):
            super().__init__()
            self.safe = 0
            self.episodes = 0
            self.collided = np.zeros(venv.num_envs, dtype=bool)
            self.next_epoch = (model.num_timesteps // cfg.epoch_steps + 1) * cfg.epoch_steps
            self.t_epoch = time.perf_counter()

        def _on_step(self) -> bool:
            for i, (info, done) in enumerate(
                zip(self.locals["infos"], self.locals["dones"], strict=True)
            ):
                self.collided[i] |= bool(info.get("collided", False))
                if done:
                    self.episodes += 1
                    self.safe += bool(info.get("is_success")) and not self.collided[i]
                    self.collided[i] = False
            if self.num_timesteps >= self.next_epoch:
                self._epoch()
                self.next_epoch += cfg.epoch_steps
            return True

        def _epoch(self) -> None:
            stats = evaluate(self.model, val_envs, **val_kwargs)
            rec = EpochRecord(
                epoch=len(records) + 1,
                steps=int(self.num_timesteps),
                train_safe_success=self.safe / max(self.episodes, 1),
                train_episodes=self.episodes,
                val_safe_success=stats.safe_success,
                val_success=stats.success,
                val_collision=stats.collision,
                wall_s=time.perf_counter() - self.t_epoch,
            )
            records.append(rec)
            for k in ("train_safe_success", "val_safe_success", "val_success", "val_collision"):
                self.logger.record(f"epoch/{k}", getattr(rec, k))
            self.logger.dump(self.num_timesteps)
            _save_checkpoint(self.model, out, records, cfg)
            _write_epochs_csv(out, records)
            self.safe = self.episodes = 0
            self.t_epoch = time.perf_counter()

    status = "completed"
    remaining = cfg.total_steps - int(model.num_timesteps)
    try:
        with _stop_signals():
            if remaining > 0:
                model.learn(
                    remaining,
                    callback=_Epochs(),
                    reset_num_timesteps=False,
                    progress_bar=progress_bar,
                )
    except KeyboardInterrupt:
        status = "interrupted"
        _save_checkpoint(model, out, records, cfg)
    wall = time.perf_counter() - t_start
    model_path = None
    if status == "completed":
        tmp = out / ".model.tmp.zip"
        model.save(tmp)
        os.replace(tmp, out / "model.zip")
        model_path = str(out / "model.zip")
    if records:
        _write_epochs_csv(out, records)
        _plot(out, records, cfg.name)
    vals = [r.val_safe_success for r in records]
    summary = TrainSummary(
        name=cfg.name,
        algo=cfg.agent.algo,
        steps=int(model.num_timesteps),
        epochs=len(records),
        status=status,
        final_val_safe_success=vals[-1] if vals else None,
        best_val_safe_success=max(vals) if vals else None,
        steps_per_s=(int(model.num_timesteps) - steps_start) / max(wall, 1e-9),
        wall_s=wall,
        output=str(out),
        model=model_path,
        records=tuple(records),
    )
    atomic_write_json(out / "summary.json", summary.to_dict())
    venv.close()
    return summary
