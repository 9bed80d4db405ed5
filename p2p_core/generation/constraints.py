"""The constraints a generator works under: the :class:`GenerationConstraints` protocol."""

from __future__ import annotations

from dataclasses import dataclass, field

from p2p_core.bricks import DEFAULT_INVENTORY, Inventory, WorldSize
from p2p_core.protocols import Sequencer, StabilityChecker


@dataclass(frozen=True)
class Constraints:
    """Inventory, world and the injected stability checker (any ``p2p.stability`` plugin).

    Implements :class:`p2p_core.protocols.GenerationConstraints`. The checker is injected,
    never imported, so a generator works with whichever solver the config names. So is the
    sequencer (None: the config has none): a generator that is handed one checks each
    design's build order while making it.
    """

    stability: StabilityChecker
    inventory: Inventory = DEFAULT_INVENTORY
    world: WorldSize = field(default_factory=WorldSize)
    sequencer: Sequencer | None = None
    # False: make the design without its build-order check this time (the heads' shared
    # check budget is spent and another head has an order: see Stages.generate)
    check_build_order: bool = True
