"""OccupancyGrid: map_server loading and saving, drawing, raycasting against exact geometry,
sampling."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from repertoire import __version__
from repertoire.errors import MapError, PoseError
from repertoire.world.grid import OccupancyGrid

CELL_DIAGONAL = 0.05 * np.sqrt(2.0)

# (columns, rows, resolution) of every shared map, as documented in shared/data/maps/SOURCES.md
DOCUMENTED_MAPS = {
    "lse_arena/lse_arena.yaml": (80, 60, 0.05),
    "mit_stata_basement/stata_basement.yaml": (1730, 1300, 0.0504),
    "nav2_depot/depot.yaml": (604, 307, 0.05),
    "nav2_warehouse/warehouse.yaml": (1006, 1674, 0.03),
    "turtlebot3_world/map.yaml": (384, 384, 0.05),
    "willow_garage/willow-full-0.05.yaml": (1165, 945, 0.05),
    "willow_garage/willow-full.yaml": (584, 526, 0.1),
}

PIXELS = [0, 100, 205, 254, 255]


def write_pgm(path: Path, pixels: np.ndarray) -> Path:
    """A binary P5 PGM with a comment line in its header, as GIMP and map_saver write them."""
    rows, cols = pixels.shape
    path.write_bytes(
        b"P5\n# CREATOR: a test\n%d %d\n255\n" % (cols, rows) + pixels.astype(np.uint8).tobytes()
    )
    return path


def write_yaml(path: Path, **overrides: object) -> Path:
    """A map_server YAML beside an image, with the usual keys unless overridden (None drops a
    key)."""
    doc = {
        "image": "map.pgm",
        "resolution": 0.05,
        "origin": [0.0, 0.0, 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    doc.update(overrides)
    path.write_text(yaml.safe_dump({k: v for k, v in doc.items() if v is not None}))
    return path


def states(grid: OccupancyGrid) -> list[str]:
    """The one-row grid's cells as 'occ' / 'free' / 'unk', left to right."""
    return [
        "occ" if o else "unk" if u else "free" for o, u in zip(grid.occupied[0], grid.unknown[0])
    ]


def room(
    x0: float = 1.0, y0: float = 1.0, x1: float = 5.0, y1: float = 5.0, size: float = 6.0
) -> OccupancyGrid:
    """A blank grid, blocked everywhere except the free box [x0, x1] x [y0, y1]."""
    grid = OccupancyGrid.blank(size, size).fill_rect(0, 0, size, size)
    return grid.fill_rect(x0, y0, x1, y1, occupied=False)


# -- loading --------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("negate", "occupied_thresh", "free_thresh", "expected"),
    [
        (0, 0.65, 0.196, ["occ", "unk", "unk", "free", "free"]),  # 205 -> p = 0.19608 > 0.196
        (1, 0.65, 0.196, ["free", "unk", "occ", "occ", "occ"]),
        (0, 0.5, 0.3, ["occ", "occ", "free", "free", "free"]),
        (1, 0.9, 0.5, ["free", "free", "unk", "occ", "occ"]),
    ],
)
def test_pgm_pixels_follow_map_server_thresholds(
    tmp_path, negate, occupied_thresh, free_thresh, expected
):
    write_pgm(tmp_path / "map.pgm", np.array([PIXELS]))
    path = write_yaml(
        tmp_path / "map.yaml",
        negate=negate,
        occupied_thresh=occupied_thresh,
        free_thresh=free_thresh,
    )
    assert states(OccupancyGrid.from_yaml(path)) == expected


@pytest.mark.parametrize("mode", ["L", "RGB", "RGBA", "LA"])
def test_png_in_gray_or_colour_reads_like_the_pgm(tmp_path, mode):
    gray = np.array([PIXELS], dtype=np.uint8)
    Image.fromarray(gray).convert(mode).save(tmp_path / "map.png")
    grid = OccupancyGrid.from_yaml(
        write_yaml(tmp_path / "map.yaml", image="map.png", mode="trinary")
    )
    assert states(grid) == ["occ", "unk", "unk", "free", "free"]


