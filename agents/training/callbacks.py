"""Training callbacks: checkpoints, checkpoint selection on the validation split, and TensorBoard dashboards.

``ManifestCheckpointCallback``: a checkpoint (model, replay buffer and VecNormalize statistics under SB3's file names)
where a collection of experience begins, written through ``agents.io``: each file atomically, the manifest last, so
that a run killed mid-write resumes from the previous complete checkpoint, and a resumed run loses no update.

``EvaluationCallback``, every ``eval.every_steps`` env steps (and at the start and the end):

- **Validation** (what selects): the agent on the frozen validation split (``eval.validation_episodes`` episodes
  of ``mixed``, ``agents.protocol.splits``) on the training env; ``validation/iqm`` = the IQM of the per-episode
  normalised score (0 passive, 1 the clairvoyant floor; ``agents.protocol.validation``). The best IQM's model goes to
  ``best/`` with ``best/selection.json`` (the split's hash, the step, the IQM); every evaluation's scores go to
  ``validation.json`` (the sample-efficiency curve). With ``eval.patience`` > 0 the training stops after that many
  evaluations without a better IQM. The split never holds a test episode.
- **Monitoring** (never selects): the thesis's scenarios ``eval.scenarios`` (the training env's driver, setup,
  fidelity and gamma, rewards unnormalised): the return, each reward term (``rewards/<scenario>/<term>``) and the
  KPIs (``eval/<scenario>/<kpi>``: peak roll [deg], RMS yaw-rate error [deg/s], peak lateral deviation [m], RMS
  steering-wheel torque [N m], roll-torque energy, ``cost`` and ``penalised_cost``), and ``eval/monitor_ratio`` =
  the mean over those scenarios of the penalised cost / the clairvoyant's. They are test scenarios: watching
  them is allowed, choosing by them is not.

The baselines' values on the same episodes are written once as their own TensorBoard runs
(``tb/reference_<name>``) under the same tags, at the first and the last step, so TensorBoard overlays
them on the learning curve as flat lines. A custom-scalars layout groups the charts; a figure per evaluation
shows the agent's time series next to LQI's; the hyperparameters go in as HParams.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import Figure as LoggedFigure
from stable_baselines3.common.logger import HParam, TensorBoardOutputFormat
from stable_baselines3.common.vec_env import VecNormalize
from torch.utils.tensorboard import SummaryWriter

from aarb_env.envs.metrics import run_episode
from aarb_env.plotting import new_figure
from agents.config.experiment import ExperimentConfig
from agents.controllers import baselines
from agents.envspec import overrides, scenario_env
from agents.io import (
    HISTORY,
    SELECTION,
    read_selection,
    save_checkpoint,
    save_model,
    write_atomic,
    write_atomic_text,
)
from agents.protocol.splits import Split, write_manifests
from agents.protocol.validation import ValidationSet
from agents.training.policy import AgentPolicy
from agents.training.residual import on_base

KPI_TAGS = ("peak_roll_deg", "rms_yaw_rate_error_degps", "peak_lateral_deviation_m", "rms_steering_wheel_torque_nm",
            "roll_torque_energy_kn2m2s", "cost", "penalised_cost", "return")
EVAL_SEED = 10_000


class ManifestCheckpointCallback(BaseCallback):
    """A checkpoint (``agents.io.save_checkpoint``: atomic files, manifest last) once every ``every_steps`` env steps,
    taken where a collection of experience begins: after the update that used the previous one. A run resumed from it
    loses no update (SB3's ``CheckpointCallback`` saves inside a collection, before its update: a run killed after
    its last checkpoint and resumed skipped the final update)."""

    def __init__(self, run_dir: Path, every_steps: int):
        super().__init__()
        self.run_dir, self.every = Path(run_dir), max(int(every_steps), 1)
        self.next_steps = self.every

    def _on_training_start(self) -> None:
        self.next_steps = (self.model.num_timesteps // self.every + 1) * self.every

    def _on_rollout_start(self) -> None:
        if self.model.num_timesteps >= self.next_steps:
            save_checkpoint(self.model, self.run_dir)
            self.next_steps = (self.model.num_timesteps // self.every + 1) * self.every

    def _on_step(self) -> bool:
        return True


def actor_parameters(model) -> list:
    """The parameters of the policy's actor: PPO's actor network, action head and log-std (its features extractor,
    shared with the critic, excluded), SAC's actor."""
    policy = model.policy
    if hasattr(policy, "actor"):
        return list(policy.actor.parameters())
    return [*policy.mlp_extractor.policy_net.parameters(), *policy.action_net.parameters(), policy.log_std]


