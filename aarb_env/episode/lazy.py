"""An env's ``info`` and its ``signals`` computed at their first read: a training step that never reads them pays
for nothing."""

from __future__ import annotations

from collections.abc import Callable


class LazySignals(dict):
    """A dict (of signals by name, or an env's whole info) that is filled by ``compute()`` the first time anything
    is read from it (then it is a plain dict). Pickling and copying fill it first."""

    def __init__(self, compute: Callable[[], dict]):
        super().__init__()
        self._compute = compute

    def _fill(self) -> LazySignals:
        if self._compute is not None:
            compute, self._compute = self._compute, None
            dict.update(self, compute())
        return self

    def __getitem__(self, key):
        return dict.__getitem__(self._fill(), key)

    def __setitem__(self, key, value):
        dict.__setitem__(self._fill(), key, value)

    def __contains__(self, key):
        return dict.__contains__(self._fill(), key)

    def __iter__(self):
        return dict.__iter__(self._fill())

    def __len__(self):
        return dict.__len__(self._fill())

    def __eq__(self, other):
        return dict.__eq__(self._fill(), other)

    def __repr__(self):
        return dict.__repr__(self._fill())

    def __reduce__(self):
        return dict, (dict(self._fill().items()),)

    def keys(self):
        return dict.keys(self._fill())

    def items(self):
        return dict.items(self._fill())

    def values(self):
        return dict.values(self._fill())

    def get(self, key, default=None):
        return dict.get(self._fill(), key, default)

    def copy(self):
        return dict(self._fill().items())

    def pop(self, *args):
        return dict.pop(self._fill(), *args)

    def update(self, *args, **kwargs):
        dict.update(self._fill(), *args, **kwargs)

    __hash__ = None