@pytest.mark.parametrize("mode", ["scale", "raw"])
def test_scale_and_raw_modes_use_the_same_thresholds(tmp_path, mode):
    write_pgm(tmp_path / "map.pgm", np.array([PIXELS]))
    assert states(OccupancyGrid.from_yaml(write_yaml(tmp_path / "map.yaml", mode=mode))) == [
        "occ",
        "unk",
        "unk",
        "free",
        "free",
    ]


def test_image_top_row_is_the_highest_y(tmp_path):
    pixels = np.full((3, 4), 254)
    pixels[0, 3] = 0  # top-right pixel of the image
    write_pgm(tmp_path / "map.pgm", pixels)
    grid = OccupancyGrid.from_yaml(
        write_yaml(tmp_path / "map.yaml", resolution=0.5, origin=[-1.0, 2.0, 0.0])
    )
    assert grid.shape == (3, 4)
    assert grid.bounds == (-1.0, 2.0, 1.0, 3.5)
    assert grid.occupied[2, 3] and grid.occupied.sum() == 1
    assert not grid.is_free([0.75, 3.25]) and grid.is_free([0.75, 2.25])
    assert grid.name == "map"


def test_image_path_is_relative_to_the_yaml_folder(tmp_path, monkeypatch):
    (tmp_path / "maps").mkdir()
    write_pgm(tmp_path / "maps" / "map.pgm", np.full((2, 2), 254))
    write_yaml(tmp_path / "maps" / "office.yaml")
    monkeypatch.chdir(tmp_path)
    assert OccupancyGrid.from_yaml("maps/office.yaml").shape == (2, 2)


def test_from_image_without_yaml(tmp_path):
    write_pgm(tmp_path / "plan.pgm", np.array([PIXELS]))
    grid = OccupancyGrid.from_image(tmp_path / "plan.pgm", 0.1, origin=(1.0, 2.0, 0.0))
    assert states(grid) == ["occ", "unk", "unk", "free", "free"]
    assert grid.bounds == pytest.approx((1.0, 2.0, 1.5, 2.1))
    assert grid.name == "plan"


def test_origin_yaw_is_kept_but_ignored_with_a_warning(tmp_path, caplog):
    write_pgm(tmp_path / "map.pgm", np.full((2, 3), 254))
    with caplog.at_level(logging.WARNING, logger="repertoire.world.grid"):
        grid = OccupancyGrid.from_yaml(write_yaml(tmp_path / "map.yaml", origin=[0.0, 0.0, 0.5]))
    assert "yaw" in caplog.text
    assert grid.origin == (0.0, 0.0, 0.5)
    assert grid.bounds == pytest.approx((0.0, 0.0, 0.15, 0.1))


@pytest.mark.parametrize("relative", sorted(DOCUMENTED_MAPS))
def test_every_shared_map_loads_with_its_documented_size(relative, shared_maps):
    cols, rows, resolution = DOCUMENTED_MAPS[relative]
    grid = OccupancyGrid.from_yaml(shared_maps / relative)
    assert grid.shape == (rows, cols)
    assert grid.resolution == resolution
    xmin, ymin, xmax, ymax = grid.bounds
    assert (xmax - xmin, ymax - ymin) == pytest.approx((cols * resolution, rows * resolution))
    assert grid.occupied.any() and (~grid.blocked).any()


def test_every_shared_map_is_listed_here(shared_maps):
    found = {str(p.relative_to(shared_maps)) for p in shared_maps.glob("*/*.yaml")}
    assert found == set(DOCUMENTED_MAPS)


# -- bad input --------------------------------------------------------------------------------
def _bad_yaml(text: str):
    def make(tmp_path: Path) -> Path:
        write_pgm(tmp_path / "map.pgm", np.full((2, 2), 254))
        (tmp_path / "map.yaml").write_text(text)
        return tmp_path / "map.yaml"

    return make


