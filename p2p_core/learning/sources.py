"""The rows of every configured data source, in config order, as one stream.

File sources are read lazily, row by row (a 47k-row data set never sits in memory as raw
rows); synthetic sources build their structures with the configured generator, built
through the registry like any plugin.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from p2p_core import registry
from p2p_core.bricks import Inventory, WorldSize
from p2p_core.config import PluginFilter
from p2p_core.learning.admission import Rejection
from p2p_core.learning.config import DataConfig, FileSource, SyntheticSource
from p2p_core.learning.examples import RawStructure
from p2p_core.learning.readers import expand_paths, read_stabletext2brick
from p2p_core.learning.synthetic import synthetic_structures
from p2p_core.protocols import Sequencer, StabilityChecker

Row = RawStructure | Rejection


@dataclass(frozen=True)
class Constraints:
    """What the synthetic generator must respect (the GenerationConstraints protocol)."""

    inventory: Inventory
    world: WorldSize
    stability: StabilityChecker
    sequencer: Sequencer | None = None  # training structures need no build order


def file_rows(source: FileSource, base_dir: Path) -> Iterator[Row]:
    label = source.name or f"stabletext2brick:{source.path}"
    rows: Iterable[Row] = itertools.chain.from_iterable(
        read_stabletext2brick(path, label) for path in expand_paths(source.path, base_dir))
    yield from itertools.islice(rows, source.limit)


def synthetic_rows(source: SyntheticSource, data: DataConfig, stability: StabilityChecker,
                   plugins: PluginFilter) -> Iterator[Row]:
    generator = registry.create("generator", source.generator.name, source.generator.params,
                                allow=plugins.allow, deny=plugins.deny)
    yield from synthetic_structures(
        generator, Constraints(data.inventory, data.world, stability), count=source.count,
        seed=source.seed, captions_per_structure=source.captions_per_structure,
        categories=source.categories, modifier_rate=source.modifier_rate,
    )


def all_rows(data: DataConfig, base_dir: Path, stability: StabilityChecker,
             plugins: PluginFilter) -> Iterator[Row]:
    """``stability`` is the checker the generator repairs against (admission has its own)."""
    for source in data.sources:
        if isinstance(source, FileSource):
            yield from file_rows(source, base_dir)
        else:
            yield from synthetic_rows(source, data, stability, plugins)
