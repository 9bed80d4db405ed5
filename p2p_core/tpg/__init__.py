"""The temporal plan graph (TPG) of a sequential two-arm motion plan: nodes, task and
collision edges, skipped home visits, transitive reduction, cycle check, critical-path
shortcuts, earliest-start schedule (:func:`build_tpg`), and an independent checker of the
scheduled execution (:mod:`.verify`). numpy/scipy only; collision checks come from an
injected world."""

from p2p_core.tpg.build import TPGOptions, build_tpg
from p2p_core.tpg.home_skip import HomeSkipOptions
from p2p_core.tpg.shortcut import ShortcutOptions

__all__ = ["HomeSkipOptions", "ShortcutOptions", "TPGOptions", "build_tpg"]
