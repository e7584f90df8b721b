"""Built-in worlds build, their starts and goals make sense, their shapes are what they claim;
maps without a start get a deterministic one."""

from __future__ import annotations

import time

import numpy as np
import pytest

from repertoire.errors import PoseError, UnknownNameError
from repertoire.world.grid import OccupancyGrid
from repertoire.world.worlds import WORLDS, Target, World, describe_worlds, load_world, world_names

ROBOT_CLEARANCE = 0.3  # [m] a Pioneer 3DX swing radius (0.26 m) plus a little


def free_runs(grid: OccupancyGrid, x: float, y0: float, y1: float) -> list[tuple[float, float]]:
    """The free stretches (y_from, y_to) of the vertical line at x between y0 and y1."""
    ys = np.arange(y0, y1, grid.resolution / 4)
    free = grid.is_free(np.column_stack((np.full_like(ys, x), ys))).astype(int)
    edges = np.flatnonzero(np.diff(np.concatenate(([0], free, [0]))))
    return [(ys[a], ys[b - 1]) for a, b in zip(edges[::2], edges[1::2])]


def test_world_names_and_descriptions():
    names = world_names()
    assert {"corridor-floor", "two-corridors", "t-junction"} <= set(names)
    described = describe_worlds()
    assert [name for name, _, _ in described] == names
    for _, description, size in described:
        assert description.endswith(".") and description.count(". ") == 0
        assert size.endswith(" m") and " x " in size


@pytest.mark.parametrize("name", sorted(WORLDS))
def test_built_in_world_is_usable(name):
    started = time.perf_counter()
    world = WORLDS[name]()
    assert time.perf_counter() - started < 0.5
    assert world.name == name and world.source == "built-in" and world.description
    assert world.grid.resolution == 0.05
    assert world.start is not None and world.start.shape == (3,)
    assert world.grid.clearance(world.start[:2]) >= 0.35
    for target in world.targets:
        assert world.grid.is_free([target.x, target.y])
        assert world.grid.reachable(world.start[:2], (target.x, target.y), ROBOT_CLEARANCE)


@pytest.mark.parametrize("name", sorted(WORLDS))
def test_start_faces_open_space(name):
    world = load_world(name)
    x, y, theta = world.start
    assert world.grid.raycast([x, y], theta, 8.0) > 2.0


def test_load_world_returns_independent_copies():
    first = load_world("two-corridors")
    before = first.grid.raycast(first.start[:2], 0.0, 8.0)
    other = load_world("two-corridors")
    first.grid.fill_rect(0.0, 0.0, 20.0, 10.0)
    assert first.grid.raycast(first.start[:2], 0.0, 8.0) == 0.0
    assert other.grid.raycast(other.start[:2], 0.0, 8.0) == before
    first.start[0] = -1.0
    first.targets.clear()
    second = load_world("two-corridors")
    assert second.grid.is_free(second.start[:2]) and second.start[0] == 2.0 and second.targets


def test_corridor_floor_is_a_building_floor_with_a_loop_rooms_and_t_junctions():
    world = load_world("corridor-floor")
    grid = world.grid
    xmin, ymin, xmax, ymax = grid.bounds
    assert 35 <= xmax - xmin <= 45 and 20 <= ymax - ymin <= 30
    # the corridor loop is about 2 m wide on all four sides
    for x, y, vertical in (
        (12.0, 6.0, True),
        (12.0, 19.0, True),
        (6.0, 11.0, False),
        (34.0, 12.5, False),
    ):
        angles = [np.pi / 2, -np.pi / 2] if vertical else [0.0, np.pi]
        assert grid.raycast([x, y], angles, 10.0).sum() == pytest.approx(2.0, abs=0.06)
    # around the loop: start and goal are connected both ways round the central block
    assert grid.reachable(world.start[:2], (20.0, 19.0), ROBOT_CLEARANCE)
    assert grid.reachable((20.0, 6.0), (34.0, 12.5), ROBOT_CLEARANCE)
    # a T-junction: the cross corridor meets the south corridor, which runs on both ways
    left, right, up, down = grid.raycast([20.0, 6.0], [np.pi, 0.0, np.pi / 2, -np.pi / 2], 20.0)
    assert left > 8 and right > 8 and up > 8 and down < 1.5
    # rooms with 1 m doors open onto the corridors
    doors = free_runs(grid, 4.9, 5.0, 20.0)  # the west offices' doors
    assert len(doors) == 3 and all(0.9 <= b - a <= 1.05 for a, b in doors)
    for room in ((2.5, 7.5), (12.5, 2.5), (12.5, 22.5), (37.5, 12.5), (10.0, 10.0), (27.0, 10.0)):
        assert grid.is_free(room) and grid.reachable(world.start[:2], room, ROBOT_CLEARANCE), room