def _bad_value(**overrides: object):
    def make(tmp_path: Path) -> Path:
        write_pgm(tmp_path / "map.pgm", np.full((2, 2), 254))
        return write_yaml(tmp_path / "map.yaml", **overrides)

    return make


def _no_yaml(tmp_path: Path) -> Path:
    return tmp_path / "absent.yaml"


def _folder(tmp_path: Path) -> Path:
    (tmp_path / "maps.yaml").mkdir()
    return tmp_path / "maps.yaml"


def _no_image(tmp_path: Path) -> Path:
    return write_yaml(tmp_path / "map.yaml", image="floor.pgm")


def _unreadable_image(tmp_path: Path) -> Path:
    (tmp_path / "map.pgm").write_text("this is not an image")
    return write_yaml(tmp_path / "map.yaml")


BAD_MAPS = {
    "yaml missing": (_no_yaml, "absent.yaml"),
    "yaml is a folder": (_folder, "folder"),
    "yaml unparseable": (_bad_yaml("image: [map.pgm\nresolution: 0.05\n"), "not valid YAML"),
    "not a mapping": (_bad_yaml("- image\n- resolution\n"), "mapping"),
    "missing key": (_bad_value(resolution=None), "resolution"),
    "image missing": (_no_image, "floor.pgm"),
    "image unreadable": (_unreadable_image, "cannot read map image"),
    "resolution zero": (_bad_value(resolution=0), "resolution"),
    "resolution negative": (_bad_value(resolution=-0.05), "resolution"),
    "resolution text": (_bad_value(resolution="fine"), "resolution"),
    "origin two numbers": (_bad_value(origin=[0.0, 0.0]), "origin"),
    "origin text": (_bad_value(origin=[0.0, "a", 0.0]), "origin"),
    "origin scalar": (_bad_value(origin=0.0), "origin"),
    "negate two": (_bad_value(negate=2), "negate"),
    "occupied above one": (_bad_value(occupied_thresh=1.5), "occupied_thresh"),
    "free below zero": (_bad_value(free_thresh=-0.1), "free_thresh"),
    "free above occupied": (_bad_value(occupied_thresh=0.6, free_thresh=0.7), "free_thresh"),
    "unknown mode": (_bad_value(mode="colour"), "mode"),
}


@pytest.mark.parametrize("case", sorted(BAD_MAPS))
def test_bad_map_input_is_one_line_naming_problem_and_fix(tmp_path, case):
    make, problem = BAD_MAPS[case]
    with pytest.raises(MapError) as caught:
        OccupancyGrid.from_yaml(make(tmp_path))
    message = str(caught.value)
    assert "\n" not in message
    assert problem in message
    fix = message.split("; ", 1)
    assert len(fix) == 2 and fix[1], f"no fix after the problem in: {message}"


def test_image_missing_names_the_path_it_looked_for(tmp_path):
    with pytest.raises(MapError, match="floor.pgm"):
        OccupancyGrid.from_yaml(_no_image(tmp_path))
    with pytest.raises(MapError) as caught:
        OccupancyGrid.from_yaml(_no_image(tmp_path))
    assert str(tmp_path / "floor.pgm") in str(caught.value)


def test_from_image_validates_its_arguments(tmp_path):
    write_pgm(tmp_path / "map.pgm", np.full((2, 2), 254))
    with pytest.raises(MapError, match="resolution"):
        OccupancyGrid.from_image(tmp_path / "map.pgm", -1.0)
    with pytest.raises(MapError, match="does not exist"):
        OccupancyGrid.from_image(tmp_path / "other.pgm", 0.05)


