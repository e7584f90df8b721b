"""The driving styles: tours are safe in any map, and each shows its hidden style.

Each test drives the real simulated Pioneer 3DX at 10 Hz from the world's start.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from repertoire.world.worlds import load_world

STYLES = ("keep-right", "keep-left", "center", "slalom")


def lateral_offsets(run) -> np.ndarray:
    """Signed offset from the corridor centre line (+ left) at poses in straight corridor stretches.

    The built-in worlds are axis-aligned, so the corridor runs along the axis nearest the robot's
    heading. Rays across it give the free width; a pose counts when that width is a corridor's
    (under 3.3 m) and is the same 0.6 m ahead and behind (no door, no junction).
    """
    grid = run.world.grid
    axis = np.round(run.poses[:, 2] / (math.pi / 2)) * (math.pi / 2)
    along = np.stack((np.cos(axis), np.sin(axis)), axis=1)
    widths, offsets = [], None
    for shift in (0.0, 0.6, -0.6):
        at = run.poses[:, :2] + shift * along
        left = grid.raycast(at, axis + math.pi / 2, 5.0)
        right = grid.raycast(at, axis - math.pi / 2, 5.0)
        widths.append(left + right)
        if offsets is None:
            offsets = (right - left) / 2
    widths = np.array(widths)
    straight = (widths[0] < 3.3) & (np.ptp(widths, axis=0) < 0.1)
    return offsets[straight]


def sign_changes(values: np.ndarray, deadband: float = 0.1) -> int:
    """Sign changes of ``values``, ignoring wiggles within +-deadband of zero."""
    signs = np.sign(values[np.abs(values) > deadband])
    return int(np.count_nonzero(np.diff(signs)))


# -- safety and coverage ---------------------------------------------------------------------------
@pytest.mark.parametrize("world_name", ["corridor-floor", "two-corridors"])
@pytest.mark.parametrize("style", STYLES)
def test_tours_are_collision_free_and_cover_ground(tour, world_name: str, style: str) -> None:
    run = tour(world_name, style)
    assert run.collisions == 0
    # Cruise is 0.4 m/s, so 150 s allow at most 60 m; turns and doors cost some of it.
    assert run.distance > 35.0
    span = np.ptp(run.poses[:, :2], axis=0)
    assert math.hypot(*span) > 10.0  # it goes places rather than shuttling on the spot


@pytest.mark.parametrize("style", STYLES)
def test_tours_a_real_ros_map_without_collision(drive, style: str, shared_maps) -> None:
    world = load_world(str(shared_maps / "willow_garage" / "willow-full-0.05.yaml"))
    run = drive(world, style, 1000, seed=3, noise=0.01, start="random")
    assert run.collisions == 0
    assert run.distance > 20.0


def test_heavy_sensor_noise_does_not_break_a_teacher(drive, without_goal) -> None:
    run = drive(without_goal("two-corridors"), "keep-left", 600, seed=1, noise=0.05)
    assert run.collisions == 0
    assert run.distance > 15.0


# -- style -----------------------------------------------------------------------------------------
def test_keep_right_drives_right_of_centre_and_keep_left_left(tour) -> None:
    for style, sign in (("keep-right", -1.0), ("keep-left", 1.0)):
        offsets = np.concatenate(
            [lateral_offsets(tour(w, style)) for w in ("corridor-floor", "two-corridors")]
        )
        assert len(offsets) > 300, style
        assert sign * np.median(offsets) > 0.15, style
        assert np.mean(sign * offsets > 0.0) > 0.85, style


def test_center_keeps_to_the_middle(tour) -> None:
    offsets = np.concatenate(
        [lateral_offsets(tour(w, "center")) for w in ("corridor-floor", "two-corridors")]
    )
    assert len(offsets) > 300
    assert np.median(np.abs(offsets)) < 0.12


def test_slalom_weaves_across_the_centre_line(tour) -> None:
    for world_name in ("corridor-floor", "two-corridors"):
        offsets = lateral_offsets(tour(world_name, "slalom"))
        assert sign_changes(offsets) >= 6, world_name
        assert np.percentile(np.abs(offsets), 75) > 0.2, world_name


@pytest.mark.parametrize("style, side", [("keep-right", 1.0), ("keep-left", -1.0)])
def test_wall_followers_turn_onto_their_side_at_a_t_junction(
    drive, sideways, style: str, side: float
) -> None:
    world = load_world("t-junction")
    turned = 0
    for seed in range(10):
        jitter = np.random.default_rng(seed).uniform([-0.15, -0.1, -0.08], [0.15, 0.1, 0.08])
        run = drive(world, style, 320, seed=seed, start=world.start + jitter, until=1.5)
        assert run.collisions == 0
        turned += side * sideways(world.start, run.poses[-1]) > 1.5
    assert turned >= 9


def test_center_takes_either_branch_without_collision(drive, sideways) -> None:
    world = load_world("t-junction")
    for seed in range(3):
        run = drive(world, "center", 320, seed=seed, noise=0.0, until=1.6)
        assert run.collisions == 0
        assert abs(sideways(world.start, run.poses[-1])) > 1.5
