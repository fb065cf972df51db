"""A mapping of parameter values that records which of them a computation reads: the macros'
expansions in ``Network.flat_elements``, which are pure, so a flattening holds for every set of
values that agrees on the ones read."""
from __future__ import annotations

from typing import Mapping

UNSET = object()          # what a read of a symbol without a value gave


class ReadValues(dict):
    """The parameter values given to the macros' expansions, recording the symbols they read
    (`read`; None once they iterate over all of them: then nothing is known to be unread)."""

    def __init__(self, values: Mapping):
        super().__init__(values)
        self.read: set | None = set()

    def _mark(self, key):
        if self.read is not None:
            self.read.add(key)

    def __getitem__(self, key):
        self._mark(key)
        return super().__getitem__(key)

    def get(self, key, default=None):
        self._mark(key)
        return super().get(key, default)

    def __contains__(self, key) -> bool:
        self._mark(key)
        return super().__contains__(key)

    def _everything(self):
        self.read = None

    def __iter__(self):
        self._everything()
        return super().__iter__()

    def keys(self):
        self._everything()
        return super().keys()

    def items(self):
        self._everything()
        return super().items()

    def values(self):
        self._everything()
        return super().values()

    def copy(self):
        self._everything()
        return dict(super().items())

    def __len__(self) -> int:
        self._everything()
        return super().__len__()

    def __bool__(self) -> bool:             # ``env or {}``: the symbols given, not their values
        return super().__len__() > 0

    def same_as(self, read: dict, symbols: frozenset) -> bool:
        """Whether these values are those of `read` {symbol: value or UNSET} over the same
        `symbols`, without recording the lookups."""
        return symbols == frozenset(dict.keys(self)) and all(dict.get(self, s, UNSET) == v for s, v in read.items())

    def record(self) -> tuple[dict, frozenset] | None:
        """(the values read, the symbols given), or None where every value was read."""
        if self.read is None:
            return None
        return {s: dict.get(self, s, UNSET) for s in self.read}, frozenset(dict.keys(self))
