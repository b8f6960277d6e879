"""Train PPO or SAC (stable-baselines3, torch on the CPU) from an experiment config.

A run directory ``<output_dir>/<name>-<timestamp>/`` holds the resolved config (``config.yaml``),
TensorBoard logs (``tb/``), periodic checkpoints (``checkpoints/``: model, optimiser state,
normalisation statistics, SAC's replay buffer), the best model by evaluation (``best/``) and the final
model (``final/``). Every file is written atomically (to a temporary name, then renamed). Ctrl-C or
SIGTERM saves a last checkpoint before exiting; ``resume(run_dir)`` continues from the newest one with
the step counter, optimiser state, replay buffer and normalisation intact.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import time
from pathlib import Path

import torch
import yaml
from threadpoolctl import threadpool_limits
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.logger import configure
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

from aarb_env.config import make_config
from aarb_env.fleet import observation_names
from aarb_env.registration import ENV_IDS
from agents.config import ExperimentConfig, load, parse
from agents.features import ObservationSubset, OddActorCriticPolicy, OddSACPolicy
from agents.vec_env import FleetVecEnv

ALGORITHMS = {"ppo": PPO, "sac": SAC}
ACTIVATION = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU, "elu": torch.nn.ELU}


def write_atomic(path: Path, write) -> None:
    """Call ``write(tmp_path)`` and rename the result onto ``path`` (no half-written files)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    write(tmp)
    os.replace(tmp, path)


def save_atomic(model, path: Path) -> None:
    """model.save to ``path`` (a .zip) atomically."""
    def write(tmp: Path) -> None:
        model.save(str(tmp))  # SB3 appends .zip when missing
        if not tmp.exists() and Path(str(tmp) + ".zip").exists():
            os.replace(str(tmp) + ".zip", tmp)
    write_atomic(path, write)


def make_env(config: ExperimentConfig, seed_offset: int = 0):
    venv = VecMonitor(FleetVecEnv(config.env_id, config.env_kwargs, config.num_envs, seed=config.seed + seed_offset))
    if config.normalize_observation or config.normalize_reward:
        gamma = config.algo.params.get("gamma", 0.99)
        venv = VecNormalize(venv, norm_obs=config.normalize_observation, norm_reward=config.normalize_reward,
                            gamma=gamma, clip_obs=1e6)
    return venv


def policy_indices(config: ExperimentConfig) -> list[int] | None:
    """Positions in the env's observation of the entries ``policy.observation`` names ('preview': every
    road-preview entry); None when the network sees the whole observation."""
    if config.policy.observation is None:
        return None
    names = observation_names(make_config(**{**ENV_IDS[config.env_id], **config.env_kwargs}))
    wanted = [n for name in config.policy.observation
              for n in ([m for m in names if m.startswith("preview_")] if name == "preview" else [name])]
    return [names.index(n) for n in wanted]


def make_model(config: ExperimentConfig, venv):
    policy_kwargs = {"net_arch": list(config.policy.net_arch), "activation_fn": ACTIVATION[config.policy.activation],
                     "log_std_init": config.policy.log_std_init}
    indices = policy_indices(config)
    if indices is not None:
        policy_kwargs.update(features_extractor_class=ObservationSubset, features_extractor_kwargs={"indices": indices})
    cls = ALGORITHMS[config.algo.name]
    policy = "MlpPolicy" if config.policy.actor_bias else {"ppo": OddActorCriticPolicy, "sac": OddSACPolicy}[config.algo.name]
    return cls(policy, venv, seed=config.seed, device="cpu", verbose=0, policy_kwargs=policy_kwargs,
               **config.algo.params)


class CheckpointCallback(BaseCallback):
    """Saves a checkpoint every ``every_steps`` environment steps (and on request)."""

    def __init__(self, run_dir: Path, every_steps: int):
        super().__init__()
        self.run_dir, self.every_steps = run_dir, every_steps
        self._last = 0

    def _on_step(self) -> bool:
        if self.num_timesteps - self._last >= self.every_steps:
            self._last = self.num_timesteps
            save_checkpoint(self.model, self.run_dir)
        return True


def save_checkpoint(model, run_dir: Path) -> Path:
    """Model (with optimiser state), normalisation statistics and (SAC) replay buffer, then a manifest
    naming them; the manifest is written last, so a checkpoint it names is complete."""
    folder = run_dir / "checkpoints"
    steps = int(model.num_timesteps)
    model_path = folder / f"model_{steps}.zip"
    save_atomic(model, model_path)
    entry = {"steps": steps, "model": model_path.name}
    venv = model.get_env()
    if isinstance(venv, VecNormalize):
        stats = folder / f"vecnormalize_{steps}.pkl"
        write_atomic(stats, lambda tmp: venv.save(str(tmp)))
        entry["vecnormalize"] = stats.name
    if hasattr(model, "replay_buffer") and model.replay_buffer is not None:
        buffer = folder / f"replay_buffer_{steps}.pkl"
        write_atomic(buffer, lambda tmp: model.save_replay_buffer(str(tmp)))
        entry["replay_buffer"] = buffer.name
    write_atomic(folder / "latest.json", lambda tmp: tmp.write_text(json.dumps(entry)))
    return model_path


def _raise_keyboard_interrupt(signum, frame):
    raise KeyboardInterrupt(f"signal {signum}")


