"""The compiled stepping core (numba, ``njit(cache=True)`` over plain arrays): the linear fidelities' step and
hands-off lanes (``linear``), the nonlinear fidelity's tyre forces and RK4 step (``nonlinear``), and the disk
cache kept in step with both sources (``cache``). The numpy reference of each step stays in ``aarb_env.physics``
and ``aarb_env.episode``; tests hold the two against each other."""

from aarb_env.faces import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    "cache": ["SOURCES", "drop_stale"],
    "linear": ["fold_forcing", "linear_response"],
    "nonlinear": ["NonlinearConstants", "advance_cars"],
})