# -- saving -----------------------------------------------------------------------------------
def test_save_then_load_is_exact(tmp_path):
    grid = OccupancyGrid.blank(3.0, 2.0, resolution=0.05, origin=(-1.25, 0.5, 0.0), name="lab")
    grid.fill_rect(0.0, 0.5, 0.2, 2.5).fill_circle(1.0, 1.5, 0.3)
    grid.unknown[:5, :7] = True
    grid.clear_cache()
    written = grid.save(tmp_path / "out" / "lab.yaml")
    assert written == tmp_path / "out" / "lab.yaml"
    assert (tmp_path / "out" / "lab.pgm").is_file()
    back = OccupancyGrid.from_yaml(written)
    np.testing.assert_array_equal(back.occupied, grid.occupied)
    np.testing.assert_array_equal(back.unknown, grid.unknown)
    assert back.resolution == grid.resolution and back.origin == grid.origin
    assert back.name == "lab"


def test_saved_files_are_map_server_trinary_with_provenance(tmp_path):
    grid = OccupancyGrid.blank(0.2, 0.1, resolution=0.05).fill_rect(0.0, 0.05, 0.05, 0.1)
    grid.unknown[0, 3] = True
    grid.save(tmp_path / "tiny.yaml")
    text = (tmp_path / "tiny.yaml").read_text()
    assert text.startswith("#") and __version__ in text.splitlines()[0]
    doc = yaml.safe_load(text)
    assert doc == {
        "image": "tiny.pgm",
        "mode": "trinary",
        "resolution": 0.05,
        "origin": [0.0, 0.0, 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    with Image.open(tmp_path / "tiny.pgm") as image:
        assert image.format == "PPM" and image.mode == "L"
        pixels = np.asarray(image)
    np.testing.assert_array_equal(pixels, [[0, 254, 254, 254], [254, 254, 254, 205]])
    assert __version__.encode() in (tmp_path / "tiny.pgm").read_bytes()[:200]
    assert not list(tmp_path.glob(".*"))  # no temporary files left behind


def test_shared_map_round_trips(tmp_path, shared_maps):
    grid = OccupancyGrid.from_yaml(shared_maps / "turtlebot3_world" / "map.yaml")
    back = OccupancyGrid.from_yaml(grid.save(tmp_path / "copy.yaml"))
    np.testing.assert_array_equal(back.occupied, grid.occupied)
    np.testing.assert_array_equal(back.unknown, grid.unknown)
    assert back.origin == (-10.0, -10.0, 0.0)


# -- drawing and geometry -----------------------------------------------------------------------
def test_blank_and_drawing_in_world_coordinates():
    grid = OccupancyGrid.blank(2.0, 1.0, resolution=0.1, origin=(1.0, -1.0, 0.0))
    assert grid.shape == (10, 20) and not grid.blocked.any()
    assert grid.bounds == pytest.approx((1.0, -1.0, 3.0, 0.0))
    assert grid.fill_rect(1.0, -1.0, 1.5, -0.8) is grid
    assert grid.occupied[:2, :5].all() and grid.occupied.sum() == 10
    grid.fill_rect(1.0, -1.0, 1.2, -0.9, occupied=False)
    assert grid.occupied.sum() == 8
    grid.fill_polygon([(2.0, -1.0), (3.0, -1.0), (3.0, 0.0)])
    assert grid.is_free([2.2, -0.2]) and not grid.is_free([2.8, -0.8])
    grid.fill_circle(1.5, -0.5, 0.2)
    assert not grid.is_free([1.5, -0.5]) and grid.is_free([1.5, -0.2])


def test_cell_of_and_is_free_outside_the_map():
    grid = OccupancyGrid.blank(1.0, 1.0, resolution=0.25, origin=(-0.5, -0.5, 0.0))
    rows, cols = grid.cell_of(np.array([[-0.5, -0.5], [0.49, 0.0], [-0.6, 2.0]]))
    np.testing.assert_array_equal(rows, [0, 2, 10])
    np.testing.assert_array_equal(cols, [0, 3, -1])
    np.testing.assert_array_equal(
        grid.is_free([[0.0, 0.0], [-0.6, 0.0], [0.0, 0.5]]), [True, False, False]
    )
    assert grid.is_free(np.zeros((4, 3, 2))).shape == (4, 3)


def test_drawing_invalidates_cached_sensing():
    grid = OccupancyGrid.blank(4.0, 4.0)
    assert grid.raycast([0.5, 2.0], 0.0, 8.0) == pytest.approx(3.5)
    assert grid.clearance([2.0, 2.0]) > 1.9
    grid.fill_rect(2.0, 0.0, 2.2, 4.0)
    assert grid.raycast([0.5, 2.0], 0.0, 8.0) == pytest.approx(1.5)
    assert grid.clearance([2.5, 2.0]) < 0.5
    assert grid.blocked[40, 40] and not grid.blocked.flags.writeable


def test_copy_is_independent():
    grid = OccupancyGrid.blank(2.0, 2.0)
    grid.raycast([1.0, 1.0], 0.0, 5.0)
    twin = grid.copy().fill_rect(1.5, 0.0, 2.0, 2.0)
    assert twin.raycast([1.0, 1.0], 0.0, 5.0) == pytest.approx(0.5)
    assert grid.raycast([1.0, 1.0], 0.0, 5.0) == pytest.approx(1.0)


# -- raycasting -------------------------------------------------------------------------------
def box_exit(origins: np.ndarray, angles: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Exact distance from points inside the square [lo, hi]^2 to its boundary along each ray."""
    d = np.column_stack((np.cos(angles), np.sin(angles)))
    with np.errstate(divide="ignore"):
        t = np.where(d > 0, (hi - origins) / d, np.where(d < 0, (lo - origins) / d, np.inf))
    return t.min(axis=1)


def box_span(
    origins: np.ndarray, angles: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Exact distances along each ray into and out of the box [lo, hi] (slab method); inf when
    it misses."""
    d = np.column_stack((np.cos(angles), np.sin(angles)))
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (lo - origins) / d, (hi - origins) / d
    near = np.nanmax(np.minimum(t1, t2), axis=1)
    far = np.nanmin(np.maximum(t1, t2), axis=1)
    hit = (near <= far) & (far >= 0)
    return np.where(hit, np.maximum(near, 0), np.inf), np.where(hit, far, np.inf)


def circle_entry(
    origins: np.ndarray, angles: np.ndarray, centre: np.ndarray, radius: float
) -> np.ndarray:
    """Exact distance along each ray to a circle seen from outside; inf when it misses."""
    d = np.column_stack((np.cos(angles), np.sin(angles)))
    to_centre = centre - origins
    along = (to_centre * d).sum(axis=1)
    miss2 = (to_centre**2).sum(axis=1) - along**2
    with np.errstate(invalid="ignore"):
        t = along - np.sqrt(radius**2 - miss2)
    return np.where((miss2 <= radius**2) & (along > 0), t, np.inf)


def test_raycast_in_a_square_room_matches_exact_geometry():
    rng = np.random.default_rng(1)
    grid = room()
    origins = rng.uniform(1.05, 4.95, (2000, 2))
    angles = rng.uniform(-np.pi, np.pi, 2000)
    ranges = grid.raycast(origins, angles, 10.0)
    exact = box_exit(origins, angles, 1.0, 5.0)
    assert np.abs(ranges - exact).max() <= CELL_DIAGONAL
    # walls on cell boundaries are represented exactly, so the ranges are exact too
    np.testing.assert_allclose(ranges, exact, atol=1e-9)


def test_raycast_clips_cell_corners_exactly():
    rng = np.random.default_rng(2)
    grid = OccupancyGrid.blank(4.0, 4.0).fill_rect(2.0, 2.0, 2.05, 2.05)  # a single blocked cell
    origins = rng.uniform(0.0, 4.0, (4000, 2))
    origins = origins[~((origins >= 2.0) & (origins < 2.05)).all(axis=1)]
    aim = rng.uniform(1.9, 2.15, origins.shape) - origins
    angles = np.arctan2(aim[:, 1], aim[:, 0])
    ranges = grid.raycast(origins, angles, 20.0)
    entry, exit_ = box_span(origins, angles, np.array([2.0, 2.0]), np.array([2.05, 2.05]))
    border = box_exit(origins, angles, 0.0, 4.0)
    np.testing.assert_allclose(ranges, np.minimum(entry, border), atol=1e-9)
    hit = np.isfinite(entry)
    corner_clips = exit_[hit] - entry[hit] < 0.005  # less than a tenth of the cell
    assert corner_clips.sum() > 20


def test_raycast_around_a_circular_obstacle_agrees_within_a_cell():
    rng = np.random.default_rng(3)
    centre, radius = np.array([5.0, 5.0]), 1.0
    grid = OccupancyGrid.blank(10.0, 10.0).fill_circle(*centre, radius)
    origins = rng.uniform(0.3, 9.7, (6000, 2))
    origins = origins[np.linalg.norm(origins - centre, axis=1) > radius + 0.3][:2000]
    aim = centre + rng.uniform(-1.6, 1.6, origins.shape) - origins
    angles = np.arctan2(aim[:, 1], aim[:, 0])
    ranges = grid.raycast(origins, angles, 20.0)
    border = box_exit(origins, angles, 0.0, 10.0)

    def expected(r: float) -> np.ndarray:
        return np.minimum(circle_entry(origins, angles, centre, r), border)

    # the rasterized disc lies between the circles of radius R -+ half a cell diagonal
    half = CELL_DIAGONAL / 2
    assert (ranges >= expected(radius + half) - 1e-9).all()
    assert (ranges <= expected(radius - half) + 1e-9).all()
    head_on = np.isfinite(circle_entry(origins, angles, centre, 0.8 * radius))
    assert head_on.sum() > 500 and (~head_on).sum() > 500
    assert np.abs(ranges - expected(radius))[head_on].max() <= CELL_DIAGONAL


def test_raycast_returns_max_range_when_nothing_is_hit():
    grid = OccupancyGrid.blank(20.0, 20.0)
    angles = np.linspace(-np.pi, np.pi, 361)
    np.testing.assert_array_equal(grid.raycast([10.0, 10.0], angles, 3.0), np.full(361, 3.0))
    assert grid.raycast([10.0, 10.0], 0.0, 0.0) == 0.0


def test_raycast_treats_outside_unknown_and_inside_obstacles_as_solid():
    grid = room()
    grid.unknown[:, 80:] = True  # x >= 4 m is unknown
    grid.clear_cache()
    ranges = grid.raycast(
        [[2.0, 2.0], [0.5, 0.5], [-1.0, 3.0], [3.0, 30.0]], [0.0, 0.0, 0.0, 0.0], 8.0
    )
    np.testing.assert_allclose(ranges, [2.0, 0.0, 0.0, 0.0])
    assert OccupancyGrid.blank(1.0, 1.0).raycast([0.5, 0.5], np.pi / 2, 8.0) == pytest.approx(0.5)


def test_raycast_vectorises_over_origins_and_angles():
    rng = np.random.default_rng(4)
    grid = room().fill_circle(3.0, 3.0, 0.5)
    origins = rng.uniform(1.1, 2.0, (6, 2))
    angles = rng.uniform(-np.pi, np.pi, 6)
    one_by_one = np.array([grid.raycast(o, a, 6.0) for o, a in zip(origins, angles)])
    assert grid.raycast(origins[0], angles[0], 6.0).shape == ()
    np.testing.assert_allclose(grid.raycast(origins, angles, 6.0), one_by_one)
    np.testing.assert_allclose(
        grid.raycast(origins[0], angles, 6.0), [grid.raycast(origins[0], a, 6.0) for a in angles]
    )
    np.testing.assert_allclose(
        grid.raycast(origins, angles[0], 6.0), [grid.raycast(o, angles[0], 6.0) for o in origins]
    )
    np.testing.assert_allclose(
        grid.raycast(origins.reshape(2, 3, 2), angles.reshape(2, 3), 6.0), one_by_one.reshape(2, 3)
    )
    assert grid.raycast(origins[:0], angles[:0], 6.0).shape == (0,)


def test_raycast_on_a_real_map_matches_fine_sampling(shared_maps):
    grid = OccupancyGrid.from_yaml(shared_maps / "willow_garage" / "willow-full-0.05.yaml")
    rng = np.random.default_rng(5)
    origins = np.array([grid.sample_free_pose(rng, 0.3)[:2] for _ in range(60)])
    angles = rng.uniform(-np.pi, np.pi, 60)
    ranges = grid.raycast(origins, angles, 8.0)
    step = 0.001
    t = np.arange(0.0, 8.0 + step, step)
    points = (
        origins[:, None, :]
        + t[None, :, None] * np.column_stack((np.cos(angles), np.sin(angles)))[:, None]
    )
    free = grid.is_free(points)
    sampled = np.where(free.all(axis=1), 8.0, t[np.argmin(free, axis=1)])
    assert (ranges <= sampled + 1e-9).all()
    assert (sampled - ranges <= 2 * step).all()


# -- clearance, sampling, connectivity -----------------------------------------------------------
def test_clearance_measures_distance_to_walls_and_border():
    grid = room()
    assert grid.clearance([3.0, 3.0]) == pytest.approx(2.0, abs=0.05)
    assert grid.clearance([1.5, 3.0]) == pytest.approx(0.5, abs=0.05)
    np.testing.assert_array_equal(grid.clearance([[0.5, 0.5], [-3.0, 3.0]]), [0.0, 0.0])
    edge = OccupancyGrid.blank(2.0, 2.0)
    assert edge.clearance([1.0, 0.025]) == pytest.approx(0.025)  # the border counts as a wall
    assert edge.clearance(np.full((3, 5, 2), 1.0)).shape == (3, 5)


def two_rooms_and_a_closet() -> OccupancyGrid:
    """Rooms [0.2, 4.8] and [5.0, 9.8] (x) joined by a 1 m door, and a sealed closet at the top."""
    grid = OccupancyGrid.blank(10.0, 8.0).fill_rect(0, 0, 10, 8)
    grid.fill_rect(0.2, 0.2, 4.8, 5.8, occupied=False).fill_rect(5.0, 0.2, 9.8, 5.8, occupied=False)
    grid.fill_rect(4.8, 2.5, 5.0, 3.5, occupied=False)
    return grid.fill_rect(0.2, 6.0, 2.0, 7.8, occupied=False)


def test_sample_free_pose_is_seeded_clear_and_in_the_largest_region():
    grid = two_rooms_and_a_closet()
    a = grid.sample_free_pose(np.random.default_rng(7), 0.4)
    b = grid.sample_free_pose(np.random.default_rng(7), 0.4)
    np.testing.assert_array_equal(a, b)
    rng = np.random.default_rng(8)
    poses = np.array([grid.sample_free_pose(rng, 0.4) for _ in range(300)])
    assert poses.shape == (300, 3)
    assert (grid.clearance(poses[:, :2]) >= 0.4).all()
    assert (poses[:, 1] < 5.8).all()  # never in the closet
    assert (poses[:, 0] < 4.8).any() and (poses[:, 0] > 5.0).any()
    assert (np.abs(poses[:, 2]) <= np.pi).all()


def test_sample_free_pose_raises_when_nothing_is_clear_enough():
    with pytest.raises(PoseError, match="clearance"):
        two_rooms_and_a_closet().sample_free_pose(np.random.default_rng(0), 5.0)


def test_reachable_through_a_door_only_when_it_is_wide_enough():
    grid = two_rooms_and_a_closet()
    assert grid.reachable([2.0, 3.0], [8.0, 3.0], 0.3)
    assert not grid.reachable([2.0, 3.0], [8.0, 3.0], 0.6)  # the door is 1 m wide
    assert not grid.reachable([1.0, 7.0], [2.0, 3.0], 0.3)  # the sealed closet
    assert not grid.reachable([4.9, 1.0], [2.0, 3.0], 0.1)  # inside a wall
    assert not grid.reachable([-1.0, 3.0], [2.0, 3.0], 0.1)  # outside the map