class CriticWarmup(BaseCallback):
    """The actor frozen (no gradient, so the optimiser leaves it) until ``steps`` env steps, while the critic learns
    the values of the policy training starts from: a residual's base controller, DAgger's imitation. Without it the
    first policy updates follow an untrained critic's advantages and walk away from a good start (Johannink et al.,
    ICRA 2019, train the critic first for that reason)."""

    def __init__(self, steps: int):
        super().__init__()
        self.steps = int(steps)

    def _freeze(self, frozen: bool) -> None:
        for parameter in actor_parameters(self.model):
            parameter.requires_grad_(not frozen)

    def _on_training_start(self) -> None:
        self._freeze(self.model.num_timesteps < self.steps)

    def _on_rollout_end(self) -> None:
        if self.model.num_timesteps >= self.steps:
            self._freeze(False)

    def _on_step(self) -> bool:
        return True


class EvaluationCallback(BaseCallback):
    """Every ``eval.every_steps`` env steps (and at the start and the end): the agent on the validation split (the
    best IQM's model and statistics saved to ``best/``) and on each monitoring scenario, logged with the
    baselines' reference lines (see the module docstring)."""

    def __init__(self, config: ExperimentConfig, run_dir: Path, log=print, reference_cache: Path | None = None,
                 on_evaluation=None):
        super().__init__()
        self.on_evaluation = on_evaluation
        """``on_evaluation(step, validation_iqm) -> bool``: False stops the training (a sweep's pruner)."""
        self.config, self.run_dir, self.log_line = config, Path(run_dir), log
        self.every = config.eval.every_steps
        self.split = Split("validation", config.eval.validation_episodes, config.eval.validation_seed)
        self.reference_cache = reference_cache if reference_cache is not None else self.run_dir / "references"
        self.validation: ValidationSet | None = None
        self.best_score = -float("inf")
        self.history: list[dict] = []
        self.stale = 0
        """Evaluations since the last better validation IQM (early stopping)."""
        self.validation_references: dict[str, float] = {}
        """The baselines' validation IQMs (written into validation.json)."""
        self._last_eval = None
        self.envs = {s: scenario_env(config.env, s) for s in config.eval.scenarios}
        self.references: dict[str, dict[str, list[dict]]] = {}
        self._lqi_series = None

    # --- setup ------------------------------------------------------------------------------------------

    def _writer(self) -> SummaryWriter:
        for fmt in self.logger.output_formats:
            if isinstance(fmt, TensorBoardOutputFormat):
                return fmt.writer
        raise RuntimeError("the model's logger has no TensorBoard output")

    def _on_training_start(self) -> None:
        self._last_eval = self.num_timesteps - self.every if self.num_timesteps == 0 else self.num_timesteps
        start = time.perf_counter()
        self.validation = ValidationSet.build(self.config.env, self.split, self.reference_cache)
        self.log_line(f"validation split: {self.split.count} episodes of mixed (sha256 {self.split.sha256[:12]}), "
                      f"{int(self.validation.valid.sum())} scored; references in {time.perf_counter() - start:.1f} s")
        write_manifests(self.run_dir, {"validation": self.split.manifest()})
        self._restore()
        # the floor first: scores divide by it
        names = list(dict.fromkeys(["clairvoyant"] + list(self.config.eval.baselines)))
        for name in names:
            results = {}
            try:
                for scenario, env in self.envs.items():
                    policy = baselines.make(name, env)
                    results[scenario] = [run_episode(env, policy, EVAL_SEED + i)
                                         for i in range(self.config.eval.episodes)]
            except (ValueError, KeyError) as error:
                self.log_line(f"reference {name!r} skipped: {error}")
                continue
            self.references[name] = results
            validation_iqm = self._validation_iqm(name)
            writer = SummaryWriter(str(self.run_dir / "tb" / f"reference_{name}"))
            for step in (0, self.config.total_timesteps):
                for scenario, episodes in results.items():
                    for tag in KPI_TAGS:
                        writer.add_scalar(f"eval/{scenario}/{tag}", float(np.mean([e[tag] for e in episodes])), step)
                writer.add_scalar("eval/monitor_ratio", self._score(results), step)
                if validation_iqm is not None:
                    writer.add_scalar("validation/iqm", validation_iqm, step)
            writer.close()
        env = (self.envs.get(self.config.eval.figure_scenario)
               or scenario_env(self.config.env, self.config.eval.figure_scenario))
        try:
            self._lqi_series = run_episode(env, baselines.make("lqi", env), EVAL_SEED, series=True)[1]
        except ValueError:
            self._lqi_series = None
        writer = self._writer()
        writer.add_custom_scalars({
            "KPIs": {tag: ["Multiline", [rf"eval/.*/{tag}"]] for tag in KPI_TAGS},
            "Validation": {"IQM of the normalised score (selects)": ["Multiline", [r"validation/iqm"]],
                           "monitor: penalised cost / clairvoyant": ["Multiline", [r"eval/monitor_ratio"]]},
            "Reward terms": {s: ["Multiline", [rf"rewards/{s}/.*"]] for s in self.config.eval.scenarios},
            "Losses": {"train": ["Multiline", [r"train/.*"]], "rollout": ["Multiline", [r"rollout/.*"]]},
        })
        hparams = {"algo": self.config.algo.name, "env": self.config.env_id, "num_envs": self.config.num_envs,
                   "net_arch": str(self.config.policy.net_arch), "seed": self.config.seed,
                   **{f"algo.{k}": v for k, v in self.config.algo.params.items()},
                   **{f"env.{k}": str(v) for k, v in overrides(self.config.env_id, self.config.env).items()}}
        self.logger.record("hparams", HParam(hparams, {"validation/iqm": 0.0}),
                           exclude=("stdout", "log", "json", "csv"))

    def _validation_iqm(self, name: str) -> float | None:
        """A baseline's validation IQM (its reference line), None where it cannot drive this env."""
        if name == "clairvoyant":
            return 1.0
        try:
            value = self.validation.score(lambda venv: baselines.make(name, venv))[0]
        except (ValueError, KeyError):
            return None
        self.validation_references[name] = value
        return value

    def _restore(self) -> None:
        """On a resumed run: the history and best IQM of the same split; a best model chosen on another split
        (or on none) is not kept."""
        try:
            saved = json.loads((self.run_dir / HISTORY).read_text())
        except (OSError, ValueError):
            saved = None
        if saved and saved.get("split_sha256") == self.split.sha256:
            self.history = [e for e in saved.get("evaluations", []) if e["step"] <= self.num_timesteps]
        selection = read_selection(self.run_dir)
        if selection is not None and selection.get("split_sha256") == self.split.sha256:
            self.best_score = float(selection["validation_iqm"])
        elif (self.run_dir / "best").exists():
            self.log_line(f"{self.run_dir / 'best'}: chosen on another split (or none): "
                          "replaced at the next evaluation")
            (self.run_dir / "best" / SELECTION).unlink(missing_ok=True)

    def _score(self, results: dict[str, list[dict]]) -> float:
        floor = self.references.get("clairvoyant")
        ratios = []
        for scenario, episodes in results.items():
            mine = np.mean([e["penalised_cost"] for e in episodes])
            best = np.mean([e["penalised_cost"] for e in floor[scenario]]) if floor else 1.0
            ratios.append(mine / max(best, 1e-12))
        return float(np.mean(ratios))

    # --- evaluation -------------------------------------------------------------------------------------

    def agent(self) -> AgentPolicy:
        venv = self.model.get_env()
        return AgentPolicy(self.model, venv if isinstance(venv, VecNormalize) else None)

    def driving(self, agent, env):
        """The agent as it drives ``env`` (on its residual base, designed for ``env``, if it has one)."""
        return on_base(agent, env, self.config.policy.residual)

    def _on_step(self) -> bool:
        if self.num_timesteps - self._last_eval >= self.every:
            self._last_eval = self.num_timesteps
            score = self.evaluate()
            if self.on_evaluation is not None and not self.on_evaluation(int(self.num_timesteps), score):
                self.log_line(f"stopped at step {self.num_timesteps}: pruned (validation IQM {score:.3f})")
                return False
            patience = self.config.eval.patience
            if patience and self.stale >= patience:
                self.log_line(f"early stop at step {self.num_timesteps}: no better validation IQM in {patience} "
                              f"evaluations (best {self.best_score:.3f})")
                return False
        return True

    def _on_training_end(self) -> None:
        if self._last_eval != self.num_timesteps:
            score = self.evaluate()
            if self.on_evaluation is not None:
                self.on_evaluation(int(self.num_timesteps), score)

    def evaluate(self) -> float:
        start = time.perf_counter()
        agent = self.agent()
        results = {}
        for scenario, env in self.envs.items():
            episodes = [run_episode(env, self.driving(agent, env), EVAL_SEED + i)
                        for i in range(self.config.eval.episodes)]
            results[scenario] = episodes
            for tag in KPI_TAGS:
                self.logger.record(f"eval/{scenario}/{tag}", float(np.mean([e[tag] for e in episodes])))
            for key in episodes[0]:
                if key.startswith("reward_"):
                    self.logger.record(f"rewards/{scenario}/{key[len('reward_'):]}",
                                       float(np.mean([e[key] for e in episodes])))
        monitor = self._score(results)
        self.logger.record("eval/monitor_ratio", monitor)
        score, scores, _ = self.validation.score(lambda venv: self.driving(agent, venv))
        self.logger.record("validation/iqm", score)
        self.logger.record("eval/seconds", time.perf_counter() - start)
        figure = self._figure(agent)
        if figure is not None:
            self.logger.record("eval/time_series", LoggedFigure(figure, close=True),
                               exclude=("stdout", "log", "json", "csv"))
        self.history = [e for e in self.history if e["step"] != self.num_timesteps]
        self.history.append({"step": int(self.num_timesteps), "iqm": score,
                             "scores": [None if not np.isfinite(v) else float(v) for v in scores]})
        write_atomic_text(self.run_dir / HISTORY, json.dumps(
            {"split_sha256": self.split.sha256, "baselines": self.validation_references,
             "evaluations": self.history}, indent=1))
        if score > self.best_score:
            self.best_score, self.stale = score, 0
            self._save_best(score)
        else:
            self.stale += 1
        self.logger.dump(self.num_timesteps)
        self.log_line(f"step {self.num_timesteps}: validation IQM {score:.3f} (best {self.best_score:.3f}; 0 passive, "
                      f"1 floor); monitor: penalised cost / clairvoyant {monitor:.3g}")
        return score

    def _save_best(self, score: float) -> None:
        (self.run_dir / "best" / SELECTION).unlink(missing_ok=True)  # a model without its selection is never trusted
        save_model(self.model, self.run_dir / "best" / "model.zip")
        venv = self.model.get_env()
        if isinstance(venv, VecNormalize):
            write_atomic(self.run_dir / "best" / "vecnormalize.pkl", lambda tmp: venv.save(str(tmp)))
        write_atomic_text(self.run_dir / "best" / SELECTION, json.dumps(
            {"split_sha256": self.split.sha256, "split_episodes": self.split.count, "step": int(self.num_timesteps),
             "validation_iqm": score}, indent=1))

    def _figure(self, agent):
        scenario = self.config.eval.figure_scenario
        env = self.envs.get(scenario) or scenario_env(self.config.env, scenario)
        _, mine = run_episode(env, self.driving(agent, env), EVAL_SEED, series=True)
        figure = new_figure(9, 8)
        rows = (("roll", np.degrees, "roll [deg]"), ("yaw_rate", np.degrees, "yaw rate [deg/s]"),
                ("lateral_deviation", None, "lateral deviation [m]"),
                ("steering_wheel_torque", None, "steering-wheel torque [N m]"),
                ("roll_torque", None, "roll torque [N m]"))
        axes = figure.subplots(len(rows), 1, sharex=True)
        for ax, (name, convert, label) in zip(axes, rows):
            f = convert or (lambda v: v)
            ax.plot(mine["time"], f(mine[name]), label="agent")
            if self._lqi_series is not None:
                ax.plot(self._lqi_series["time"], f(self._lqi_series[name]), "--", label="LQI")
            ax.set_ylabel(label, fontsize=8)
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=8)
        axes[0].set_title(f"{scenario}: agent at step {self.num_timesteps} vs LQI", fontsize=9)
        axes[-1].set_xlabel("time [s]")
        figure.tight_layout()
        return figure
