"""Domain randomisation in the batched core: every car of a vector env draws its own vehicle and driver."""

import gymnasium as gym
import numpy as np
import pytest

from aarb_env.envs.vector import AARBVectorEnv
from aarb_env.episode import randomization
from aarb_env.episode.config import make_config
from aarb_env.episode.episodes import driver_for, vehicle_for
from aarb_env.physics.car_model import car_model
from baselines import make

WIDE = {"mass_scale": [0.8, 1.2], "inertia_scale": [0.8, 1.2], "cog_height_scale": [0.9, 1.1],
        "speed_kmh": [70, 130], "bump_steer_scale": [0.7, 1.3], "bump_camber_scale": [0.7, 1.3],
        "cornering_stiffness_scale": [0.8, 1.2], "steering_friction_nm": [1.0, 3.0],
        "max_roll_torque_nm": [1600, 2400], "actuator_bandwidth_hz": [5, 20], "driver_delay_s": [0.1, 0.5]}
"""Every key drawn (the actuator's bandwidth acts on ``nonlinear`` only)."""


def _run(env, steps, seed, actions):
    """Observations and rewards of ``steps`` steps of a vector env from reset(seed), autoresets included."""
    obs, _ = env.reset(seed=seed)
    rows = [obs.astype(np.float64)]
    for t in range(steps):
        obs, reward, terminated, truncated, _ = env.step(actions[t])
        rows.append(np.concatenate([obs, reward[:, None], terminated[:, None], truncated[:, None]], axis=1))
    return rows


@pytest.mark.parametrize("driver", ["in_loop", "hands_off"])
def test_each_car_of_a_randomised_vector_env_is_the_scalar_env_of_its_seed(driver):
    """Bit for bit on the compiled core, across an autoreset (the mixed episodes' vehicles differ)."""
    n, steps = 3, 1200
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, n, 1)).astype(np.float32)
    options = dict(scenario="mixed", driver=driver, randomize=WIDE, info_signals=False)
    vec = AARBVectorEnv(num_envs=n, **options)
    rows = _run(vec, steps, 40, actions)
    speeds = {vec.fleet.vehicle(i).speed_mps for i in range(n)}
    assert len(speeds) == n
    assert sum(row[:, -2:].sum() for row in rows[1:]) >= 1  # an episode ended: the next one has a new vehicle
    for i in range(n):
        one = AARBVectorEnv(num_envs=1, **options)
        alone = _run(one, steps, [40 + i], actions[:, i:i + 1])
        for row, single in zip(rows, alone):
            np.testing.assert_array_equal(row[i], single[0])


@pytest.mark.parametrize("fidelity, scenario", [("design", "mixed"), ("design", "corner"),
                                                pytest.param("nonlinear", "mixed", marks=pytest.mark.slow)])
def test_the_randomised_core_equals_its_numpy_reference(fidelity, scenario):
    """Per-car vehicles and drivers on both backends; the corner puts the path layer's curvature ahead in."""
    n, steps = 4, 300 if fidelity == "design" else 120
    actions = np.random.default_rng(1).uniform(-1, 1, (steps, n, 1)).astype(np.float32)
    options = dict(scenario=scenario, fidelity=fidelity, randomize=WIDE, info_signals=False, preview_s=0.5)
    compiled = _run(AARBVectorEnv(num_envs=n, backend="numba", **options), steps, 3, actions)
    reference = _run(AARBVectorEnv(num_envs=n, backend="numpy", **options), steps, 3, actions)
    for a, b in zip(compiled, reference):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)


