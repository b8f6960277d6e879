"""Preview LQR (baselines.preview_lqr): its gains, its road memory, its reduction to LQR on a flat road,
its road inputs against quadrature, its errors, and that the preview pays on the bump scenarios."""

from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import quad_vec

import aarb_env  # noqa: F401  (registers the env IDs)
from aarb_env.physics import roads
from aarb_env.physics.plant import ROAD_INPUTS, ROAD_RATE_INPUTS, reduced_model
from aarb_env.physics.scenarios import Scenario
from baselines.base import design_model, with_lane
from baselines.lqr import LQR
from baselines.passive import Passive
from baselines.preview_lqr import PreviewLQR


def _episode_reward(env, policy, seed=0):
    obs, _ = env.reset(seed=seed)
    policy.reset()
    total = 0.0
    while True:
        action, _ = policy.predict(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        total += reward
        if terminated or truncated:
            return total, terminated


@pytest.mark.parametrize("env_id, tail", [("AARB/Bump-v2", 0.15), ("AARB/DoubleBump-v2", 1e-6)])
def test_preview_gains_decay_with_preview_distance(env_id, tail):
    policy = PreviewLQR(gym.make(env_id, preview_s=1.0))
    norms = np.linalg.norm(policy.preview_gains[:, 0, :], axis=1)  # |K_w,j|, j = 0..H-1
    quarters = [part.max() for part in np.array_split(norms, 4)]
    assert norms.argmax() < len(norms) // 4 and np.all(np.diff(quarters) < 0)
    # hands off, the lane states' slow closed-loop poles (|z| = 0.985 per step) make the decay slow
    assert quarters[-1] < tail * norms.max()
    assert np.linalg.norm(policy.tail_gain) < tail * norms.max()
    assert np.max(np.abs(policy.closed_loop_poles)) < 1.0
    # K_w,j = (R + B'PB)^-1 B' A_c'^j P E, term by term
    A, B, E, P, K = policy.A, policy.B, policy.E, policy.P, policy.gain
    Ac = A - B @ K
    j = 7
    expected = np.linalg.solve(policy.R + B.T @ P @ B, B.T @ np.linalg.matrix_power(Ac.T, j) @ P @ E)
    np.testing.assert_allclose(policy.preview_gains[j], expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())


@pytest.mark.parametrize("env_id", ["AARB/Bump-v2", "AARB/DoubleBump-v2"])
def test_zero_road_ahead_is_lqr(env_id):
    """With no road ahead the law is its state feedback -K x, K from the DARE at the control period. That
    is the sampled-data optimum of LQR's continuous cost: at 1 kHz it is LQR's action to ~2 %; at the
    default 100 Hz the gains differ by up to 17 % (the roll gain), so the comparison is made at 1 kHz."""
    for control_hz in (100.0, 1000.0):
        env = gym.make(env_id, preview_s=0.1, control_hz=control_hz)
        policy, lqr = PreviewLQR(env), LQR(env)
        obs, _ = env.reset(seed=0)
        obs = 0.02 * np.random.default_rng(0).standard_normal((3, len(obs)))  # small: nothing saturates
        preview = [i for i, name in enumerate(policy.observation_names) if name.startswith("preview_")]
        assert len(preview) == 20
        obs[:, preview] = 0.0
        policy.reset()
        for _ in range(3):  # the road memory holds zeros: the same action at every step
            action, _ = policy.predict(obs)
            state = lqr.feedback_state(
                {n: obs[:, i] * policy.observation_scales[i] for i, n in enumerate(policy.observation_names)})
            np.testing.assert_allclose(action[:, 0], -(state @ policy.gain.T)[:, 0] / policy.max_torque_nm,
                                       rtol=1e-5, atol=1e-7)
        if control_hz == 1000.0:
            expected, _ = lqr.predict(obs)
            np.testing.assert_allclose(action, expected, rtol=0.03, atol=0.03 * np.abs(expected).max())


def test_memory_rebuilds_the_road_under_the_wheels():
    """preview_s * control_hz / 10 = 10 steps between the preview points: every front-wheel point on the
    step grid was a preview sample once, so the road under the front wheels now is exact; the rear wheels
    lie 10.75 steps behind, between samples: linear interpolation of the 1 m bump, error < h^2 max|z''| / 8
    = 9.5 mm for the 0.28 m step."""
    env = gym.make("AARB/Bump-v2", preview_s=1.0)
    policy = PreviewLQR(env)
    obs, _ = env.reset(seed=0)
    policy.reset()
    road_now = np.zeros(4)
    front_error, rear_error, highest = [], [], 0.0
    while True:
        action, _ = policy.predict(obs)
        estimate = policy.road_ahead(0)[:, 0]
        front_error.append(np.abs(estimate[:2] - road_now[:2]).max())
        rear_error.append(np.abs(estimate[2:] - road_now[2:]).max())
        obs, _, terminated, truncated, info = env.step(action)
        road_now = np.array([np.ravel(info["signals"][f"road_{w}"])[0] for w in ("fl", "fr", "rl", "rr")])
        highest = max(highest, road_now[1], road_now[3])
        if terminated or truncated:
            break
    assert highest > 0.04  # the bump passed under the right wheels
    assert max(front_error) < 1e-8
    assert 1e-4 < max(rear_error) < 9.5e-3  # the bump did pass under the rear wheels


@pytest.mark.parametrize("env_id", ["AARB/Bump-v2", "AARB/DoubleBump-v2"])
def test_preview_beats_passive_on_bumps_and_lqr_on_one(env_id):
    """In the loop, the design model: on the bump preview LQR costs a tenth of LQR's; on the double bump both
    cost about 0.86 of the passive car's, preview within 2 % of LQR (camber to the road leaves the bar little to
    win there against the driver's own correction)."""
    env = gym.make(env_id, preview_s=1.0)
    rewards = {}
    for policy in (Passive(env), LQR(env), PreviewLQR(env)):
        rewards[policy.name], terminated = _episode_reward(env, policy)
        assert not terminated
    assert rewards["preview_lqr"] > rewards["passive"] and rewards["lqr"] > rewards["passive"], rewards
    if env_id == "AARB/Bump-v2":
        assert rewards["preview_lqr"] > 0.5 * rewards["lqr"], rewards  # rewards are negative costs
    else:
        assert rewards["preview_lqr"] > 1.02 * rewards["lqr"], rewards


def test_a_fleet_gives_each_car_its_scalar_actions_and_resets_cars_one_by_one():
    venv = gym.make_vec("AARB/RoughRoad-v2", num_envs=2, vectorization_mode="vector_entry_point", preview_s=0.5)
    fleet_policy = PreviewLQR(venv)
    obs, _ = venv.reset(seed=3)
    fleet_policy.reset()
    actions = []
    for _ in range(120):
        action, _ = fleet_policy.predict(obs, episode_start=np.zeros(2, dtype=bool))
        actions.append(action[:, 0])
        obs, *_ = venv.step(action)
    for car in range(2):
        env = gym.make("AARB/RoughRoad-v2", preview_s=0.5)
        policy = PreviewLQR(env)
        o, _ = env.reset(seed=3 + car)
        policy.reset()
        for k in range(120):
            a, _ = policy.predict(o)
            assert a[0] == actions[k][car]
            o, *_ = env.step(a)
    # an episode start forgets car 1's road memory only: its action is a fresh policy's, car 0's is not
    restarted, _ = fleet_policy.predict(obs, episode_start=np.array([False, True]))
    fresh = PreviewLQR(gym.make("AARB/RoughRoad-v2", preview_s=0.5))
    fresh.reset()
    assert restarted[1, 0] == fresh.predict(obs[1])[0][0]
    assert restarted[0, 0] != fresh.predict(obs[0])[0][0]


def test_needs_the_preview():
    with pytest.raises(ValueError, match="preview_s > 0"):
        PreviewLQR(gym.make("AARB/Bump-v2"))
    env = gym.make("AARB/Bump-v2", preview_s=1.0).unwrapped
    spec = env.design_spec
    names = tuple(n for n in spec.observation_names if n != "preview_right_9")
    without_one = replace(spec, observation_names=names, observation_scales=spec.observation_scales[:len(names)])
    with pytest.raises(ValueError, match=r"preview_right_9.*preview_s > 0"):
        PreviewLQR(without_one)
    with pytest.raises(ValueError, match="road_hold"):
        PreviewLQR(env, road_hold="cubic")


class _Ramps:
    """A road level up to x0, then a constant grade per side (left and right differ): piecewise linear, so
    linear interpolation between samples is exact wherever both samples lie on the same side of the kink."""

    x0_m, grade_left, grade_right = 40.0, 2e-3, 1e-3

    def profile(self, x_m, track_m):
        x = np.asarray(x_m, dtype=float)
        beyond = np.maximum(x - self.x0_m, 0.0)
        on = (x > self.x0_m).astype(float)
        return self.grade_left * beyond, self.grade_right * beyond, self.grade_left * on, self.grade_right * on


def test_from_the_first_preview_the_road_ahead_is_exact_between_its_samples():
    """A grade from before the start: with one preview stored (and then a few), the front wheels' road between the
    nearest and the farthest sample is the samples' linear interpolation, exact on a linear road; beyond the
    farthest it is held at its height."""
    env = gym.make("AARB/Bump-v2", preview_s=1.0, driver="in_loop")
    policy = PreviewLQR(env)
    road = _Ramps()
    road.x0_m = -100.0  # on the grade already
    obs, _ = env.reset(seed=0, options={"scenario": Scenario("grade", road=road, duration_s=1.0)})
    policy.reset()
    p = env.unwrapped.fleet.params
    step_m = p.speed_mps * env.unwrapped.fleet.dt
    first, last = policy.sample_steps[0], policy.sample_steps[-1]
    between = np.arange(int(np.ceil(first)), int(last) + 1)
    assert len(between) > 50
    for k in range(12):  # one stored preview, then more: the samples ten steps apart, then denser
        action, _ = policy.predict(obs)
        estimate = policy.road_ahead(0)
        z_left, z_right, _, _ = road.profile(k * step_m + between * step_m, p.track_m)
        np.testing.assert_allclose(estimate[:2, between], np.stack([z_left, z_right]), rtol=0, atol=1e-7)
        far = road.profile(k * step_m + last * step_m, p.track_m)
        held = estimate[:2, int(last) + 1:]
        np.testing.assert_allclose(held, np.broadcast_to([[far[0]], [far[1]]], held.shape), rtol=0, atol=1e-7)
        obs, *_ = env.step(action)


def test_the_road_ahead_is_exact_on_a_piecewise_linear_road():
    """On ramps the stored previews, interpolated, give the road under all four wheels now to round-off
    (the rear wheels 10.75 steps behind the front, between samples), except within one step of the kink, and
    the front wheels' road at every step up to the farthest preview sample, except near the kink, and held at
    that sample's height beyond it."""
    env = gym.make("AARB/Bump-v2", preview_s=1.0, driver="in_loop")
    policy = PreviewLQR(env)
    road = _Ramps()
    obs, _ = env.reset(seed=0, options={"scenario": Scenario("ramps", road=road, duration_s=4.0)})
    policy.reset()
    p = env.unwrapped.fleet.params
    step_m = p.speed_mps * env.unwrapped.fleet.dt
    spacing_m = p.speed_mps * 1.0 / 10  # between the preview points
    ahead = np.arange(int(policy.sample_steps[-1]) + 1)  # the steps ahead up to the farthest sample
    road_now, distance_m, errors, errors_ahead, checked = np.zeros(4), 0.0, [], [], 0
    while True:
        action, _ = policy.predict(obs)
        estimate = policy.road_ahead(0)
        front_x, rear_x = distance_m, distance_m - p.wheelbase_m
        near_kink = min(abs(front_x - road.x0_m), abs(rear_x - road.x0_m)) < 1.5 * step_m
        if not near_kink:
            errors.append(np.abs(estimate[:, 0] - road_now).max())
            checked += rear_x > road.x0_m
        x_ahead = front_x + ahead * step_m  # the front wheels' road ahead, between preview samples
        clear = np.abs(x_ahead - road.x0_m) > spacing_m + step_m
        if distance_m > 2 * p.wheelbase_m:  # the memory no longer starts from the level road at rest
            z_left, z_right, _, _ = road.profile(x_ahead, p.track_m)
            errors_ahead.append(np.abs(np.stack([z_left, z_right]) - estimate[:2, ahead])[:, clear].max(initial=0.0))
            far_left, far_right, _, _ = road.profile(front_x + policy.sample_steps[-1] * step_m, p.track_m)
            beyond = estimate[:2, ahead[-1] + 1:]  # held at the farthest sample's height
            errors_ahead.append(np.abs(beyond - np.array([[far_left], [far_right]])).max())
        obs, _, terminated, truncated, info = env.step(action)
        road_now = np.array([np.ravel(info["signals"][f"road_{w}"])[0] for w in ("fl", "fr", "rl", "rr")])
        distance_m += step_m
        if terminated or truncated:
            break
    assert road_now.min() > 0.02 and checked > 100  # the rear wheels climbed for more than a second
    assert max(errors) < 1e-7  # the observation's float32 round-off of heights < 0.1 m; one step off: 5e-4 m
    assert max(errors_ahead) < 1e-7


@pytest.mark.parametrize("road_hold", ["ramp", "zoh"])
def test_the_discrete_road_inputs_are_the_integrals_of_the_reduced_models(road_hold):
    """E against quadrature: over a period, x[k+1] - A_d x[k] - B_d u[k] = int_0^dt e^{A(dt-s)} (B_h z(s) +
    B_r r) ds with z(s) = z_k + s r_k (ramp) or z_k (zoh). B_h: the reduced model's road-height inputs plus its
    lateral gravity times the Jacobian of roads.lateral_gravity (central differences), B_r its rate inputs."""
    env = gym.make("AARB/Bank-v2", preview_s=1.0, driver="hands_off")
    policy = PreviewLQR(env, road_hold=road_hold)
    p, dt, n = policy.params, policy.dt, policy.A.shape[0]
    model = reduced_model(p, p.speed_mps)
    col = list(model.input_labels).index
    eps = 1e-6
    jacobian = [(roads.lateral_gravity(eps * np.eye(4)[i][None], p.track_m)[0]
                 - roads.lateral_gravity(-eps * np.eye(4)[i][None], p.track_m)[0]) / (2 * eps) for i in range(4)]
    B_h, B_r = np.zeros((n, 4)), np.zeros((n, 4))
    B_h[:8] = model.B[:, [col(h) for h in ROAD_INPUTS]] + np.outer(model.B[:, col("lateral_gravity")], jacobian)
    B_r[:8] = model.B[:, [col(r) for r in ROAD_RATE_INPUTS]]
    A_c, _ = design_model(policy)
    if n > A_c.shape[0]:  # the lane states, as LQR appends them
        A_c, _ = with_lane(A_c, np.zeros((A_c.shape[0], 1)), p.speed_mps)
    np.testing.assert_allclose(policy.A, scipy.linalg.expm(A_c * dt), rtol=1e-9, atol=1e-12)
    ramp = 1.0 if road_hold == "ramp" else 0.0
    E_z = quad_vec(lambda s: scipy.linalg.expm(A_c * (dt - s)) @ B_h, 0.0, dt, epsabs=1e-14)[0]
    E_r = quad_vec(lambda s: scipy.linalg.expm(A_c * (dt - s)) @ (ramp * s * B_h + B_r), 0.0, dt,
                   epsabs=1e-14)[0]
    expected = np.hstack([E_z, E_r])
    np.testing.assert_allclose(policy.E, expected, rtol=1e-7, atol=1e-9 * np.abs(expected).max())
