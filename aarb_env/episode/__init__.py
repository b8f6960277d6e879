"""What makes a car's run an episode: the resolved env config, the episode source (scenario, vehicle and driver
drawn per reset), domain randomisation, sensors and the observation, the reward's cost terms, termination, the
passive normaliser, and the ``Fleet`` that composes them for N cars (the scalar env is a fleet of one)."""

from aarb_env.faces import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    "config": [
        "DEFAULT_OBSERVATION", "EnvConfig", "OBSERVATION_BOUND", "OBSERVATION_SCALES", "PREVIEW_POINTS",
        "make_config",
    ],
    "episodes": ["driver_for", "scenario_option", "simulator_for", "vehicle_for"],
    "fleet": ["Fleet"],
    "lazy": ["LazySignals"],
    "observation": ["observation_names"],
    "randomization": ["draw_car"],
    "rewards": ["CostModel", "TERMS", "TERM_BOUNDS", "make_weights", "quadratic_weights"],
    "sensors": ["PRODUCTION", "Sensor", "SensorLayer", "latency_steps", "lateral_positions"],
    "termination": ["LANE_LIMIT_M", "ROLL_LIMIT_RAD"],
})
