"""Train an algorithm of ``agents.algorithms`` (PPO, SAC: stable-baselines3, torch on the CPU; DAgger:
``agents.training.imitation``, optionally fine-tuned by PPO) from an experiment config;
with ``policy.residual`` the agent learns a residual on a classical
controller (``agents.training.residual``).

A run directory ``<output_dir>/<name>-<timestamp>/`` (``agents.io.new_run_dir``) holds the resolved config
(``config.yaml``, fully expanded: no ``base:``), TensorBoard logs (``tb/``), periodic checkpoints
(``checkpoints/``: model, optimiser state, normalisation statistics, SAC's replay buffer, and the manifest
``latest.json`` naming the newest complete one), the best model by evaluation (``best/``) and the final
model (``final/``). Every file is written atomically (``agents.io``). Ctrl-C or SIGTERM saves a last
checkpoint before exiting; ``resume(run_dir)`` continues from the newest complete one (after a ``kill -9``
too) with the step counter, optimiser state, replay buffer and normalisation intact.
"""

from __future__ import annotations

import json
import shutil
import signal
import sys
import time
from pathlib import Path

import torch
import yaml
from stable_baselines3.common.callbacks import CallbackList
from stable_baselines3.common.logger import configure
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize
from threadpoolctl import threadpool_limits

from agents.algorithms import ALGORITHMS
from agents.config.experiment import ExperimentConfig, load, parse
from agents.config.files import read_yaml
from agents.io import (
    CHECKPOINTS,
    HISTORY,
    CorruptCheckpoint,
    discard_partial_writes,
    exclusive,
    new_run_dir,
    read_checkpoint,
    save_checkpoint,
    save_model,
    write_atomic,
    write_atomic_text,
)
from agents.training import imitation
from agents.training.callbacks import CriticWarmup, EvaluationCallback, ManifestCheckpointCallback
from agents.training.features import features_extractor, odd_policy
from agents.training.residual import ResidualVecEnv, zero_action_head
from agents.training.vec_env import FleetVecEnv

ACTIVATION = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU, "elu": torch.nn.ELU}


def make_env(config: ExperimentConfig):
    """The training VecEnv: the config's env on ``num_envs`` cars, monitored, normalised if asked (with the
    experiment's one gamma)."""
    venv = FleetVecEnv(config.env, config.num_envs, seed=config.seed, fidelity_mix=config.fidelity_mix,
                       termination_cap=config.termination_cap)
    if config.policy.residual is not None:
        venv = ResidualVecEnv(venv, config.policy.residual)
    venv = VecMonitor(venv)
    if config.vec_normalize_observation or config.vec_normalize_reward:
        venv = VecNormalize(venv, norm_obs=config.vec_normalize_observation, norm_reward=config.vec_normalize_reward,
                            gamma=config.env.gamma, clip_obs=1e6)
    return venv


def make_model(config: ExperimentConfig, venv):
    spec = ALGORITHMS[config.algo.name]
    net_arch = list(config.policy.net_arch)
    if config.policy.actor_net_arch is not None:  # SB3's separate actor and critic layers (SAC's critic: "qf")
        net_arch = {"pi": list(config.policy.actor_net_arch), "qf" if config.algo.name == "sac" else "vf": net_arch}
    policy_kwargs = {"net_arch": net_arch, "activation_fn": ACTIVATION[config.policy.activation],
                     "log_std_init": config.policy.log_std_init, **config.algo.policy_params}
    extractor = features_extractor(config.env, config.policy.observation, config.policy.preview_encoder)
    if extractor is not None:
        policy_kwargs.update(features_extractor_class=extractor[0], features_extractor_kwargs=extractor[1])
    cls = spec.model_class()
    policy = ("MlpLstmPolicy" if spec.recurrent else "MlpPolicy") if config.policy.actor_bias else odd_policy(cls)
    model = cls(policy, venv, seed=config.seed, device="cpu", verbose=0, policy_kwargs=policy_kwargs,
                **config.algo.model_params)
    if config.policy.residual is not None:
        zero_action_head(model)
    return model


def _raise_keyboard_interrupt(signum, frame):
    raise KeyboardInterrupt(f"signal {signum}")


