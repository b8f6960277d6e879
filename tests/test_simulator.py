"""The closed-loop simulator: physics pinned by the thesis's scenarios (ch. 4.3, 5) and by invariants."""

from dataclasses import replace

import numpy as np
import pytest

from aarb_env.physics import roads
from aarb_env.physics.driver import Driver
from aarb_env.physics.fidelities import FIDELITIES
from aarb_env.physics.scenarios import SCENARIOS, Curve, Scenario, make_scenario
from aarb_env.physics.simulator import SimulationError, Simulator
from aarb_env.physics.vehicle import preset


def run(sim: Simulator, scenario: Scenario, torque_nm=0.0, names=("lateral_deviation",)):
    """Drive one episode with a constant bar torque (one for every car, or one per car); the named signals over
    time, shape (steps, cars, k)."""
    sim.reset(scenario)
    torque = np.broadcast_to(np.asarray(torque_nm, dtype=float), (sim.num_cars,)).copy()
    log = []
    while not sim.time_up.all():
        sim.step(torque)
        log.append(sim.signals(names))
    return np.array(log)


def test_passive_hands_off_car_drifts_down_a_bank_and_the_driver_holds_it():
    bank = make_scenario("bank")  # 4 %, left side high, after 50 m
    drift = run(Simulator(preset(), driver="hands_off"), bank)[:, 0, 0]
    assert drift[-1] < -3.0  # metres to the right (downhill) within 10 s
    held = run(Simulator(preset(), driver="in_loop"), bank, names=("lateral_deviation", "steering_wheel_torque"))
    assert np.abs(held[:, 0, 0]).max() < 0.3
    tail_torque = held[-100:, 0, 1]
    assert tail_torque.mean() > 0.1 and tail_torque.std() < 0.01  # steady, non-zero: steering uphill (left)


@pytest.mark.slow
def test_hands_off_roll_torque_yaws_setup1_with_it_and_setup2_far_less():
    """Thesis 4.3 (l. 1063), 5.1.1 (l. 1157), 5.1.2 (l. 1375): setup 2 reverses the roll steer, so the same
    torque should turn the car the other way. Ours, hands off: the wheels' lean with the rolled body (camber to
    the road) yaws the car with the torque in both setups; setup 2's reversed roll steer takes from it, to a
    tenth of setup 1's yaw on the linear fidelities (the thesis's opposite sign is not reproduced). The steering
    wheel yields to the kingpin moment against the road wheels' bump steer (2.6-3.1 deg on the linear
    fidelities with the friction's describing function, 5-6 deg on the nonlinear one, whose rack slides)."""
    straight = Scenario("straight", duration_s=4.0)
    names = ("yaw_rate", "front_steer_angle", "steering_wheel_angle")
    torques = (2000.0, -2000.0)
    for fidelity in FIDELITIES:
        final = {}
        for setup in ("setup1", "setup2"):  # one car per torque (a fleet's cars are its scalar runs)
            log = run(Simulator(preset(setup=setup), fidelity=fidelity, driver="hands_off", num_cars=len(torques)),
                      straight, torques, names=names)
            for car, torque in enumerate(torques):
                final[setup, torque] = log[-1, car]
        for torque in (2000.0, -2000.0):
            yaw_1, steer_1, wheel_1 = final["setup1", torque]
            yaw_2, steer_2, wheel_2 = final["setup2", torque]
            sign = np.sign(torque)
            assert sign * yaw_1 > 2e-2 and 0 < sign * yaw_2 < 0.5 * sign * yaw_1, (fidelity, torque)  # rad/s
            assert sign * wheel_1 < 0 < sign * wheel_2, (fidelity, torque)  # the steering wheel, by the setup
            if fidelity != "nonlinear":
                assert sign * steer_1 > 0 > sign * steer_2, (fidelity, torque)  # the road wheels' bump steer


def test_positive_torque_yaws_the_setup1_car_left_at_first():
    log = run(Simulator(preset(setup="setup1"), driver="hands_off"), Scenario("straight", duration_s=0.5), 2000.0,
              names=("yaw_rate",))
    assert log[:, 0, 0].max() > 0.01  # rad/s, in the torque's direction (thesis 4.3)


