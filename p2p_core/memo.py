"""A memo with a bound: a dict emptied when an insert would take it past its limit.

For answers that are a pure function of their key (the key says everything the answer
depends on), so forgetting them all at once costs only the time to work them out again.
Only item assignment checks the bound (``memo[key] = value``).
"""

from __future__ import annotations

from typing import TypeVar

K = TypeVar("K")
V = TypeVar("V")


class BoundedMemo(dict[K, V]):
    def __init__(self, limit: int) -> None:
        super().__init__()
        self.limit = limit

    def __setitem__(self, key: K, value: V) -> None:
        if len(self) >= self.limit and key not in self:
            self.clear()
        super().__setitem__(key, value)