def train(config: ExperimentConfig, run_dir: Path | None = None, resume: bool = False,
          progress_bar: bool | None = None, log=print, reference_cache: Path | None = None,
          on_evaluation=None) -> Path:
    """Train (or resume) one run; returns its directory. ``reference_cache``: where the validation split's
    reference costs are kept (default: the run's ``references/``; a benchmark shares one for all its runs).
    ``on_evaluation(step, validation_iqm) -> bool``: called after each validation; False stops the training
    (a sweep's pruner)."""
    torch.set_num_threads(1)
    run_dir = Path(new_run_dir(config.output_dir, config.name) if run_dir is None else run_dir)
    with exclusive(run_dir, f"training {config.name}"):
        return _train(config, run_dir, resume, progress_bar, log, reference_cache, on_evaluation)


def _train(config: ExperimentConfig, run_dir: Path, resume: bool, progress_bar: bool | None, log,
           reference_cache: Path | None, on_evaluation) -> Path:
    write_atomic_text(run_dir / "config.yaml", yaml.safe_dump(config.to_dict(), sort_keys=False))
    venv = make_env(config)
    tensorboard_dir = run_dir / "tb"
    if resume:
        try:
            model = load_checkpoint(run_dir, config, venv)
            log(f"resuming {run_dir} at step {model.num_timesteps}")
        except CorruptCheckpoint as error:  # never trusted: the run starts again
            log(f"{error}; training {run_dir} again from step 0")
            start_afresh(run_dir)
            resume, model = False, make_model(config, venv)
    else:
        model = make_model(config, venv)
    model.set_logger(configure(str(tensorboard_dir / "agent"), ["tensorboard"]))
    evaluation = EvaluationCallback(config, run_dir, log=log, reference_cache=reference_cache,
                                    on_evaluation=on_evaluation)
    checkpoints = ManifestCheckpointCallback(run_dir, config.checkpoint_every_steps)
    callbacks = CallbackList([checkpoints, evaluation] + ([CriticWarmup(config.critic_warmup_steps)]
                                                          if config.critic_warmup_steps else []))
    budget = config.total_timesteps + config.algo.finetune_steps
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
        with threadpool_limits(limits=1):  # small matrices: a second BLAS thread only contends (+45 % steps/s)
            go_on = True
            if ALGORITHMS[config.algo.name].imitation and model.num_timesteps < config.total_timesteps:
                go_on = imitation.learn(model, config, run_dir, evaluation, log=log)
                resume = True  # PPO's fine-tuning goes on from DAgger's step count
            remaining = budget - int(model.num_timesteps) if go_on else 0
            if remaining > 0:
                model.learn(total_timesteps=remaining, callback=callbacks, reset_num_timesteps=not resume,
                            progress_bar=progress_bar)
    except KeyboardInterrupt:
        checkpoint = save_checkpoint(model, run_dir)
        log(f"interrupted at step {model.num_timesteps}: checkpoint {checkpoint.model}; "
            f"continue with --resume {run_dir}")
        raise
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    elapsed = time.perf_counter() - start
    if _checkpoint_steps(run_dir) != model.num_timesteps:  # a run resumed at its end has it already
        save_checkpoint(model, run_dir)
    save_model(model, run_dir / "final" / "model.zip")
    normalizer = model.get_vec_normalize_env()
    if normalizer is not None:
        write_atomic(run_dir / "final" / "vecnormalize.pkl", lambda tmp: normalizer.save(str(tmp)))
    steps = int(model.num_timesteps) - start_steps
    summary = {"steps": int(model.num_timesteps), "wall_time_s": elapsed,
               "env_steps_per_s": steps / elapsed if elapsed > 0 else float("nan"),
               "best_validation_iqm": evaluation.best_score, "validation_sha256": evaluation.split.sha256,
               "stopped_early": int(model.num_timesteps) < budget}
    if ALGORITHMS[config.algo.name].imitation and "nonlinear" in {config.env.fidelity, *(config.fidelity_mix or {})}:
        summary["teacher"] = imitation.NONLINEAR_TEACHER
    write_atomic_text(run_dir / "summary.json", json.dumps(summary, indent=2))
    log(f"done: {summary['steps']} steps in {elapsed:.1f} s ({summary['env_steps_per_s']:.0f} env-steps/s); "
        f"best validation IQM {evaluation.best_score:.3f} (normalised score: 0 passive, 1 floor); run {run_dir}")
    return run_dir


