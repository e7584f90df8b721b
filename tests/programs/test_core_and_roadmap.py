"""MOST_SIMILAR, the roadmap's shortest path, and planning past body-only behaviors."""

import numpy as np
import pytest

from repertoire.programs.actions import Status, Tick
from repertoire.programs.mobile_actions import roadmap, roadmap_route
from repertoire.programs.registry import primitive_class


def tick(inputs):
    return Tick(None, None, inputs, 0.0, 0.02, np.random.default_rng(0))


@pytest.mark.parametrize(
    ("a", "b", "label", "first"),
    [(0.8, 0.3, "open", True), (0.2, 0.7, "closed", False), (0.5, 0.5, "open", True)],
)
def test_most_similar_names_the_higher_score_and_ties_go_to_the_first(a, b, label, first):
    node = primitive_class("MOST_SIMILAR")()
    step = node.tick(tick({"a": a, "b": b, "label_a": "open", "label_b": "closed"}))
    assert step.status is Status.SUCCESS
    assert step.outputs["label"] == label and step.outputs["first"] is first
    assert step.outputs["margin"] == pytest.approx(a - b)


def test_the_route_takes_the_shortcut_where_a_drive_crossed_itself():
    # a drive that goes east 4 m, loops north and comes back west past its start, then east
    # again to the place: the roadmap joins the nodes that pass near each other
    legs = [
        np.column_stack([np.linspace(0, 4, 41), np.zeros(41)]),
        np.column_stack([np.full(21, 4.0), np.linspace(0, 2, 21)]),
        np.column_stack([np.linspace(4, 0, 41), np.full(41, 2.0)]),
        np.column_stack([np.zeros(11), np.linspace(2, 1, 11)]),
        np.column_stack([np.linspace(0, 6, 61), np.full(61, 1.0)]),
    ]
    poses = np.column_stack([np.vstack(legs), np.zeros(sum(len(x) for x in legs))])
    nodes = roadmap(poses, 0.75)
    route = roadmap_route(nodes, np.array([0.1, 0.0]), link=1.2)
    driven = float(np.hypot(*np.diff(nodes, axis=0).T).sum())
    taken = float(np.hypot(*np.diff(route, axis=0).T).sum())
    assert np.allclose(route[-1], nodes[-1])  # it ends at the place
    assert taken < 0.5 * driven  # not the whole loop again
    assert np.hypot(*(route[0] - [0.1, 0.0])) < 0.75  # from the node nearest to the robot


def test_a_route_from_the_place_itself_is_just_the_place():
    nodes = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    route = roadmap_route(nodes, np.array([2.1, 0.0]), link=0.5)
    assert np.allclose(route, [[2.0, 0.0]])


def test_planning_ignores_behaviors_without_effects(tmp_path):
    from repertoire import program_api as api
    from repertoire.programs.database import Behavior
    from repertoire.programs.strips import Signature

    db = api.load_database("examples/programs/kitchen.xml")
    db.add(Behavior(Signature("LOOK_AROUND")))  # a body-only behavior: no precondition or effect
    result = api.plan(db, state="(at office)", goal="(poured)")
    assert result.valid and "LOOK_AROUND" not in [s[0] for s in result.steps]


def test_the_manipulators_base_turns_away_from_what_its_laser_sees_near():
    from repertoire.programs.mobile_actions import _laser_avoid
    from repertoire.world.manipulator.laser import laser_angles

    class Robot:
        def __init__(self, near_side):
            angles = laser_angles(181)
            self.ranges = np.full(181, 8.0)
            self.ranges[(angles > 0.3) & (angles < 0.9) if near_side == "left" else []] = 0.3

        def laser(self):
            return self.ranges

    push = _laser_avoid(Robot("left"), distance=0.6)
    assert push[1] < 0 and np.linalg.norm(push) > 0.5  # obstacle ahead-left: go right
    assert np.allclose(_laser_avoid(Robot("none"), distance=0.6), 0.0)  # nothing near