def test_two_corridors_has_a_narrow_upper_and_a_wide_lower_corridor():
    world = load_world("two-corridors")
    grid = world.grid
    for x in (7.0, 10.0, 13.0):
        runs = free_runs(grid, x, 0.0, 10.0)
        assert len(runs) == 2
        (lower_from, lower_to), (upper_from, upper_to) = runs
        assert upper_from > lower_to
        assert upper_to - upper_from == pytest.approx(1.5, abs=0.06)
        assert lower_to - lower_from == pytest.approx(3.0, abs=0.06)
    # the two corridors are two separate ways from the west hall to the east hall
    sealed = grid.copy().fill_rect(9.0, 5.0, 9.2, 10.0)  # block the upper corridor
    assert sealed.reachable(world.start[:2], (18.0, 5.0), ROBOT_CLEARANCE)
    sealed = grid.copy().fill_rect(9.0, 0.0, 9.2, 5.0)  # block the lower corridor
    assert sealed.reachable(world.start[:2], (18.0, 5.0), ROBOT_CLEARANCE)
    assert world.start[0] < 4.5 and world.targets[0].x > 15.5
    assert np.cos(world.start[2]) > 0.9  # heading east


def test_t_junction_is_a_t_with_branches_of_different_length():
    world = load_world("t-junction")
    grid = world.grid
    x, y, theta = world.start
    assert theta == pytest.approx(np.pi / 2)
    stem_up = grid.raycast([x, y], np.pi / 2, 20.0)
    assert 7.0 <= stem_up <= 9.5
    centre = np.array([x, y + stem_up - 1.0])  # the middle of the crossing
    left, right, up, down = grid.raycast(centre, [np.pi, 0.0, np.pi / 2, -np.pi / 2], 30.0)
    assert up < 1.5
    assert down > 6.0
    assert left > 4.0 and right > 4.0
    assert abs(right - left) > 2.0  # one side has more open space
    # both corridors are 2 m wide
    assert grid.raycast([x, y + 3.0], [0.0, np.pi], 10.0).sum() == pytest.approx(2.0, abs=0.06)
    across = grid.raycast(centre - [3.0, 0.0], [np.pi / 2, -np.pi / 2], 10.0)
    assert across.sum() == pytest.approx(2.0, abs=0.06)
    assert world.targets == []


def test_with_goal_copies_the_world_with_one_target():
    world = load_world("t-junction")
    goal = world.with_goal(3.0, 9.2, color="red")
    assert goal.targets == [Target(3.0, 9.2, "red")]
    assert world.targets == []
    assert goal.grid is not world.grid and goal.name == world.name


@pytest.mark.parametrize(("x", "y", "problem"), [(50.0, 5.0, "outside"), (5.0, 5.0, "obstacle")])
def test_with_goal_rejects_goals_off_the_map_or_in_walls(x, y, problem):
    with pytest.raises(PoseError, match=problem) as caught:
        load_world("t-junction").with_goal(x, y)
    assert "\n" not in str(caught.value) and "pick" in str(caught.value)