def test_bump_disturbs_yaw_and_the_driver_corrects_it():
    bump = make_scenario("bump")
    names = ("yaw_rate", "heading", "lateral_deviation")
    passive = run(Simulator(preset(), driver="hands_off"), bump, names=names)[:, 0]
    driven = run(Simulator(preset(), driver="in_loop"), bump, names=names)[:, 0]
    assert np.abs(passive[:, 0]).max() > 5e-4  # rad/s yaw-rate disturbance
    assert abs(driven[-1, 1]) < 0.2 * abs(passive[-1, 1])  # heading error corrected
    assert abs(driven[-1, 2]) < abs(passive[-1, 2])


def test_steering_wheel_torque_grows_with_lateral_acceleration():
    """Thesis ref. [18]: steering-wheel torque grows with lateral acceleration."""
    torques, accelerations = [], []
    for radius in (2000.0, 1000.0, 500.0):
        scenario = Scenario("corner", curve=Curve(radius_m=radius), duration_s=8.0)
        log = run(Simulator(preset(), driver="in_loop"), scenario,
                  names=("steering_wheel_torque", "lateral_acceleration"))
        torques.append(log[-1, 0, 0])
        accelerations.append(log[-1, 0, 1])
    assert np.all(np.diff(accelerations) > 0) and np.all(np.diff(torques) > 0)
    assert torques[-1] == pytest.approx(torques[0] * accelerations[-1] / accelerations[0], rel=0.1)


def _full_and_nonlinear(scenario, driver, names):
    return [run(Simulator(preset(), fidelity=f, driver=driver), scenario, names=names)[:, 0]
            for f in ("full", "nonlinear")]


STUCK = {"hands_off": Driver("hands_off", hands_off_steering_amplitude_rad=0.0),
         "in_loop": Driver("in_loop", effective_steering_rate_rad_per_s=0.0)}
"""Drivers whose linear friction sticks (the describing function below breakaway), as a small excitation's does."""


@pytest.mark.parametrize("driver", ["hands_off", "in_loop"])
def test_nonlinear_agrees_with_full_for_small_inputs(driver):
    """Peak roll, yaw rate and lateral acceleration on a 2 mm bump agree within 2 %, the rack friction torque within
    5 % (the driver's arm moves the wheel enough to slide the real friction a little):
    the magic-formula tyres and the Dahl friction reduce to the linear ones at small amplitude, where the
    friction's linearisation is its stuck limit (the friction stays within a fifth of its Coulomb level
    here). Larger bumps slide the friction hands off."""
    scenario = Scenario("bump", road=roads.Bump(height_m=0.002, length_m=3.0), duration_s=3.0)
    names = ("roll", "yaw_rate", "lateral_acceleration", "steering_friction_torque")
    full, nonlinear = _full_and_nonlinear(scenario, STUCK[driver], names)
    error = np.abs(np.abs(nonlinear).max(axis=0) / np.abs(full).max(axis=0) - 1.0)
    assert np.all(error < [0.02, 0.02, 0.02, 0.05]), error
    assert np.abs(full[:, 3]).max() < 0.2 * preset().steering.friction_torque_nm


def test_nonlinear_friction_slides_at_its_coulomb_level():
    """Hands off, a full roll-torque step asks the stuck friction for more than it can hold with a wheel
    travel of a few pre-sliding ranges: the Dahl friction stays below T_c and the wheel yields further."""
    straight = Scenario("straight", duration_s=4.0)
    names = ("steering_friction_torque", "steering_wheel_angle")
    full, nonlinear = [run(Simulator(preset(setup="setup2"), fidelity=f, driver=STUCK["hands_off"]), straight,
                           2000.0, names=names)[:, 0] for f in ("full", "nonlinear")]
    limit = preset().steering.friction_torque_nm
    assert np.abs(full[:, 0]).max() > limit  # the linear stuck friction would hold more than T_c
    assert np.abs(nonlinear[:, 0]).max() < limit
    assert abs(nonlinear[-1, 1]) > 2 * abs(full[-1, 1])


