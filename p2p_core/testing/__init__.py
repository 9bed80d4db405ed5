"""Test support for plugin authors: a conformance suite per stage and fakes.

A plugin's own tests subclass the suite of its stage and provide a fixture::

    from p2p_core.testing.conformance import StabilityConformance

    class TestMySolver(StabilityConformance):
        @pytest.fixture
        def checker(self):
            return MySolver(MySolver.Params())

Every stage has its suite: :data:`p2p_core.testing.suites.SUITES` maps each stage name of
:data:`p2p_core.registry.GROUPS` to it (``StabilityConformance`` in :mod:`.conformance`,
``RendererConformance`` in :mod:`.renderers`, the design stages' in :mod:`.design_stages`,
the robot stages' in :mod:`.robot_stages`, ``TrainerConformance`` in :mod:`.trainers`). The
rules they check are plain functions too (:mod:`.invariants`), to call on any answer of a
plugin; ``docs/plugins.md`` lists them.

Fakes (:mod:`p2p_core.testing.fakes`) stand in for expensive stages in fast tests of
everything around them.
"""