def _checkpoint_steps(run_dir: Path) -> int | None:
    """The step of the run's newest complete checkpoint (None without one)."""
    try:
        return read_checkpoint(run_dir).steps
    except (FileNotFoundError, ValueError):
        return None


def start_afresh(run_dir: Path) -> None:
    """Delete what a run saved of its progress (checkpoints, best model, validation history), its config kept."""
    for folder in (CHECKPOINTS, "best", "final"):
        shutil.rmtree(run_dir / folder, ignore_errors=True)
    for name in (HISTORY, imitation.DATA):
        (run_dir / name).unlink(missing_ok=True)


def load_checkpoint(run_dir: Path, config: ExperimentConfig, venv):
    """The model of the newest complete checkpoint, on ``venv`` (with its normalisation statistics and replay
    buffer); the temporary files of a write that was killed are deleted first."""
    discard_partial_writes(Path(run_dir) / CHECKPOINTS)
    try:
        checkpoint = read_checkpoint(run_dir)
    except FileNotFoundError:
        raise FileNotFoundError(f"{run_dir}: no checkpoint to resume from "
                                f"(missing {Path(run_dir) / CHECKPOINTS / 'latest.json'})") from None
    try:
        if checkpoint.vecnormalize is not None:
            venv = VecNormalize.load(str(checkpoint.vecnormalize),
                                     venv.venv if isinstance(venv, VecNormalize) else venv)
        model = ALGORITHMS[config.algo.name].model_class().load(str(checkpoint.model), env=venv, device="cpu")
        if checkpoint.replay_buffer is not None:
            model.load_replay_buffer(str(checkpoint.replay_buffer))
    except (OSError, ValueError, KeyError, EOFError, RuntimeError) as error:
        raise ValueError(f"{run_dir}: corrupt or unreadable checkpoint ({error})") from None
    return model


def resume(run_dir: str | Path, progress_bar: bool | None = None, log=print) -> Path:
    """Continue the run in ``run_dir`` (its config.yaml, its newest complete checkpoint)."""
    run_dir = Path(run_dir)
    config_file = run_dir / "config.yaml"
    if not config_file.is_file():
        raise FileNotFoundError(f"{run_dir}: not a run directory (missing config.yaml)")
    config = parse(read_yaml(config_file), str(config_file))
    return train(config, run_dir=run_dir, resume=True, progress_bar=progress_bar, log=log)


def train_in(config: ExperimentConfig, run_dir: str | Path, reference_cache: str | Path,
             on_evaluation=None, afresh: bool = False) -> Path:
    """Train ``config`` in ``run_dir`` (resumed when it holds a checkpoint; with ``afresh`` from step 0, whatever
    an earlier attempt left), its log lines appended to ``run_dir/train.log``: a benchmark's or a sweep's
    training, with no output of its own."""
    run_dir = Path(run_dir)
    with exclusive(run_dir, f"training {config.name}"), open(run_dir / "train.log", "a") as log_file:
        def log(line: str) -> None:
            log_file.write(line + "\n")
            log_file.flush()

        resume = (run_dir / CHECKPOINTS / "latest.json").is_file()
        if afresh and (resume or (run_dir / "tb").exists()):
            log(f"an earlier attempt of {run_dir.name} was lost: training again from step 0")
            start_afresh(run_dir)
            shutil.rmtree(run_dir / "tb", ignore_errors=True)
            resume = False
        return train(config, run_dir=run_dir, resume=resume, progress_bar=False, log=log,
                     reference_cache=Path(reference_cache), on_evaluation=on_evaluation)


def train_file(path: str, overrides: list[str] | None = None, progress_bar: bool | None = None, log=print) -> Path:
    return train(load(path, overrides), progress_bar=progress_bar, log=log)


__all__ = ["train", "train_in", "train_file", "resume", "make_env", "make_model", "load_checkpoint"]