def test_nonlinear_deviates_from_full_for_large_inputs():
    """A tight corner at 100 km/h (0.6 g): the tyres saturate, the driver steers more and strays further."""
    scenario = Scenario("corner", curve=Curve(radius_m=130.0), duration_s=6.0)
    names = ("steering_wheel_angle", "lateral_acceleration", "lateral_deviation")
    full, nonlinear = _full_and_nonlinear(scenario, "in_loop", names)
    assert full[-1, 1] > 5.0  # m/s^2
    assert nonlinear[-1, 0] > 1.03 * full[-1, 0]
    assert np.abs(nonlinear[:, 2]).max() > 1.2 * np.abs(full[:, 2]).max()


def test_nonlinear_actuator_limits_the_torque():
    sim = Simulator(preset(), fidelity="nonlinear", driver="hands_off")
    sim.reset(Scenario("straight", duration_s=1.0))
    sim.step(np.array([1e5]))
    rate_limit = preset().actuator.max_roll_torque_rate_nm_per_s
    assert 0 < sim.signal("roll_torque")[0] <= rate_limit * sim.dt + 1e-9
    for _ in range(99):
        sim.step(np.array([1e5]))
    assert sim.signal("roll_torque")[0] == pytest.approx(preset().actuator.max_roll_torque_nm, rel=1e-3)


def test_seeded_scenarios_are_reproducible_bit_for_bit():
    def episode(seed):
        return run(Simulator(preset(), driver="in_loop"), make_scenario("mixed", np.random.default_rng(seed)),
                   100.0, names=("roll", "yaw_rate", "steering_wheel_torque"))
    a, b = episode(7), episode(7)
    assert np.array_equal(a, b)
    rough = [make_scenario("rough_road", np.random.default_rng(s)) for s in (1, 1, 2)]
    assert rough[0] == rough[1] != rough[2]


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_batched_simulator_matches_scalar_runs(fidelity):
    rng = np.random.default_rng(3)
    scenarios = [make_scenario(name, rng) for name in ("bump", "bank", "corner")]
    torques = rng.uniform(-1500, 1500, size=(120, 3))
    names = ("roll", "yaw_rate", "lateral_deviation", "steering_wheel_torque", "wheel_load_fl")
    batched = Simulator(preset(), fidelity=fidelity, driver="in_loop", num_cars=3)
    batched.reset(scenarios)
    singles = [Simulator(preset(), fidelity=fidelity, driver="in_loop") for _ in scenarios]
    for sim, scenario in zip(singles, scenarios):
        sim.reset(scenario)
    for torque in torques:
        batched.step(torque)
        for i, sim in enumerate(singles):
            sim.step(torque[i:i + 1])
        expected = np.concatenate([sim.signals(names) for sim in singles])
        np.testing.assert_allclose(batched.signals(names), expected, rtol=0, atol=1e-10)


def test_partial_reset_restarts_only_the_named_cars():
    sim = Simulator(preset(), driver="in_loop", num_cars=2)
    sim.reset(make_scenario("bank"))
    for _ in range(600):
        sim.step(np.zeros(2))
    sim.reset([make_scenario("bump")], cars=[1])
    assert sim.step_index.tolist() == [600, 0]
    assert np.all(sim.state[1] == 0) and np.any(sim.state[0] != 0)


def test_every_named_scenario_runs_on_every_fidelity():
    for fidelity in FIDELITIES:
        sim = Simulator(preset(), fidelity=fidelity, driver="in_loop", num_cars=len(SCENARIOS))
        sim.reset([replace(make_scenario(n, np.random.default_rng(0)), duration_s=0.5) for n in SCENARIOS])
        while not sim.time_up.all():
            sim.step(np.zeros(sim.num_cars))
        assert not sim.diverged.any()
        assert np.all(np.isfinite(sim.signals(sim.signal_names)))


def test_divergence_is_reported():
    sim = Simulator(preset(), driver="hands_off")
    sim.reset(Scenario("straight", duration_s=1.0))
    sim.state[0, 0] = np.inf
    sim.step(np.zeros(1))
    assert sim.diverged[0]