def test_a_randomised_car_drives_its_own_model_and_the_same_roads():
    """The car's matrices are its drawn vehicle's; its scenarios are those of the unrandomised env with the
    same seed (the vehicle is drawn from a generator of its own), so randomised and nominal runs pair up."""
    vec = AARBVectorEnv(num_envs=2, scenario="mixed", randomize={"mass_scale": [0.6, 0.7], "speed_kmh": [60, 70]})
    nominal = AARBVectorEnv(num_envs=2, scenario="mixed")
    vec.reset(seed=9)
    nominal.reset(seed=9)
    for car in range(2):
        params = vec.fleet.vehicle(car)
        assert 0.6 * 2000.0 <= params.mass_kg <= 0.7 * 2000.0 and 60 / 3.6 <= params.speed_mps <= 70 / 3.6
        model = car_model(params, "design", driver_for(vec.config), vec.dt, vec.fleet.sim.substeps)
        np.testing.assert_array_equal(vec.fleet.sim.episode(car).linear.Phi, model.stepper.Phi)
        assert vec.fleet.scenarios[car] == nominal.fleet.scenarios[car]
        assert vec.fleet.max_torque[car] == 2000.0
    assert vec.design_spec.params == nominal.design_spec.params  # controllers are designed on the nominal car
    with pytest.raises(AssertionError):
        np.testing.assert_array_equal(vec.fleet.sim.episode(0).linear.Phi, nominal.fleet.sim.episode(0).linear.Phi)


def test_the_clairvoyant_knows_each_randomised_car_and_stays_the_floor():
    """On cars far from the nominal one, the clairvoyant (which plans on the car's own model) costs less
    than LQR designed on the nominal car, and each car's driver delay is its own."""
    n = 3
    options = dict(scenario="bump", randomize={"mass_scale": [1.3, 1.5], "bump_steer_scale": [1.5, 2.0],
                                               "driver_delay_s": [0.1, 0.4]})
    costs = {}
    for name in ("clairvoyant", "lqr"):
        env = AARBVectorEnv(num_envs=n, **options)
        policy = make(name, env)
        obs, _ = env.reset(seed=5)
        total, alive = np.zeros(n), np.ones(n, dtype=bool)
        while alive.any():
            action, _ = policy.predict(obs)
            obs, _, terminated, truncated, info = env.step(action)
            total += np.where(alive, info["cost"], 0.0)
            alive &= ~(terminated | truncated)
        costs[name] = total
        delays = {env.fleet.sim.model(car).delay_steps for car in range(n)}
        assert len(delays) > 1
    assert np.all(costs["clairvoyant"] < costs["lqr"])


def test_distributions_draw_within_their_support():
    rng = np.random.default_rng(0)
    d = randomization.parse({"mass_scale": {"distrib": "truncnorm", "args": [1.0, 0.1, 0.9, 1.3]},
                             "speed_kmh": {"distrib": "constant", "args": [120]},
                             "cog_height_scale": [0.9, 1.1]})
    draws = np.array([d["mass_scale"].draw(rng) for _ in range(4000)])
    assert draws.min() >= 0.9 and draws.max() <= 1.3
    # the mean of a normal (1, 0.1) cut to [0.9, 1.3]: 1 + 0.1 (phi(-1) - phi(3)) / (Phi(3) - Phi(-1)) = 1.0288
    assert draws.mean() == pytest.approx(1.0288, abs=0.005)
    assert d["speed_kmh"].draw(rng) == 120.0
    params, driver = randomization.draw_car(vehicle_for(make_config()), driver_for(make_config()), d, rng)
    assert params.speed_mps == pytest.approx(120 / 3.6)


@pytest.mark.parametrize("randomize, message", [
    ({"mass_scale": {"distrib": "normal", "args": [1.0, 0.1]}}, r"unbounded normal can give any value.*\[0.5, 2.0\]"),
    ({"mass_scale": {"distrib": "truncnorm", "args": [1.0, 0.1, -1.0, 1.2]}},
     r"randomize\['mass_scale'\].*can give values in \[-1.0, 1.2\]; allowed: 0.5 <= low"),
    ({"mass_scale": {"distrib": "truncnorm", "args": [1.0, 0.0, 0.9, 1.2]}}, r"truncnorm needs std > 0"),
    ({"cornering_stiffness_scale": [0.0, 1.0]}, r"cornering_stiffness_scale.*\[0.0, 1.0\]; allowed: 0.5 <= low"),
    ({"speed_kmh": [120, 80]}, r"randomize\['speed_kmh'\]=\[120, 80\] can give values in \[120.0, 80.0\]"),
    ({"speed_kmh": {"distrib": "beta", "args": [1, 2]}}, r"distrib 'beta' is unknown; allowed: \['uniform'"),
    ({"speed_kmh": {"distrib": "uniform", "args": [80]}}, r"uniform takes 2 finite numbers"),
    ({"speed_kmh": {"distrib": "uniform"}}, r"allowed: \[low, high\] or"),
    ({"tyre_colour": [0, 1]}, r"randomize key 'tyre_colour' is not allowed; allowed: \['mass_scale'"),
])
def test_bad_randomisation_is_refused_before_any_episode(randomize, message):
    with pytest.raises(ValueError, match=message):
        gym.make_vec("AARB/Bump-v2", num_envs=2, vectorization_mode="vector_entry_point", randomize=randomize)


