"""aarb-gym: the physics of a car steered by its active anti-roll bars, and its Gymnasium environments."""

__version__ = "0.1.0"
