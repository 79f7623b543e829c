"""Entries: the named scalars a section's arrays are made of, and the dotted keys that move them.

Every scalar the model's arrays are built from (a drive's period, a link's length, a field's
amplitude) is an entry, by name ('period', 'length[0]', ...). A differentiable parameter key
is a direction in entry space: the entries it moves together (a number given for every link
moves every link's). The drive kinds, the load kinds and the model's assembly
(``model.system``) name theirs with it.
"""

from __future__ import annotations

from typing import NamedTuple


class Entries(NamedTuple):
    """The scalars a section's arrays are made of, and the keys that move them."""

    values: dict[str, float]  #: entry (e.g. 'period', 'd[0]') -> value
    keys: dict[str, tuple[str, ...]]  #: differentiable dotted key -> the entries it moves
