"""Imitation of the clairvoyant optimum by DAgger (Ross, Gordon & Bagnell, "A reduction of imitation learning
and structured prediction to no-regret online learning", AISTATS 2011), with DART's noise on the driven action
(Laskey et al., "DART: noise injection for robust imitation learning", CoRL 2017).

Iteration i drives every car of the training fleet for ``rollout_steps`` control steps. At each step and car
the driven action is the clairvoyant's with probability beta_i = beta_decay^i (i = 0: the teacher alone), else
the network's, plus white noise of ``action_noise`` (normalised torque); the clairvoyant's action at the state
reached is stored as the label of the observation. The network (the actor mean of a PPO policy, so that PPO
can fine-tune it afterwards: ``algo.finetune``) is then fitted to all the data gathered so far by least squares
on the normalised torque (Adam, ``epochs`` passes, minibatches of ``batch_size``).

The teacher (``Teacher``) is the clairvoyant's law of each car's episode (``aarb_env.optimal.oracle``): on the linear
fidelities the exact finite-horizon LQ law, as a law of the state everywhere (its feedback form; where it
would exceed the torque limit it is clipped, so the label is exact wherever the limit does not bind); on the
nonlinear fidelity the iterative LQR from the full linear twin's law, locally optimal and not a bound, and
about 3 s per episode to solve: the training log and the run's summary say so.

After every iteration the model is checkpointed with the aggregated data (``dagger/data.npz``, written before
the checkpoint's manifest), and the evaluation callback validates it as it does PPO's (the sample-efficiency
curve in ``validation.json`` counts env steps the same way). A resumed run continues at the iteration after its
newest complete checkpoint.
"""

from __future__ import annotations

import io
import math

import numpy as np
import torch

from aarb_env.optimal.oracle import Oracle
from agents.io import read_sealed, save_checkpoint, write_sealed

DATA = "dagger/data.npz"
"""The aggregated observations and labels of a DAgger run, in its run directory."""
NONLINEAR_TEACHER = ("the nonlinear fidelity's clairvoyant is an iterative LQR from the full linear twin's law: "
                     "locally optimal, not an exact floor, so the imitation's labels are not exact either")


class Teacher:
    """The clairvoyant's normalised torque (N, 1) for every car of a ``FleetVecEnv`` at its current state."""

    def __init__(self, fleet_venv):
        self.parts = [(Oracle(fleet), fleet, cars) for fleet, cars in fleet_venv.parts]
        self.laws: list = [None] * fleet_venv.num_envs

    @property
    def exact(self) -> bool:
        """True where every fleet is linear (the labels are the exact optimum's)."""
        return not any(oracle.nonlinear for oracle, _, _ in self.parts)

    def restart(self, cars) -> None:
        """The cars whose episode has just begun: their laws are solved again at the next ``actions``."""
        for car in np.atleast_1d(cars):
            self.laws[int(car)] = None

    def actions(self) -> np.ndarray:
        out = np.empty((len(self.laws), 1))
        for oracle, fleet, cars in self.parts:
            for i in range(fleet.num_cars):
                car = cars.start + i
                if self.laws[car] is None:
                    self.laws[car] = oracle.solve(i, constrained=False)  # nonlinear: the iLQR, flag unused
                torque = self.laws[car].torque(oracle.step_index(i), oracle.state(i))
                out[car, 0] = torque / fleet.max_torque[i]
        return np.clip(out, -1.0, 1.0)


def actor_mean(policy, obs: torch.Tensor) -> torch.Tensor:
    """The deterministic action of a PPO policy (its Gaussian's mean, before the env's clipping)."""
    features = policy.extract_features(obs, policy.pi_features_extractor)
    return policy.action_net(policy.mlp_extractor.forward_actor(features))


def actor_mean_parameters(policy) -> list:
    """The parameters the actor's mean depends on (the critic's head and the log-std excluded)."""
    modules = [policy.pi_features_extractor, policy.mlp_extractor.policy_net, policy.action_net]
    return [p for m in modules for p in m.parameters()]


def fit(policy, observations: np.ndarray, labels: np.ndarray, epochs: int, batch_size: int, learning_rate: float,
        rng: np.random.Generator) -> float:
    """Fit the actor mean to ``labels`` (N, 1) at ``observations`` by minibatch least squares; the last
    epoch's mean squared error (normalised torque^2)."""
    parameters = actor_mean_parameters(policy)
    optimiser = torch.optim.Adam(parameters, lr=learning_rate)
    x = torch.as_tensor(observations, dtype=torch.float32)
    y = torch.as_tensor(labels, dtype=torch.float32)
    loss_sum = 0.0
    policy.set_training_mode(True)
    for _ in range(epochs):
        order = torch.as_tensor(rng.permutation(len(x)))
        loss_sum = 0.0
        for start in range(0, len(x), batch_size):
            batch = order[start:start + batch_size]
            loss = torch.mean((actor_mean(policy, x[batch]) - y[batch]) ** 2)
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            loss_sum += loss.item() * len(batch)
    policy.set_training_mode(False)
    return loss_sum / max(len(x), 1)


