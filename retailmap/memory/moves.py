"""Products moved: a confirmed product slot where the latest run sees another product that left its own place.

A move is **confirmed** only when the run corroborates it at the place the product left: the replaced product
is seen there now (an ``exchange``: two reads that agree). A product seen at another's place without that is a
**possible** move (evidence ``emptied`` when the place it left is a gap, else ``none``), listed apart and not
counted as a change: the recognizer often reads one moved facing as a product of its new neighbours' family,
and such a read looks exactly like a move; a gap does not confirm it, since a facing missed by the latest run
is also a (false) gap. Two reads agree only if they tell the products apart: when both objects rate the
other product about as likely as their own (margins under ``min_margin``: seed 46's unchanged store read two
facings of a three-pack lookalike family at 0.35 / 0.33 / 0.32, each naming the other's product), no move is
reported; every true exchange of seeds 21-46 had one read at least 0.13 ahead.
:func:`retailmap.memory.changes.compare` calls :func:`find_moves`.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass

from .confidence import Slot, StoreState
from .diff import DepartmentChange
from .gaps import _in_changed
from .run_docs import ObjectRecord

#: What the latest run saw at the place a moved product left (:class:`ProductMove`).
MOVE_EVIDENCE = ("exchange", "emptied", "none")


@dataclass(frozen=True, slots=True)
class ProductMove:
    """``product_id`` now at ``to`` (where the store had ``replaced_id``); ``origin`` the slot it left.

    ``evidence`` is what the run saw at ``origin``: ``exchange`` (the replaced product), ``emptied`` (a gap) or
    ``none`` (``origin`` is then its nearest slot not seen with it); only an exchange is ``confirmed``.
    """

    product_id: str
    to: ObjectRecord
    replaced_id: str
    origin: Slot | None
    evidence: str = "none"

    @property
    def confirmed(self) -> bool:
        """Whether the run corroborates the move where the product came from (an exchange)."""
        return self.evidence == "exchange"


def _nearest(slots: list[Slot], o: ObjectRecord) -> Slot | None:
    def dist(s: Slot) -> float:
        return math.hypot(s.position[0] - o.position[0], s.position[1] - o.position[1])

    return min(slots, key=dist) if slots else None


def _margin(o: ObjectRecord, other: str) -> float:
    """How much more likely the run found ``o``'s product than ``other`` (from its likely labels)."""
    probs = dict(o.probs)
    return probs.get(o.product_id, o.probability) - probs.get(other, 0.0)


def _moved_far(origin: Slot, to: ObjectRecord, shift: Mapping[int, float], min_m: float) -> bool:
    """Whether ``to`` is another place than ``origin``: another side or level, or over ``min_m`` along it."""
    if (origin.side_id, origin.level) != (to.side_id, to.level):
        return True
    along = (to.start_m + to.end_m) / 2 - shift.get(to.side_id, 0.0) - (origin.start_m + origin.end_m) / 2
    return abs(along) > min_m


def find_moves(
    prior: StoreState,
    matched: Mapping[int, ObjectRecord],
    shift: Mapping[int, float],
    depts: Sequence[DepartmentChange],
    empty: Collection[int],
    *,
    unsure_probability: float,
    min_move_probability: float,
    min_move_m: float,
    min_margin: float = 0.1,
) -> list[ProductMove]:
    """The moves of the run's objects matched to confirmed slots (confirmed and possible).

    Parameters
    ----------
    prior
        The confirmed state.
    matched
        The run's object seen at each confirmed slot (slot id -> object).
    shift
        The run's offset along each side against the confirmed state (metres).
    depts
        The department changes: nothing inside a changed stretch is a move.
    empty
        Slot ids the run reports as gaps (an object matched to one is a phantom over the bare back: no move).
    unsure_probability, min_move_probability, min_move_m
        As in :class:`retailmap.memory.changes.ChangeParams`.
    min_margin
        ``ChangeParams.min_exchange_margin``: an exchange needs one of its two reads to prefer its product
        over the one it replaced by at least this probability.

    Returns
    -------
    list of ProductMove
        In slot order.
    """
    by_product: dict[str, list[Slot]] = {}
    for s in prior.slots.values():
        by_product.setdefault(s.product_id, []).append(s)
    moves: list[ProductMove] = []

    def still_there(x: Slot) -> bool:
        seen = matched.get(x.slot)
        return seen is not None and seen.product_id == x.product_id

    for sid, o in sorted(matched.items()):
        s = prior.slots[sid]
        centre = (o.start_m + o.end_m) / 2
        if o.product_id == s.product_id or sid in empty or _in_changed(o.side_id, centre, depts):
            continue  # a gap's frames show the shelf back: the object read there is a phantom, not a move
        # the places the store had this product and where the run does not see it now; a product still seen
        # at all its places has not moved (this object is a misrecognized neighbour)
        left = [x for x in by_product.get(o.product_id, []) if x.slot != sid and not still_there(x)]
        exchange = [x for x in left if x.slot in matched and matched[x.slot].product_id == s.product_id]
        emptied = [x for x in left if x.slot in empty]
        evidence = "exchange" if exchange else "emptied" if emptied else "none"
        # an exchange is two reads that agree, each may be unsure; any other move rests on one read, which
        # must be sure and must not look like the product it replaced
        likely = {pid for pid, pr in o.probs if pr >= 0.1}
        if evidence == "exchange":
            if o.probability < unsure_probability:
                continue
            if max(_margin(o, s.product_id), *(_margin(matched[x.slot], o.product_id) for x in exchange)) < min_margin:
                continue  # both reads tie the two products (a lookalike family read twice): nothing agrees
        elif o.probability < min_move_probability or s.product_id in likely:
            continue
        origin = _nearest(exchange or emptied or left, o)
        if origin is not None and _moved_far(origin, o, shift, min_move_m):
            moves.append(ProductMove(o.product_id, o, s.product_id, origin, evidence))
    return moves