def test_production_wheel_speeds_read_each_randomised_car_s_own_speed():
    env = AARBVectorEnv(num_envs=3, scenario="bump", sensors="production_ideal", randomize={"speed_kmh": [60, 140]})
    obs, _ = env.reset(seed=1)
    for _ in range(5):
        obs, *_ = env.step(np.zeros((3, 1)))
    wheels = [i for i, name in enumerate(env.observation_names) if name.startswith("wheel_speed_")]
    speeds = np.array([env.fleet.vehicle(car).speed_mps for car in range(3)])
    assert len(set(speeds)) == 3
    # straight ahead on a bump: every wheel at the car's speed, to the sensor's 0.01 km/h quantisation
    np.testing.assert_allclose(obs[:, wheels] * env.observation_scales[wheels], speeds[:, None] * np.ones((1, 4)),
                               atol=0.01 / 3.6)


def test_every_key_sets_the_vehicle_or_driver_property_it_names():
    assert set(randomization.FIELDS) | {"speed_kmh", "driver_delay_s"} == set(randomization.KEYS)
    nominal, driver = vehicle_for(make_config()), driver_for(make_config())
    rng = np.random.default_rng(0)
    for key, (low, high, _) in randomization.KEYS.items():
        value = 1.1 if key.endswith("_scale") else (low + high) / 2
        params, drawn_driver = randomization.draw_car(
            nominal, driver, randomization.parse({key: {"distrib": "constant", "args": [value]}}), rng)
        changed = {f for f in nominal.__dataclass_fields__ if getattr(params, f) != getattr(nominal, f)}
        if key == "driver_delay_s":
            assert changed == set() and drawn_driver.reaction_delay_s == value
            continue
        part, names, _ = randomization.FIELDS.get(key, ("", ("speed_mps",), False))
        assert changed == ({part} if part else set(names)), key
        owner, base = (getattr(params, part), getattr(nominal, part)) if part else (params, nominal)
        for name in names:
            expected = getattr(base, name)
            expected = (tuple(value * v for v in expected) if isinstance(expected, tuple) else value * expected) \
                if key.endswith("_scale") else (value / 3.6 if key == "speed_kmh" else value)
            assert getattr(owner, name) == pytest.approx(expected), key


@pytest.mark.parametrize("backend", ["numba", "numpy"])
@pytest.mark.parametrize("fidelity", ["design", "nonlinear"])
def test_a_state_grown_past_the_divergence_bound_ends_the_episode_with_a_finite_reward(backend, fidelity):
    """An unstable integration grows a state to ~1e300 within a step or two: it ends as diverged (priced like a
    NaN) before its cost overflows float32."""
    env = AARBVectorEnv(num_envs=2, scenario="bump", fidelity=fidelity, backend=backend, info_signals=False)
    env.reset(seed=0)
    env.fleet.sim.state[1, env.fleet.sim.state_names.index("heading")] = 2e6  # an integrator: it stays
    _, reward, terminated, _, _ = env.step(np.zeros((2, 1), dtype=np.float32))
    assert terminated.tolist() == [False, True] and env.fleet.sim.diverged.tolist() == [False, True]
    assert np.all(np.isfinite(reward.astype(np.float32)))
