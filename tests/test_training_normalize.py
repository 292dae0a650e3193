"""agent.normalize_observations: the running statistics inside the networks (real SB3 model on
the real UR5 env), saved with the model and copied to the target networks."""

from __future__ import annotations

import numpy as np
import torch as th
from gymnasium import spaces
from test_training import small_config

from cara.training.config import parse_config
from cara.training.hra import HRA
from cara.training.normalize import RunningNormExtractor
from cara.training.run import _vec_env, train


def _space():
    box = lambda n: spaces.Box(-100.0, 100.0, (n,), dtype=np.float64)  # noqa: E731
    return spaces.Dict({"achieved_goal": box(3), "desired_goal": box(3), "observation": box(4)})


def test_running_statistics_are_those_of_every_row_seen_in_training_mode():
    ext = RunningNormExtractor(_space(), clip=5.0, min_std=1e-2).double()
    rng = np.random.default_rng(0)
    rows = []
    for n in (1, 7, 32, 3):  # uneven batches: the combination must not depend on them
        batch = {
            "achieved_goal": rng.normal(1.0, 0.1, (n, 3)),
            "desired_goal": rng.normal(-2.0, 3.0, (n, 3)),
            "observation": np.c_[rng.normal(0.0, 30.0, (n, 3)), np.ones(n)],
        }
        rows.append(np.concatenate([batch[k] for k in sorted(batch)], axis=1))
        ext.train()
        ext({k: th.tensor(v) for k, v in batch.items()})
    seen = np.concatenate(rows)
    assert int(ext.running_count) == len(seen) == 43
    np.testing.assert_allclose(ext.running_mean.numpy(), seen.mean(axis=0), rtol=1e-12)
    var = (ext.running_m2 / ext.running_count).numpy()
    np.testing.assert_allclose(var, seen.var(axis=0), rtol=1e-10, atol=1e-14)
    # Evaluation mode: fixed statistics, standardised and clipped entries, constant -> 0.
    ext.eval()
    x = {
        "achieved_goal": th.tensor([[1.0, 1.0, 1.0]]),
        "desired_goal": th.tensor([[-2.0] * 3]),
        "observation": th.tensor([[1e4, 0.0, -1e4, 1.0]]),
    }
    z = ext(x).numpy()[0]
    assert int(ext.running_count) == 43
    std = np.maximum(np.sqrt(seen.var(axis=0)), 1e-2)
    flat = np.r_[1.0, 1.0, 1.0, -2.0, -2.0, -2.0, 1e4, 0.0, -1e4, 1.0]
    np.testing.assert_allclose(
        z, np.clip((flat - seen.mean(axis=0)) / std, -5, 5), rtol=1e-6
    )  # float32 out
    assert z[6] == 5.0 and z[8] == -5.0 and z[9] == 0.0


def test_normalising_model_trains_saves_its_statistics_and_copies_them_to_the_targets(tmp_path):
    data = small_config({"algo": "her_td3", "normalize_observations": True}, "sparse")
    s = train(parse_config(data), output=tmp_path, resume=False)
    assert s.status == "completed"
    cfg = parse_config(data)
    venv = _vec_env(cfg)
    model = HRA.load(tmp_path / "model.zip", env=venv, device="cpu")
    pol = model.policy
    ext = pol.actor.features_extractor
    assert isinstance(ext, RunningNormExtractor) and float(ext.running_count) > 1000
    for net in (pol.critic, pol.actor_target, pol.critic_target):
        assert isinstance(net.features_extractor, RunningNormExtractor)
        assert float(net.features_extractor.running_count) > 1000
    # The actor target holds the actor's statistics of the last policy update.
    np.testing.assert_allclose(
        pol.actor_target.features_extractor.running_mean.numpy(),
        ext.running_mean.numpy(),
        rtol=0.05,
        atol=1e-3,
    )
    obs = venv.reset()
    count = float(ext.running_count)
    a1, _ = model.predict(obs, deterministic=True)
    a2, _ = model.predict(obs, deterministic=True)  # predicting does not move the statistics
    assert np.array_equal(a1, a2) and float(ext.running_count) == count