def new_run_dir(config: ExperimentConfig) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    run_dir = Path(config.output_dir) / f"{config.name}-{stamp}"
    suffix = 1
    while run_dir.exists():
        suffix += 1
        run_dir = Path(config.output_dir) / f"{config.name}-{stamp}-{suffix}"
    run_dir.mkdir(parents=True)
    return run_dir


def train(config: ExperimentConfig, run_dir: Path | None = None, resume: bool = False,
          progress_bar: bool | None = None, log=print) -> Path:
    """Train (or resume) one run; returns its directory."""
    from agents.callbacks import EvaluationCallback

    torch.set_num_threads(1)
    if run_dir is None:
        run_dir = new_run_dir(config)
    write_atomic(run_dir / "config.yaml", lambda tmp: tmp.write_text(yaml.safe_dump(config.to_dict(), sort_keys=False)))
    venv = make_env(config)
    tensorboard_dir = run_dir / "tb"
    if resume:
        model = load_checkpoint(run_dir, config, venv)
        log(f"resuming {run_dir} at step {model.num_timesteps}")
    else:
        model = make_model(config, venv)
    model.set_logger(configure(str(tensorboard_dir / "agent"), ["tensorboard"]))
    evaluation = EvaluationCallback(config, run_dir, log=log)
    callbacks = CallbackList([CheckpointCallback(run_dir, config.checkpoint_every_steps), evaluation])
    remaining = config.total_timesteps - int(model.num_timesteps)
    if progress_bar is None:
        progress_bar = sys.stdout.isatty()
    # SIGINT too: a process started in the background by a non-interactive shell inherits SIGINT ignored, and
    # Python then never raises KeyboardInterrupt (Ctrl-C / kill -INT would not save the checkpoint)
    stops = (signal.SIGTERM, signal.SIGINT)
    previous = {s: signal.getsignal(s) for s in stops}
    for s in stops:
        signal.signal(s, _raise_keyboard_interrupt)
    start = time.perf_counter()
    start_steps = int(model.num_timesteps)
    try:
        if remaining > 0:
            with threadpool_limits(limits=1):  # small matrices: a second BLAS thread only contends (+45 % steps/s)
                model.learn(total_timesteps=remaining, callback=callbacks, reset_num_timesteps=not resume,
                            progress_bar=progress_bar)
    except KeyboardInterrupt:
        path = save_checkpoint(model, run_dir)
        log(f"interrupted at step {model.num_timesteps}: checkpoint {path}; continue with --resume {run_dir}")
        raise
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    elapsed = time.perf_counter() - start
    save_checkpoint(model, run_dir)
    save_atomic(model, run_dir / "final" / "model.zip")
    if isinstance(model.get_env(), VecNormalize):
        write_atomic(run_dir / "final" / "vecnormalize.pkl", lambda tmp: model.get_env().save(str(tmp)))
    steps = int(model.num_timesteps) - start_steps
    summary = {"steps": int(model.num_timesteps), "wall_time_s": elapsed,
               "env_steps_per_s": steps / elapsed if elapsed > 0 else float("nan"),
               "best_score": evaluation.best_score}
    write_atomic(run_dir / "summary.json", lambda tmp: tmp.write_text(json.dumps(summary, indent=2)))
    log(f"done: {summary['steps']} steps in {elapsed:.1f} s ({summary['env_steps_per_s']:.0f} env-steps/s); "
        f"best score {evaluation.best_score:.3f} (cost / clairvoyant); run {run_dir}")
    return run_dir


def load_checkpoint(run_dir: Path, config: ExperimentConfig, venv):
    manifest = run_dir / "checkpoints" / "latest.json"
    if not manifest.is_file():
        raise FileNotFoundError(f"{run_dir}: no checkpoint to resume from (missing {manifest})")
    try:
        entry = json.loads(manifest.read_text())
        folder = manifest.parent
        if "vecnormalize" in entry:
            venv = VecNormalize.load(str(folder / entry["vecnormalize"]), venv.venv if isinstance(venv, VecNormalize) else venv)
        model = ALGORITHMS[config.algo.name].load(str(folder / entry["model"]), env=venv, device="cpu")
        if "replay_buffer" in entry:
            model.load_replay_buffer(str(folder / entry["replay_buffer"]))
    except (OSError, ValueError, KeyError, EOFError, RuntimeError) as error:
        raise ValueError(f"{run_dir}: corrupt or unreadable checkpoint ({error})") from None
    return model


def resume(run_dir: "str | Path", progress_bar: bool | None = None, log=print) -> Path:
    run_dir = Path(run_dir)
    config_file = run_dir / "config.yaml"
    if not config_file.is_file():
        raise FileNotFoundError(f"{run_dir}: not a run directory (missing config.yaml)")
    config = parse(yaml.safe_load(config_file.read_text()), str(config_file))
    return train(config, run_dir=run_dir, resume=True, progress_bar=progress_bar, log=log)


def train_file(path: str, overrides: list[str] | None = None, progress_bar: bool | None = None, log=print) -> Path:
    return train(load(path, overrides), progress_bar=progress_bar, log=log)


def load_agent(path: "str | Path"):
    """A trained agent as a policy (predict/reset), from a run directory or a model .zip."""
    from agents.policy import AgentPolicy

    return AgentPolicy.load(path)


__all__ = ["train", "train_file", "resume", "save_checkpoint", "load_agent"]
