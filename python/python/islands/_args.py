"""The checks of the package's arguments: each bad one a TypeError or ValueError naming it and
its value, as the library's checks do."""

from __future__ import annotations

import operator
import os
from typing import Any, Iterable, Optional

#: The largest seed, and the widest integers the library takes.
U64 = 2**64 - 1
I64 = 2**63 - 1


def path(p: Any, name: str) -> Optional[str]:
    """A path as a string, else TypeError naming it."""
    if p is None:
        return None
    try:
        return os.fspath(p)
    except TypeError:
        raise TypeError(f"{name} {p!r}: must be a path") from None


def whole(name: str, value: Any, lo: int, hi: int) -> Any:
    """`value` as an int in lo..=hi, else ValueError (TypeError for no integer) naming it, as
    the library's checks do."""
    if value is None:
        return None
    try:
        value = operator.index(value)
    except TypeError:
        raise TypeError(f"{name} {value!r}: must be an integer") from None
    if not lo <= value <= hi:
        raise ValueError(f"{name} {value}: must be {lo} to {hi}")
    return value


def positions(name: str, positions: Iterable[int]) -> list[int]:
    """Starting positions as a list of ints (their range is the library's check)."""
    try:
        values = list(positions)
    except TypeError:
        raise TypeError(f"{name} {positions!r}: must be a list of starting positions") from None
    for i, p in enumerate(values):
        values[i] = whole(f"{name}[{i}]", p, -I64 - 1, I64)
    return values
