"""Built-in worlds drawn in code, and ``load_world``, which also opens any ROS map YAML.

    >>> world = load_world("two-corridors")
    >>> world.start, world.targets                     # (x, y, theta) and the green goal marker
    >>> world.grid.raycast(world.start[:2], [0.0], 8.0)
    >>> office = load_world("maps/office.yaml").with_goal(3.0, 4.5)
    >>> office.start is None, office.start_pose()      # no declared start: the default below

Every built-in world is 0.05 m/cell with 0.2 m walls, sized for a Pioneer 3DX (0.455 x 0.381 m,
swing radius about 0.26 m): corridors are 1.5-3 m wide and doors 1 m. Each is drawn by starting
from solid rock and carving free space, so the rectangles below are the rooms and corridors.

**Start poses.** A run starts at ``World.start_pose()`` unless told otherwise. Every built-in
world declares its ``start``. A world without one (a ROS map YAML) starts at
``default_start(grid)``: the centre of the free cell with the most clearance (the middle of
the widest open space; ties go to the lowest row, then the lowest column), heading along the
longest free ray from there (rays every degree, ties to the first counter-clockwise from
-179 deg). It depends on the map alone, so every run on that map starts alike; it is computed
once per world and grid contents, from the grid's vectorised clearance and raycast.
"""

from __future__ import annotations

import dataclasses
import functools
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from repertoire.errors import MapError, PoseError, UnknownNameError
from repertoire.validation import check_input
from repertoire.world.grid import OccupancyGrid

_RESOLUTION = 0.05
_DOOR = 1.0
_START_RAYS = np.radians(np.arange(-179.0, 181.0, 1.0))  # headings tried by default_start
_CELLS_PER_BLOCK = 1 << 20  # cells default_start looks at at once


@dataclass(frozen=True)
class Target:
    """A coloured goal marker the camera sees; it is not an obstacle."""

    x: float
    y: float
    color: str = "green"
    radius: float = 0.15  # metres


@dataclass(eq=False)
class World:
    """A map plus what a run needs: goal markers, a default start pose and where it came from."""

    name: str
    grid: OccupancyGrid
    targets: list[Target] = field(default_factory=list)
    start: np.ndarray | None = None  # declared start pose (x, y, theta), None if none
    description: str = ""
    source: str = "built-in"  # "built-in" or the map YAML path
    # default_start(grid) and the blocked-cell array it was computed on (a new one after edits)
    _default: tuple[np.ndarray, np.ndarray] | None = field(default=None, init=False, repr=False)

    def start_pose(self) -> np.ndarray:
        """Where a run starts unless told otherwise: ``start``, else ``default_start(grid)``.

        The default is computed once and kept until the grid is drawn on.
        """
        if self.start is not None:
            return np.array(self.start, dtype=float)
        blocked = self.grid.blocked
        if self._default is None or self._default[0] is not blocked:
            self._default = (blocked, default_start(self.grid))
        return self._default[1].copy()

    def with_goal(self, x: float, y: float, color: str = "green") -> World:
        """A copy of this world whose only target is a ``color`` marker at (x, y)."""
        xmin, ymin, xmax, ymax = self.grid.bounds
        if not (xmin <= x < xmax and ymin <= y < ymax):
            raise PoseError(
                f"goal ({x:g}, {y:g}) is outside world {self.name!r}, which spans x "
                f"{xmin:g}..{xmax:g} m and y {ymin:g}..{ymax:g} m; "
                "pick a point inside it"
            )
        if not self.grid.is_free([x, y]):
            raise PoseError(
                f"goal ({x:g}, {y:g}) lies inside an obstacle of world {self.name!r}; "
                "pick a point in free space"
            )
        return dataclasses.replace(self.copy(), targets=[Target(float(x), float(y), color)])

    def copy(self) -> World:
        """An independent copy (the grid's derived caches are shared until one is drawn on).

        The copy computes its own default start (``start_pose``) when it needs one.
        """
        start = None if self.start is None else np.array(self.start, dtype=float)
        return dataclasses.replace(
            self, grid=self.grid.copy(), targets=list(self.targets), start=start
        )

    @property
    def size(self) -> str:
        """The world's extent for people, e.g. '40 x 25 m'."""
        xmin, ymin, xmax, ymax = self.grid.bounds
        return f"{xmax - xmin:.3g} x {ymax - ymin:.3g} m"