@pytest.mark.parametrize("kwargs, message", [
    ({"fidelity": "cartoon"}, r"unknown fidelity 'cartoon'; allowed: \['design', 'full', 'nonlinear'\]"),
    ({"driver": "robot"}, r"unknown driver mode 'robot'; allowed: \['hands_off', 'in_loop'\]"),
    ({"control_period_s": -0.01}, r"control_period_s = -0.01 is out of range"),
    ({"substeps": 0}, r"substeps = 0; allowed an integer in \[1, 1000\]"),
])
def test_bad_construction_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Simulator(preset(), **kwargs)


def test_bad_step_and_signal_inputs():
    sim = Simulator(preset())
    sim.reset(make_scenario("bump"))
    with pytest.raises(SimulationError, match="must be finite"):
        sim.step(np.array([np.nan]))
    with pytest.raises(SimulationError, match=r"must have shape \(1,\)"):
        sim.step(np.zeros(3))
    with pytest.raises(SimulationError, match="unknown signal"):
        sim.signal("warp_drive")
    with pytest.raises(ValueError, match="unknown scenario 'moon'"):
        make_scenario("moon")
    with pytest.raises(ValueError, match="Driver.reaction_delay_s = -1"):
        Driver(reaction_delay_s=-1.0)
    with pytest.raises(ValueError, match="negative|speed"):
        preset().with_changes(speed_mps=-3.0)


@pytest.mark.slow
@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_hands_off_lane_is_the_passive_path_under_the_hand_torque(fidelity):
    """The lane of a hands-off scenario with a prescribed hand torque is the passive car's own path (scaled
    by yaw_rate_scale): with scale 1 the passive car keeps its heading on the lane. On the linear fidelities the
    cached 1 N m path, scaled, equals a simulation of the torque itself."""
    from aarb_env.physics.scenarios import HandTorque
    scenario = Scenario("corner", hand_torque=HandTorque(torque_nm=-0.7), duration_s=6.0)
    sim = Simulator(preset(), fidelity=fidelity, driver="hands_off")  # hands off, nothing steers by the lane
    sim.reset(scenario)
    start = sim.signal("yaw_rate")
    log = run(sim, scenario, names=("heading", "yaw_rate"))  # the passive car itself: one episode gives both
    heading = log[:, 0, 0]
    simulated = np.concatenate([start, log[:, 0, 1]])
    turned = np.abs(simulated).sum() * sim.dt  # rad: the heading the lane turns through
    assert turned > 1e-4 and np.abs(heading).max() < 1e-3 * turned  # within the substeps' interpolation
    # to rounding: the helper steps its cars in a batch of another size, whose matrix products round differently
    np.testing.assert_allclose(sim.passive_yaw_rate(0), simulated, rtol=0, atol=1e-11 * np.abs(simulated).max())


@pytest.mark.parametrize("fidelity", ("design", "nonlinear"))
def test_a_kept_hands_off_lane_does_not_keep_its_car_model_alive(fidelity):
    """The lanes are kept by what the car model is built from: once the model cache drops a randomised car's model,
    its matrices are freed (the soak's resident memory grew while the linear lanes held every dropped model), and
    the same vehicle built again finds its lane without simulating it again."""
    import gc
    import weakref

    from aarb_env.physics import simulator as simulator_module
    from aarb_env.physics.car_model import car_model
    from aarb_env.physics.scenarios import HandTorque
    scenario = Scenario("corner", hand_torque=HandTorque(torque_nm=-0.7), duration_s=1.0)
    own = preset().with_changes(mass_kg=preset().mass_kg * 1.0123)  # a vehicle of this test's own
    sim = Simulator(preset(), fidelity=fidelity, driver="hands_off")
    sim.reset(scenario, vehicles=[own], drivers=[sim.driver])
    lane = sim.passive_yaw_rate(0)
    model = weakref.ref(sim.model(0))
    sim.reset(scenario, vehicles=[preset()], drivers=[sim.driver])  # the car leaves the model behind
    car_model.cache_clear()
    gc.collect()
    assert model() is None
    simulated = []
    original = Simulator._simulate_passive
    spy = lambda self, paths: simulated.append(paths) or original(self, paths)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(Simulator, "_simulate_passive", spy)
        sim.reset(scenario, vehicles=[own], drivers=[sim.driver])
    assert simulated == [] and np.array_equal(sim.passive_yaw_rate(0), lane)
    if fidelity != "nonlinear":
        assert len(simulator_module._UNIT_LANES) > 0
