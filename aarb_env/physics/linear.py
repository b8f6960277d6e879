"""Linear signal algebra for assembling state-space models from named states and inputs.

A model is written as equations between named signals, each a linear function of the state vector x and
the input vector u; the A, B, C, D matrices are then read off. This keeps every equation readable next to
the thesis's, instead of scattering hand-placed matrix entries.
"""

from __future__ import annotations

import numpy as np


class Lin:
    """A stack of k signals as a linear function of state x and input u: s = X @ x + U @ u."""

    __array_ufunc__ = None  # let numpy arrays defer to __rmul__ / __rmatmul__

    def __init__(self, X: np.ndarray, U: np.ndarray):
        self.X, self.U = np.atleast_2d(np.asarray(X, dtype=float)), np.atleast_2d(np.asarray(U, dtype=float))

    def __add__(self, other: Lin) -> Lin:
        return Lin(self.X + other.X, self.U + other.U)

    def __sub__(self, other: Lin) -> Lin:
        return Lin(self.X - other.X, self.U - other.U)

    def __neg__(self) -> Lin:
        return Lin(-self.X, -self.U)

    def __rmul__(self, scale) -> Lin:
        """Scale by a number, or row by row by a vector of numbers."""
        s = np.asarray(scale, dtype=float).reshape(-1, 1)
        return Lin(s * self.X, s * self.U)

    def __rmatmul__(self, matrix: np.ndarray) -> Lin:
        return Lin(matrix @ self.X, matrix @ self.U)

    def __getitem__(self, rows) -> Lin:
        return Lin(self.X[rows], self.U[rows])

    def sum(self) -> Lin:
        return Lin(self.X.sum(axis=0), self.U.sum(axis=0))

    @staticmethod
    def stack(parts: list[Lin]) -> Lin:
        return Lin(np.vstack([p.X for p in parts]), np.vstack([p.U for p in parts]))


class Signals:
    """Picks named states and inputs as Lin expressions."""

    def __init__(self, states: tuple[str, ...], inputs: tuple[str, ...]):
        self.states, self.inputs = tuple(states), tuple(inputs)
        self._state_index = {name: i for i, name in enumerate(self.states)}
        self._input_index = {name: i for i, name in enumerate(self.inputs)}

    def __call__(self, *names: str) -> Lin:
        X = np.zeros((len(names), len(self.states)))
        U = np.zeros((len(names), len(self.inputs)))
        for row, name in enumerate(names):
            if name in self._state_index:
                X[row, self._state_index[name]] = 1.0
            elif name in self._input_index:
                U[row, self._input_index[name]] = 1.0
            else:
                raise KeyError(f"no state or input named {name!r}")
        return Lin(X, U)

    def zero(self, rows: int = 1) -> Lin:
        return Lin(np.zeros((rows, len(self.states))), np.zeros((rows, len(self.inputs))))


def without_roundoff(X: np.ndarray, U: np.ndarray, rel: float = 1e-12) -> tuple[np.ndarray, np.ndarray]:
    """Set to exactly zero the entries that left-right or front-rear symmetry cancels but floating point
    leaves at ~1e-16 of their row (e.g. pitch from roll): the matrices show the model's true structure."""
    scale = np.maximum(np.abs(X).max(axis=1, initial=0.0), np.abs(U).max(axis=1, initial=0.0))[:, None]
    return np.where(np.abs(X) <= rel * scale, 0.0, X), np.where(np.abs(U) <= rel * scale, 0.0, U)