def default_start(grid: OccupancyGrid) -> np.ndarray:
    """The deterministic start pose (x, y, theta) of a map that declares none.

    The centre of the free cell with the most clearance (ties: lowest row, then column), heading
    along the longest free ray from there (one ray a degree; ties: the first from -179 deg).
    """
    rows, cols = grid.shape
    ox, oy, _ = grid.origin
    xs = ox + (np.arange(cols) + 0.5) * grid.resolution
    ys = oy + (np.arange(rows) + 0.5) * grid.resolution
    best, xy = 0.0, None
    block = max(1, _CELLS_PER_BLOCK // cols)  # rows at a time: memory stays small on big maps
    for r0 in range(0, rows, block):
        clearance = grid.clearance(np.stack(np.meshgrid(xs, ys[r0 : r0 + block]), axis=-1))
        k = int(np.argmax(clearance))
        if clearance.flat[k] > best:  # strictly: the earliest row keeps a tie
            best, xy = float(clearance.flat[k]), np.array([xs[k % cols], ys[r0 + k // cols]])
    if xy is None:
        raise PoseError(
            f"map {grid.name or '(unnamed)'} has no free cell to start in; "
            "check its occupied_thresh and free_thresh, or pass a start pose"
        )
    xmin, ymin, xmax, ymax = grid.bounds
    ranges = grid.raycast(xy, _START_RAYS, float(np.hypot(xmax - xmin, ymax - ymin)))
    return np.array([xy[0], xy[1], _START_RAYS[int(np.argmax(ranges))]])


def _rock(name: str, width: float, height: float) -> OccupancyGrid:
    """An all-occupied grid to carve rooms and corridors out of."""
    grid = OccupancyGrid.blank(width, height, _RESOLUTION, name=name)
    return grid.fill_rect(0.0, 0.0, width, height)


def _carve(grid: OccupancyGrid, *rects: tuple[float, float, float, float]) -> None:
    for x0, y0, x1, y1 in rects:
        grid.fill_rect(x0, y0, x1, y1, occupied=False)


def corridor_floor() -> World:
    """A 40 x 25 m office floor like the SEM building (behavior-fusion paper, Fig. 1)."""
    grid = _rock("corridor-floor", 40.0, 25.0)
    # The 2 m corridor loop around the central block, and a cross corridor through the block
    # that meets the loop in a T-junction at (20, 6) and at (20, 19).
    _carve(grid, (5, 5, 35, 7), (5, 18, 35, 20), (5, 5, 7, 20), (33, 5, 35, 20), (19, 7, 21, 18))
    # Offices along the outside; the corner squares stay solid (stairs and shafts).
    for i in range(6):
        x0 = 5.0 + 5.0 * i
        door = x0 + (1.0 if i % 2 == 0 else 3.0)
        _carve(grid, (x0 + 0.1, 0.2, x0 + 4.9, 4.8), (door, 4.8, door + _DOOR, 5.0))  # south
        _carve(grid, (x0 + 0.1, 20.2, x0 + 4.9, 24.8), (door, 20.0, door + _DOOR, 20.2))  # north
    for y0 in (5.0, 10.0, 15.0):
        _carve(grid, (0.2, y0 + 0.1, 4.8, y0 + 4.9), (4.8, y0 + 2.0, 5.0, y0 + 2.0 + _DOOR))  # west
    _carve(grid, (35.2, 5.1, 39.8, 19.9), (35.0, 7.0, 35.2, 8.0), (35.0, 16.0, 35.2, 17.0))  # lab
    # Rooms inside the central block, opening onto the loop and the cross corridor.
    _carve(
        grid,
        (7.2, 7.2, 12.9, 12.4),
        (9.0, 7.0, 10.0, 7.2),
        (13.1, 7.2, 18.8, 12.4),
        (18.8, 9.0, 19.0, 10.0),
        (7.2, 12.6, 12.9, 17.8),
        (9.5, 17.8, 10.5, 18.0),
        (13.1, 12.6, 18.8, 17.8),
        (15.0, 17.8, 16.0, 18.0),
        (21.2, 7.2, 32.8, 12.4),
        (21.0, 8.5, 21.2, 9.5),
        (32.8, 10.0, 33.0, 11.0),
        (21.2, 12.6, 26.9, 17.8),
        (23.5, 17.8, 24.5, 18.0),
        (27.1, 12.6, 32.8, 17.8),
        (29.5, 17.8, 30.5, 18.0),
    )
    return World(
        "corridor-floor",
        grid,
        [Target(34.0, 12.5)],
        np.array([6.0, 8.0, np.pi / 2]),
        "An office floor: a 2 m corridor loop around a central block, a cross corridor "
        "making two T-junctions, and doored rooms all round; start on the west corridor "
        "heading north, green goal on the east corridor.",
    )


def two_corridors() -> World:
    """The behavior-fusion paper's small world: a narrow and a wide corridor between two halls."""
    grid = _rock("two-corridors", 20.0, 10.0)
    _carve(
        grid,
        (0.2, 0.2, 4.5, 9.8),
        (15.5, 0.2, 19.8, 9.8),  # west and east end halls
        (4.5, 7.0, 15.5, 8.5),  # upper narrow corridor, 1.5 m
        (4.5, 1.0, 15.5, 4.0),
    )  # lower wide corridor, 3 m
    return World(
        "two-corridors",
        grid,
        [Target(18.0, 5.0)],
        np.array([2.0, 5.0, 0.0]),
        "Two end halls joined by an upper 1.5 m and a lower 3 m corridor, so there are "
        "two ways across; start in the west hall heading east, green goal in the east "
        "hall.",
    )


def t_junction() -> World:
    """A T-junction whose right branch is longer and opens into a room: one side has more space."""
    grid = _rock("t-junction", 24.0, 13.0)
    _carve(
        grid,
        (7.0, 0.2, 9.0, 8.2),  # stem, 2 m wide, 8 m long
        (2.0, 8.2, 18.0, 10.2),  # crossbar: 5 m left, 9 m right
        (18.0, 5.0, 23.8, 12.8),
    )  # room at the end of the right branch
    return World(
        "t-junction",
        grid,
        [],
        np.array([8.0, 1.0, np.pi / 2]),
        "A 2 m stem meeting a 16 m crossbar whose right branch is longer and opens into a "
        "room; start at the foot of the stem heading north, no goal (add one with "
        "with_goal) so the turn taken shows a policy's side preference.",
    )


def t_junction_mirrored() -> World:
    """The t-junction world mirrored left to right: here the left branch is the longer one."""
    grid = _rock("t-junction-mirrored", 24.0, 13.0)
    _carve(
        grid,
        (15.0, 0.2, 17.0, 8.2),  # stem, 2 m wide, 8 m long
        (6.0, 8.2, 22.0, 10.2),  # crossbar: 9 m left, 5 m right
        (0.2, 5.0, 6.0, 12.8),
    )  # room at the end of the left branch
    return World(
        "t-junction-mirrored",
        grid,
        [],
        np.array([16.0, 1.0, np.pi / 2]),
        "The t-junction world mirrored, so the longer branch and its room are on the "
        "left: a right-turning policy has to turn away from the larger open space.",
    )


def goal_corridor() -> World:
    """A straight 2 m corridor passing a room whose wide door shows the goal, for the goal pull."""
    grid = _rock("goal-corridor", 26.0, 10.0)
    _carve(
        grid,
        (0.2, 2.0, 25.8, 4.0),  # corridor, 2 m wide
        (11.0, 4.2, 18.0, 9.8),  # room north of the corridor
        (11.5, 4.0, 14.5, 4.2),
    )  # its 3 m door
    return World(
        "goal-corridor",
        grid,
        [Target(15.0, 6.0)],
        np.array([1.5, 3.0, 0.0]),
        "A straight 2 m corridor heading east past a room with a 3 m door on its left, "
        "the green goal in the room coming into the camera's view through the door about "
        "9 m along: does a wall-keeping robot leave the wall for the goal, as in the "
        "paper, or drive on past.",
    )


def open_room() -> World:
    """A 12 x 10 m hall with four round pillars, for wandering and obstacle avoidance."""
    grid = _rock("open-room", 12.0, 10.0)
    _carve(grid, (0.2, 0.2, 11.8, 9.8))
    for x, y in ((4.0, 3.5), (8.0, 3.5), (4.0, 6.5), (8.0, 6.5)):
        grid.fill_circle(x, y, 0.3)
    return World(
        "open-room",
        grid,
        [Target(10.5, 5.0)],
        np.array([1.5, 5.0, 0.0]),
        "An open 12 x 10 m hall with four round pillars; start at the west wall heading "
        "east, green goal at the east wall.",
    )


WORLDS: dict[str, Callable[[], World]] = {
    "corridor-floor": corridor_floor,
    "two-corridors": two_corridors,
    "t-junction": t_junction,
    "t-junction-mirrored": t_junction_mirrored,
    "goal-corridor": goal_corridor,
    "open-room": open_room,
}


@functools.cache
def _built(name: str) -> World:
    return WORLDS[name]()


def world_names() -> list[str]:
    """Names of the built-in worlds, for help texts and menus."""
    return list(WORLDS)


def describe_worlds() -> list[tuple[str, str, str]]:
    """(name, one-sentence description, size such as '40 x 25 m') of each built-in world."""
    return [(name, _built(name).description, _built(name).size) for name in WORLDS]


def load_world(name_or_path: str | os.PathLike[str]) -> World:
    """A fresh copy of a built-in world, or a world around the ROS map YAML at that path."""
    if isinstance(name_or_path, str) and name_or_path in WORLDS:
        return _built(name_or_path).copy()
    path = Path(name_or_path)
    if path.exists() and not path.is_file():  # a folder, FIFO or device: named as such
        check_input(path, what="map file", error=MapError)
    if path.suffix.lower() in (".yaml", ".yml") and path.is_file():
        grid = OccupancyGrid.from_yaml(path)
        return World(path.stem, grid, [], None, f"ROS map_server map {path.name}", str(path))
    names = ", ".join(WORLDS)
    if path.suffix.lower() in (".yaml", ".yml"):
        raise UnknownNameError(
            f"map file {name_or_path} does not exist and is not a built-in "
            f"world ({names}); check the path"
        )
    if path.is_file():
        raise UnknownNameError(
            f"{name_or_path} is not a map YAML; pass the .yaml file that "
            f"names the image, or a built-in world ({names})"
        )
    raise UnknownNameError(
        f"unknown world {name_or_path!r}; use one of {names}, or the path of "
        "a ROS map_server YAML file"
    )