def load_data(run_dir) -> tuple[np.ndarray, np.ndarray]:
    """The aggregated (observations, labels) of a run (empty when it has none yet); ValueError naming the file when
    it is truncated or edited (its checksum, ``agents.io.write_sealed``)."""
    path = run_dir / DATA
    if not path.is_file():
        return np.zeros((0, 0), np.float32), np.zeros((0, 1), np.float32)
    data = read_sealed(path)
    try:
        if data is None:
            raise ValueError("it does not match its checksum")
        with np.load(io.BytesIO(data)) as arrays:
            return arrays["observations"], arrays["labels"]
    except (OSError, ValueError, KeyError) as error:
        raise ValueError(f"{path}: corrupt DAgger data ({error}); "
                         "delete it and the checkpoints to start again") from None


def save_data(run_dir, observations: np.ndarray, labels: np.ndarray) -> None:
    buffer = io.BytesIO()
    np.savez(buffer, observations=observations, labels=labels)
    write_sealed(run_dir / DATA, buffer.getvalue())


def learn(model, config, run_dir, evaluation, log=print) -> bool:
    """DAgger on ``model``'s env until ``config.total_timesteps`` env steps (see the module docstring);
    ``evaluation``: the run's ``EvaluationCallback`` (validates and selects after each iteration). False when
    the evaluation stopped the training (early stopping, a sweep's pruner)."""
    venv = model.get_env()
    teacher = Teacher(venv.unwrapped)  # the FleetVecEnv under SB3's wrappers
    if not teacher.exact:
        log(f"warning: {NONLINEAR_TEACHER}")
    p = config.algo.params
    per_iteration = config.num_envs * p["rollout_steps"]
    iterations = math.ceil(config.total_timesteps / per_iteration)
    observations, labels = load_data(run_dir)
    start = int(model.num_timesteps) // per_iteration
    evaluation.init_callback(model)
    evaluation.on_training_start(locals(), globals())
    for iteration in range(start, iterations):
        rng = np.random.default_rng([config.seed, iteration])
        beta = p["beta_decay"] ** iteration
        new_obs, new_labels = rollout(model, venv, teacher, p["rollout_steps"], beta, p["action_noise"], rng)
        observations = new_obs if observations.size == 0 else np.concatenate([observations, new_obs])
        labels = new_labels if labels.size == 0 else np.concatenate([labels, new_labels])
        loss = fit(model.policy, observations, labels, p["epochs"], p["batch_size"], p["learning_rate"], rng)
        model.num_timesteps += per_iteration
        for key, value in (("dagger/loss", loss), ("dagger/beta", beta), ("dagger/samples", len(labels)),
                           ("dagger/iteration", iteration + 1)):
            model.logger.record(key, value)
        log(f"dagger iteration {iteration + 1}/{iterations}: beta {beta:.3g}, {len(labels)} samples, "
            f"mean squared error {loss:.3g} (normalised torque^2)")
        save_data(run_dir, observations, labels)
        save_checkpoint(model, run_dir)
        go_on = evaluation.on_step()
        model.logger.dump(model.num_timesteps)
        if not go_on:
            return False
    evaluation.on_training_end()
    return True


def rollout(model, venv, teacher: Teacher, steps: int, beta: float, noise: float, rng: np.random.Generator):
    """``steps`` control steps of every car, each driven by the teacher (probability ``beta``) or the network,
    with the noise; (observations, the teacher's labels), float32."""
    obs = venv.reset()
    teacher.restart(range(venv.num_envs))
    seen, taught = [], []
    for _ in range(steps):
        label = teacher.actions()
        mine, _ = model.predict(obs, deterministic=True)
        chosen = np.where(rng.random((venv.num_envs, 1)) < beta, label, mine)
        action = np.clip(chosen + noise * rng.standard_normal(chosen.shape), -1.0, 1.0)
        seen.append(obs.copy())
        taught.append(label)
        obs, _, done, _ = venv.step(action.astype(np.float32))
        teacher.restart(np.flatnonzero(done))
    return np.concatenate(seen).astype(np.float32), np.concatenate(taught).astype(np.float32)
