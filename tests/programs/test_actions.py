"""Action primitives: the framework's bookkeeping around the user's hooks, and plug-ins."""

from typing import ClassVar

import pytest

from repertoire.programs import registry
from repertoire.programs.actions import ActionPrimitive, Status, Step, Tick
from repertoire.programs.ports import Port, PortError
from repertoire.programs.registry import primitive_class, primitives, register_primitive


def tick(inputs=None, elapsed=0.0):
    import numpy as np

    return Tick(None, None, inputs or {}, elapsed, 0.1, np.random.default_rng(0))


class Counter(ActionPrimitive):
    """Test: succeeds on its third tick with the count."""

    name: ClassVar[str] = "TEST_ACTIONS_COUNTER"
    outputs: ClassVar[tuple[Port, ...]] = (Port("count", "Number"),)

    def reset(self):
        self.n = 0

    def run(self, t):
        self.n += 1
        if self.n < 3:
            return Step(Status.RUNNING)
        return Step(Status.SUCCESS, outputs={"count": float(self.n)})


def test_reset_runs_on_the_first_tick_and_outputs_are_kept_on_success():
    c = Counter()
    assert [c.tick(tick()).status for _ in range(3)] == [Status.RUNNING] * 2 + [Status.SUCCESS]
    assert c.results == {"count": 3.0}
    c.start()
    assert c.tick(tick()).status is Status.RUNNING  # reset again


def test_an_output_of_the_wrong_type_or_missing_is_a_failure():
    class Liar(Counter):
        name = "TEST_ACTIONS_LIAR"

        def run(self, t):
            return Step(Status.SUCCESS, outputs={"count": "three"})

    step = Liar().tick(tick())
    assert step.status is Status.FAILURE and "count is not a Number" in step.message


def test_a_running_node_fails_after_its_timeout():
    c = Counter()
    c.tick(tick())
    assert c.tick(tick(elapsed=1e9)).status is Status.FAILURE


def test_an_untrained_trainable_primitive_asks_for_a_demonstration():
    move = primitive_class("MOVE_TO")()
    assert not move.trained
    assert move.tick(tick()).status is Status.NEEDS_DEMONSTRATION
    assert primitive_class("CLOSE_GRIPPER")().trained  # needs no training


def test_unknown_names_and_doubled_ports_are_refused():
    from repertoire.errors import UnknownNameError

    with pytest.raises(UnknownNameError, match="did you mean MOVE_TO"):
        primitive_class("MOVE_T")

    class Twice(ActionPrimitive):
        name = "TEST_ACTIONS_TWICE"
        inputs = (Port("a", "Bool"), Port("a", "Number"))

        def run(self, t):
            return Step(Status.SUCCESS)

    with pytest.raises(PortError, match="declares the input a twice"):
        register_primitive(Twice)


def test_third_party_primitives_plug_in_by_entry_point(monkeypatch):
    class EntryPoint:
        value = "vendor.primitives:Beep"

        def load(self):
            class Beep(ActionPrimitive):
                """A vendor's beep."""

                name = "VENDOR_BEEP"

                def run(self, t):
                    return Step(Status.SUCCESS)

            return Beep

    class Broken(EntryPoint):
        value = "vendor.broken:Nope"

        def load(self):
            raise ImportError("no module named vendor.broken")

    monkeypatch.setattr(registry, "_ENTRY_POINTS_LOADED", False)
    monkeypatch.setattr(registry.metadata, "entry_points", lambda group: [EntryPoint(), Broken()])
    assert "VENDOR_BEEP" in primitives()  # the broken plug-in is logged, not fatal
    assert primitive_class("VENDOR_BEEP").describe()["doc"] == "A vendor's beep."