def test_load_world_from_a_map_yaml(tmp_path):
    grid = OccupancyGrid.blank(3.0, 2.0).fill_rect(1.0, 0.0, 1.2, 1.0)
    path = grid.save(tmp_path / "lab.yaml")
    world = load_world(str(path))
    assert isinstance(world, World)
    assert world.name == "lab" and world.source == str(path)
    assert world.targets == [] and world.start is None
    np.testing.assert_array_equal(world.grid.occupied, grid.occupied)


def test_load_world_from_a_shared_map(shared_maps):
    world = load_world(str(shared_maps / "lse_arena" / "lse_arena.yaml"))
    assert world.name == "lse_arena" and world.grid.shape == (60, 80)


@pytest.mark.parametrize("name", ["corridor", "maps/missing.yaml", "README"])
def test_unknown_world_names_list_the_choices(tmp_path, monkeypatch, name):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "README").write_text("not a map")
    with pytest.raises(UnknownNameError) as caught:
        load_world(name)
    message = str(caught.value)
    assert "\n" not in message and name in message
    assert all(built_in in message for built_in in world_names())
    if name == "corridor":
        assert "YAML" in message


# -- start poses -----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(WORLDS))
def test_a_built_in_world_starts_at_its_declared_start(name):
    world = load_world(name)
    np.testing.assert_array_equal(world.start_pose(), world.start)
    world.start_pose()[0] = -1.0  # a copy, not the world's own
    assert world.start[0] != -1.0


def test_a_map_without_a_start_starts_in_its_widest_space_facing_its_longest_ray(tmp_path):
    # A 6 x 4 m hall with a 2 x 2 m block in its lower right: the widest space is left of it.
    grid = OccupancyGrid.blank(6.0, 4.0).fill_rect(4.0, 0.0, 6.0, 2.0)
    world = load_world(str(grid.save(tmp_path / "hall.yaml")))
    assert world.start is None
    pose = world.start_pose()
    centres = np.stack(
        np.meshgrid(np.arange(120) * 0.05 + 0.025, np.arange(80) * 0.05 + 0.025), axis=-1
    )
    assert world.grid.clearance(pose[:2]) == world.grid.clearance(centres).max()
    rays = world.grid.raycast(pose[:2], np.radians(np.arange(-179.0, 181.0)), 10.0)
    assert world.grid.raycast(pose[:2], pose[2], 10.0) == rays.max()
    assert -np.pi < pose[2] <= np.pi
    np.testing.assert_array_equal(load_world(str(tmp_path / "hall.yaml")).start_pose(), pose)


def test_the_default_start_follows_edits_to_the_grid():
    world = World("hall", OccupancyGrid.blank(6.0, 4.0))
    before = world.start_pose()
    assert world.start_pose() is not before and np.array_equal(world.start_pose(), before)
    world.grid.fill_circle(before[0], before[1], 0.5)  # a pillar where it stood
    after = world.start_pose()
    assert world.grid.is_free(after[:2]) and not np.array_equal(after, before)


def test_a_map_with_no_free_cell_has_no_start():
    world = World("rock", OccupancyGrid.blank(2.0, 2.0).fill_rect(0.0, 0.0, 2.0, 2.0))
    with pytest.raises(PoseError, match="no free cell"):
        world.start_pose()


def test_shared_maps_default_starts_are_free_and_deterministic(shared_maps):
    from repertoire.world.mobile import DiffDriveRobot

    yamls = sorted(shared_maps.glob("*/*.yaml"))
    assert yamls, "../shared/data/maps holds no map YAML; the shared data is incomplete"
    for yaml in yamls:
        world = load_world(str(yaml))
        pose = world.start_pose()
        assert world.start is None, yaml.name
        assert world.grid.clearance(pose[:2]) >= ROBOT_CLEARANCE, yaml.name
        np.testing.assert_array_equal(load_world(str(yaml)).start_pose(), pose)
        obs = DiffDriveRobot(world, sensor_noise=0.0).reset(0)  # starts there, collision-free
        np.testing.assert_allclose(obs.pose, pose, rtol=0.0, atol=1e-12)
        assert obs.laser.max() > 2.0, yaml.name  # it faces open space
