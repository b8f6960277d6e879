"""The clairvoyant floor: the finite-horizon LQ optimum with the episode's disturbance known (``lq``, exact on the
linear fidelities, with its torque-limited variant), the iLQR for the nonlinear fidelity (``ilqr``), and the
``Oracle`` that solves either for a fleet's cars."""

from aarb_env.faces import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    "lq": ["EpisodeLQ", "augmented_state", "box_constrained_optimum", "riccati_backward"],
    "ilqr": ["EpisodeILQR"],
    "oracle": ["Oracle"],
})
