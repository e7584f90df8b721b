"""Occupancy grids: ROS map_server maps in and out, worlds drawn in code, and fast raycasting.

    >>> grid = OccupancyGrid.blank(4.0, 3.0).fill_rect(2.0, 0.0, 2.2, 3.0)   # a wall at x = 2 m
    >>> grid.raycast([0.5, 1.5], [0.0, np.pi], max_range=8.0)                # array([1.5, 0.5])
    >>> grid = OccupancyGrid.from_yaml("maps/office.yaml")                   # any map_server map
    >>> grid.sample_free_pose(np.random.default_rng(0), clearance=0.35)      # x, y, theta

Cell (r, c) covers x in [ox + c*res, ox + (c+1)*res) and y in [oy + r*res, oy + (r+1)*res), so
row 0 is the lowest y (the image's bottom row). A cell is free, occupied or unknown; sensors and
collisions treat ``blocked = occupied | unknown`` as solid, and everything outside the map too.
The origin yaw is kept (and saved) but ignored for geometry, with a logged warning.

Raycasting is exact on the raster and vectorised over rays: each ray first jumps through free
space by a distance transform (sphere tracing), then marches grid-line crossings in chunks.
The tables it needs are built on the first call and kept until the grid is drawn on.
"""

from __future__ import annotations

import logging
import math
import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from PIL import Image, UnidentifiedImageError
from scipy import ndimage

from repertoire.errors import MapError, PoseError
from repertoire.files import provenance, write_bytes, write_text
from repertoire.validation import MAX_SHOWN_CHARS, check_input, parse_yaml, read_text, shown

logger = logging.getLogger(__name__)

_MODES = ("trinary", "scale", "raw")
_REQUIRED_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
_PGM_OCCUPIED, _PGM_UNKNOWN, _PGM_FREE = 0, 205, 254
#: Largest map YAML file read (1 MiB): a map_server YAML is a few hundred bytes.
MAX_MAP_YAML_BYTES = 1024 * 1024
#: Largest map image file read (256 MiB).
MAX_MAP_IMAGE_BYTES = 256 * 1024 * 1024
#: Most cells (image pixels) a map may have: 25 million, e.g. 5000 x 5000 cells, 250 m x 250 m
#: at 5 cm. The largest ROS maps we know have about 2 million; the grid keeps several arrays
#: of this size (distance transforms in float64), so a larger one would exhaust memory.
MAX_MAP_CELLS = 25_000_000
_SKIP_STEPS = 4  # free-space jumps per ray before the exact march
_SKIP_MARGIN = 0.01  # cells kept between a jump's end and the nearest blocked square
_FIRST_CHUNK = 24  # major-axis crossings per ray examined in the first march chunk
_CHUNK_GROWTH = 4  # each further chunk examines this many times more crossings


@dataclass(eq=False)
class OccupancyGrid:
    """A 2-D map of free, occupied and unknown cells, with sensing and sampling on top.

    Draw with the ``fill_*`` methods; they drop the derived caches (blocked cells, distance
    transforms, connected regions). After editing ``occupied`` or ``unknown`` directly, call
    ``clear_cache``.
    """

    occupied: np.ndarray = field(repr=False)  # (rows, cols) bool, row 0 = lowest y
    unknown: np.ndarray = field(repr=False)  # (rows, cols) bool, neither free nor occupied
    resolution: float = 0.05  # metres per cell
    origin: tuple[float, float, float] = (
        0.0,
        0.0,
        0.0,
    )  # x, y, yaw of cell (0, 0)'s lower-left corner
    name: str = ""
    _cache: dict[Any, Any] = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        self.occupied = np.array(self.occupied, dtype=bool)
        self.unknown = np.array(self.unknown, dtype=bool)
        if (
            self.occupied.ndim != 2
            or self.occupied.shape != self.unknown.shape
            or 0 in self.occupied.shape
        ):
            raise MapError(
                f"occupied {self.occupied.shape} and unknown {self.unknown.shape} must be the same "
                "non-empty 2-D shape; pass two (rows, cols) boolean arrays"
            )
        self.unknown &= ~self.occupied
        self.resolution = _check_resolution(self.resolution, "the grid")
        self.origin = _check_origin(self.origin, "the grid")
        if self.origin[2] != 0.0:
            logger.warning(
                "map %r has origin yaw %g rad; yaw is ignored, the map is used unrotated",
                self.name,
                self.origin[2],
            )

    def __repr__(self) -> str:
        return (
            f"OccupancyGrid(name={self.name!r}, shape={self.shape}, "
            f"resolution={self.resolution!r}, origin={self.origin!r})"
        )

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def from_yaml(cls, path: str | os.PathLike[str]) -> OccupancyGrid:
        """Load a ROS map_server map (YAML + PGM/PNG), interpreting pixels exactly as map_server."""
        path = Path(path)
        text = read_text(
            path,
            what="map file",
            error=MapError,
            limit=MAX_MAP_YAML_BYTES,
            hint="pass the path of a ROS map_server YAML file",
        )
        doc = parse_yaml(
            text, source=f"map file {path}", error=MapError, hint="fix it, e.g. 'resolution: 0.05'"
        )
        if not isinstance(doc, dict):
            raise MapError(
                f"map file {path} must be a YAML mapping with keys {', '.join(_REQUIRED_KEYS)}; "
                f"it holds a {type(doc).__name__}"
            )
        missing = [key for key in _REQUIRED_KEYS if key not in doc]
        if missing:
            raise MapError(
                f"map file {path} lacks the key(s) {', '.join(missing)}; add them as in "
                "ROS map_server, e.g. 'negate: 0' and 'free_thresh: 0.196'"
            )
        mode = doc.get("mode", "trinary")
        if mode not in _MODES:
            raise MapError(
                f"map file {path}: mode {shown(mode)} is not one of {', '.join(_MODES)}; "
                "fix the 'mode' key or remove it"
            )
        image = doc["image"]
        if not isinstance(image, str) or not image:
            raise MapError(
                f"map file {path}: 'image' must be a file name, got {shown(image)}; fix the "
                "'image' key"
            )
        image_path = Path(image) if Path(image).is_absolute() else path.parent / image
        check_input(
            image_path,
            what="map image",
            error=MapError,
            limit=MAX_MAP_IMAGE_BYTES,
            hint=f"put the image there or fix the 'image' key of {path}",
        )
        return _load_image(
            cls,
            image_path,
            doc["resolution"],
            doc["origin"],
            doc["negate"],
            doc["occupied_thresh"],
            doc["free_thresh"],
            path.stem,
            f"map file {path}",
        )

    @classmethod
    def from_image(
        cls,
        path: str | os.PathLike[str],
        resolution: float,
        origin: Sequence[float] = (0.0, 0.0, 0.0),
        negate: int = 0,
        occupied_thresh: float = 0.65,
        free_thresh: float = 0.196,
        name: str = "",
    ) -> OccupancyGrid:
        """Load a map image (PGM/PNG, gray or RGB(A)) with map_server's thresholds on
        p(occupied)."""
        return _load_image(
            cls,
            Path(path),
            resolution,
            origin,
            negate,
            occupied_thresh,
            free_thresh,
            name,
            f"map image {path}",
        )

    @classmethod
    def blank(
        cls,
        width_m: float,
        height_m: float,
        resolution: float = 0.05,
        origin: Sequence[float] = (0.0, 0.0, 0.0),
        name: str = "",
    ) -> OccupancyGrid:
        """An all-free grid of the given size in metres, to draw a world on."""
        resolution = _check_resolution(resolution, "blank grid")
        cols, rows = round(width_m / resolution), round(height_m / resolution)
        if cols < 1 or rows < 1:
            raise MapError(
                f"blank grid of {width_m} x {height_m} m has no cells at {resolution} m/cell; "
                "pass a width and height of at least one cell"
            )
        empty = np.zeros((rows, cols), dtype=bool)
        return cls(empty, empty.copy(), resolution, tuple(origin), name)  # type: ignore[arg-type]

    def copy(self) -> OccupancyGrid:
        """An independent copy; derived caches (distance transforms, regions) stay shared until
        it is drawn on."""
        twin = OccupancyGrid(self.occupied, self.unknown, self.resolution, self.origin, self.name)
        twin._cache = self._cache  # same cells, same derived arrays; _set swaps in a new dict
        return twin

    def save(self, yaml_path: str | os.PathLike[str]) -> Path:
        """Write ``<stem>.pgm`` (trinary P5) and the map_server YAML beside it, atomically."""
        yaml_path = Path(yaml_path)
        if yaml_path.suffix.lower() not in (".yaml", ".yml"):
            raise MapError(
                f"cannot save a map as {yaml_path}; give a path ending in .yaml (the image "
                "is written beside it as .pgm)"
            )
        image_path = yaml_path.with_suffix(".pgm")
        made = provenance()
        stamp = (
            " ".join(f"{key}: {value}" for key, value in made.items())
            .replace("\n", " ")
            .replace("\r", " ")
        )
        pixels = np.full(self.shape, _PGM_FREE, dtype=np.uint8)
        pixels[self.unknown] = _PGM_UNKNOWN
        pixels[self.occupied] = _PGM_OCCUPIED
        rows, cols = self.shape
        header = f"P5\n# {stamp}\n{cols} {rows}\n255\n".encode()
        write_bytes(image_path, header + pixels[::-1].tobytes())
        doc = {
            "image": image_path.name,
            "mode": "trinary",
            "resolution": self.resolution,
            "origin": list(self.origin),
            "negate": 0,
            "occupied_thresh": 0.65,
            "free_thresh": 0.196,
        }
        comment = "".join(f"# {key}: {value}\n".replace("\r", " ") for key, value in made.items())
        write_text(
            yaml_path, comment + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None)
        )
        return yaml_path

    # -- drawing (world coordinates; a cell is filled when its centre is inside the shape) -----
    def fill_rect(
        self, x0: float, y0: float, x1: float, y1: float, occupied: bool = True
    ) -> OccupancyGrid:
        """Make the cells of an axis-aligned rectangle occupied (or free); returns self."""
        ox, oy, _ = self.origin
        res = self.resolution
        c0, c1 = (max(0, math.ceil((v - ox) / res - 0.5)) for v in sorted((x0, x1)))
        r0, r1 = (max(0, math.ceil((v - oy) / res - 0.5)) for v in sorted((y0, y1)))
        self._set(np.s_[r0:r1, c0:c1], occupied)
        return self

    def fill_polygon(
        self, vertices: np.ndarray | Sequence[Sequence[float]], occupied: bool = True
    ) -> OccupancyGrid:
        """Make the cells inside a polygon (N, 2 vertices, even-odd rule) occupied (or free);
        returns self."""
        poly = np.asarray(vertices, dtype=float)
        if poly.ndim != 2 or poly.shape[1] != 2 or len(poly) < 3:
            raise MapError(
                f"a polygon needs at least 3 (x, y) vertices, got shape {poly.shape}; "
                "pass an (N, 2) array"
            )
        window, (x, y) = self._centres(
            poly[:, 0].min(), poly[:, 1].min(), poly[:, 0].max(), poly[:, 1].max()
        )
        inside = np.zeros(x.shape, dtype=bool)
        for (xa, ya), (xb, yb) in zip(poly, np.roll(poly, -1, axis=0)):
            if ya == yb:
                continue
            crosses = (ya > y) != (yb > y)
            inside ^= crosses & (x < xa + (y - ya) * (xb - xa) / (yb - ya))
        self._set(window, occupied, inside)
        return self

    def fill_circle(
        self, cx: float, cy: float, radius: float, occupied: bool = True
    ) -> OccupancyGrid:
        """Make the cells of a disc occupied (or free); returns self."""
        window, (x, y) = self._centres(cx - radius, cy - radius, cx + radius, cy + radius)
        self._set(window, occupied, (x - cx) ** 2 + (y - cy) ** 2 <= radius**2)
        return self

    def clear_cache(self) -> None:
        """Forget derived arrays; needed only after editing ``occupied``/``unknown`` directly."""
        self._cache = {}

    # -- geometry -----------------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols) of the grid."""
        return self.occupied.shape

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the mapped area in metres."""
        rows, cols = self.shape
        ox, oy, _ = self.origin
        return ox, oy, ox + cols * self.resolution, oy + rows * self.resolution

    @property
    def blocked(self) -> np.ndarray:
        """Read-only (rows, cols) bool array of cells that stop rays and robots (occupied or
        unknown)."""
        if "blocked" not in self._cache:
            blocked = self.occupied | self.unknown
            blocked.flags.writeable = False
            self._cache["blocked"] = blocked
        return self._cache["blocked"]

    def cell_of(self, xy: np.ndarray | Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        """(rows, cols) integer indices of the cells holding points (..., 2); may be out of
        range."""
        xy = np.asarray(xy, dtype=float)
        ox, oy, _ = self.origin
        cols = np.floor((xy[..., 0] - ox) / self.resolution).astype(np.intp)
        rows = np.floor((xy[..., 1] - oy) / self.resolution).astype(np.intp)
        return rows, cols

    def is_free(self, xy: np.ndarray | Sequence[float]) -> np.ndarray:
        """Whether points (..., 2) lie in free cells; False outside the map."""
        return self._lookup(xy, ~self.blocked, False)

    def clearance(self, xy: np.ndarray | Sequence[float]) -> np.ndarray:
        """Distance [m] from points (..., 2) to the nearest blocked cell or map border; 0 when
        blocked.

        Per cell: the distance between cell centres minus half a cell, so a free cell next to a
        wall has clearance res/2 (the gap from its centre to the wall face).
        """
        return self._lookup(xy, self._clearance_grid(), 0.0)

    def raycast(
        self,
        origins: np.ndarray | Sequence[float],
        angles: np.ndarray | Sequence[float] | float,
        max_range: float,
    ) -> np.ndarray:
        """Distance along each ray to the first blocked cell, ``max_range`` if none; 0 from
        inside one.

        ``origins`` (..., 2) and world-frame ``angles`` (...) broadcast together; cast all of a
        step's rays (laser and sonar) in one call, the cost is mostly per call. The range is the
        exact distance at which the ray enters the first blocked cell square: the rasterized map
        is the geometry, corner clips included.
        """
        origins = np.asarray(origins, dtype=float)
        angles = np.asarray(angles, dtype=float)
        shape = np.broadcast_shapes(origins.shape[:-1], angles.shape)
        size = math.prod(shape)
        ox, oy, _ = self.origin
        fx = (origins[..., 0] - ox) / self.resolution + 1.0
        fy = (origins[..., 1] - oy) / self.resolution + 1.0
        if fx.shape != shape:
            fx, fy = np.broadcast_to(fx, shape), np.broadcast_to(fy, shape)
        theta = angles if angles.shape == shape else np.broadcast_to(angles, shape)
        ranges = self._raycast(
            fx.reshape(size), fy.reshape(size), theta.reshape(size), float(max_range)
        )
        return ranges.reshape(shape)

    def sample_free_pose(self, rng: np.random.Generator, clearance: float) -> np.ndarray:
        """A uniform random pose (x, y, theta) with at least ``clearance`` [m], in the largest
        open region."""
        labels, largest = self._regions(clearance)
        if largest == 0:
            raise PoseError(
                f"map {self.name or '(unnamed)'} has no free place with clearance >= "
                f"{clearance} m; lower the clearance or use a map with more free space"
            )
        key = ("largest-cells", float(clearance))
        if key not in self._cache:
            self._cache[key] = np.flatnonzero(labels.ravel() == largest)
        cells = self._cache[key]
        row, col = np.divmod(cells[rng.integers(len(cells))], self.shape[1])
        ox, oy, _ = self.origin
        x, y = (ox, oy) + (np.array([col, row]) + rng.random(2)) * self.resolution
        return np.array([x, y, rng.uniform(-np.pi, np.pi)])

    def reachable(
        self,
        a_xy: np.ndarray | Sequence[float],
        b_xy: np.ndarray | Sequence[float],
        clearance: float,
    ) -> bool:
        """Whether a robot needing ``clearance`` [m] can travel from point a to point b."""
        labels, _ = self._regions(clearance)
        la, lb = int(self._lookup(a_xy, labels, 0)), int(self._lookup(b_xy, labels, 0))
        return la != 0 and la == lb

    # -- internals ----------------------------------------------------------------------------
    def _set(self, window: Any, occupied: bool, mask: np.ndarray | None = None) -> None:
        if mask is None:
            self.occupied[window] = occupied
            self.unknown[window] = False
        else:
            self.occupied[window][mask] = occupied
            self.unknown[window][mask] = False
        self._cache = {}

    def _centres(
        self, x0: float, y0: float, x1: float, y1: float
    ) -> tuple[Any, tuple[np.ndarray, np.ndarray]]:
        """The window of cells around a bounding box and their centre coordinates."""
        ox, oy, _ = self.origin
        res = self.resolution
        rows, cols = self.shape
        c0, c1 = max(0, math.floor((x0 - ox) / res)), min(cols, math.ceil((x1 - ox) / res) + 1)
        r0, r1 = max(0, math.floor((y0 - oy) / res)), min(rows, math.ceil((y1 - oy) / res) + 1)
        xc = ox + (np.arange(c0, max(c0, c1)) + 0.5) * res
        yc = oy + (np.arange(r0, max(r0, r1)) + 0.5) * res
        return np.s_[r0:r1, c0:c1], np.meshgrid(xc, yc)

    def _lookup(
        self, xy: np.ndarray | Sequence[float], table: np.ndarray, outside: Any
    ) -> np.ndarray:
        rows, cols = self.cell_of(xy)
        inside = (rows >= 0) & (rows < self.shape[0]) & (cols >= 0) & (cols < self.shape[1])
        values = table[np.where(inside, rows, 0), np.where(inside, cols, 0)]
        return np.where(inside, values, outside)

    def _clearance_grid(self) -> np.ndarray:
        if "clearance" not in self._cache:
            grid = np.maximum(self._padded_edt()[1:-1, 1:-1] - 0.5, 0.0) * self.resolution
            grid.flags.writeable = False
            self._cache["clearance"] = grid
        return self._cache["clearance"]

    def _regions(self, clearance: float) -> tuple[np.ndarray, int]:
        """4-connected labels of cells with enough clearance, and the label of the largest
        region."""
        key = ("regions", float(clearance))
        if key not in self._cache:
            labels, count = ndimage.label(self._clearance_grid() >= clearance)
            largest = int(np.bincount(labels.ravel())[1:].argmax()) + 1 if count else 0
            labels.flags.writeable = False
            self._cache[key] = (labels, largest)
        return self._cache[key]

    def _padded(self) -> tuple[np.ndarray, np.ndarray, int]:
        """Blocked cells ringed by blocked cells, the free step allowed from each cell, and the
        row stride.

        Both arrays are flat over the padded grid. The free step is the centre distance (cells)
        to the nearest blocked cell less sqrt(2) (half a diagonal at each end), which is below
        the gap between any point of the cell and any blocked square, so a ray can skip it
        unchecked.
        """
        if "padded" not in self._cache:
            blocked = np.pad(self.blocked, 1, constant_values=True)
            skip = np.maximum(self._padded_edt() - (math.sqrt(2.0) + _SKIP_MARGIN), 0.0)
            blocked.flags.writeable = skip.flags.writeable = False
            self._cache["padded"] = (blocked.ravel(), skip.ravel(), blocked.shape[1])
        return self._cache["padded"]

    def _padded_edt(self) -> np.ndarray:
        """Centre distance (cells) to the nearest blocked cell over the grid ringed by blocked
        cells."""
        if "edt" not in self._cache:
            edt = ndimage.distance_transform_edt(np.pad(~self.blocked, 1, constant_values=False))
            edt.flags.writeable = False
            self._cache["edt"] = edt
        return self._cache["edt"]

    def _raycast(
        self, fx: np.ndarray, fy: np.ndarray, theta: np.ndarray, max_range: float
    ) -> np.ndarray:
        """Ranges [m] of rays from padded cell coordinates (fx, fy), where cell (i, j) is
        [j, j+1) x [i, i+1)."""
        blocked, skip, stride = self._padded()
        rows, cols = self.shape
        reach = min(
            max_range / self.resolution, rows + cols + 4.0
        )  # every ray hits the ring by then
        out = np.zeros(len(theta))
        # Clipping moves origins outside the map onto the blocked ring, so they get range 0.
        start = np.clip(fy, 0.0, rows + 1.0).astype(np.intp) * stride + np.clip(
            fx, 0.0, cols + 1.0
        ).astype(np.intp)
        ray = np.flatnonzero(~blocked[start])
        if reach <= 0.0 or not len(ray):
            return out
        if len(ray) < len(out):
            fx, fy, theta, start = fx[ray], fy[ray], theta[ray], start[ray]
        dx, dy = np.cos(theta), np.sin(theta)
        # Sphere tracing: jump by the free distance around the current point, which never skips
        # a blocked cell; what is left near the first obstacle is resolved exactly by _march.
        t = skip[start]
        for _ in range(_SKIP_STEPS - 1):
            t += skip[(fy + t * dy).astype(np.intp) * stride + (fx + t * dx).astype(np.intp)]
        near = t < reach
        if not near.all():
            out[ray[~near]] = max_range
            ray, t, fx, fy, dx, dy = ray[near], t[near], fx[near], fy[near], dx[near], dy[near]
        t += self._march(blocked, stride, fx + t * dx, fy + t * dy, dx, dy, reach - t)
        out[ray] = np.where(t < reach, t * self.resolution, max_range)
        return out

    @staticmethod
    def _march(
        blocked: np.ndarray,
        stride: int,
        fx: np.ndarray,
        fy: np.ndarray,
        dx: np.ndarray,
        dy: np.ndarray,
        reach: np.ndarray,
    ) -> np.ndarray:
        """Exact distance (cells) from free points to the first blocked square entered; inf
        beyond reach.

        Each ray steps along its major axis: crossing j enters a new major column at t_j, where
        the cell is A_j; just before, the ray may cross one minor grid line into B_j, the cell of
        the previous column on A_j's minor row. Events run B_0, A_0, B_1, A_1, ... and are
        examined for all rays together, a chunk of crossings at a time, until each ray has a hit
        or has passed its reach.
        """
        xmajor = np.abs(dx) >= np.abs(dy)
        f_major, f_minor = np.where(xmajor, fx, fy), np.where(xmajor, fy, fx)
        d_major, d_minor = np.where(xmajor, dx, dy), np.where(xmajor, dy, dx)
        c_major = np.floor(f_major)
        inv = 1.0 / np.abs(d_major)
        t_first = (c_major + (d_major > 0.0) - f_major) / d_major
        minor0 = f_minor + t_first * d_minor
        slope = inv * d_minor
        major_stride = np.where(xmajor, 1, stride)
        step = np.where(d_major > 0.0, major_stride, -major_stride)
        # Per-ray loop state, filtered together: minor start, minor slope, last crossing within
        # reach; minor stride, major step, flat index of the column entered at crossing 0.
        floats = np.array((minor0, slope, (reach - t_first) / inv))
        ints = np.array(
            (np.where(xmajor, stride, 1), step, c_major.astype(np.intp) * major_stride + step)
        )
        n_rays = len(fx)
        ray = np.arange(n_rays)
        first_a, first_b = np.zeros((2, n_rays), dtype=np.intp)
        found_a, found_b = np.zeros((2, n_rays), dtype=bool)
        k0, n = 0, _FIRST_CHUNK
        while True:
            k = np.arange(k0, k0 + n)[:, None]
            minor = k.astype(np.float64) * floats[1]
            minor += floats[0]
            cell = minor.astype(np.intp)  # floor: minor < 0 only occurs off the map
            cell *= ints[0]
            cell += k * ints[1] + ints[2]
            hit_a = blocked.take(cell, mode="clip")
            cell -= ints[1]
            hit_b = blocked.take(cell, mode="clip")
            ja, jb = hit_a.argmax(axis=0), hit_b.argmax(axis=0)
            cols = np.arange(len(ray))
            fa, fb = hit_a[ja, cols], hit_b[jb, cols]
            first_a[ray], first_b[ray], found_a[ray], found_b[ray] = ja + k0, jb + k0, fa, fb
            done = fa | fb
            done |= floats[2] < k0 + n  # the next crossing lies beyond reach
            if done.all():
                break
            keep = ~done
            ray, floats, ints = ray[keep], floats[:, keep], ints[:, keep]
            k0 += n
            n = min(n * _CHUNK_GROWTH, int(floats[2].max()) - k0 + 1)
        # B_j comes before A_j; B_j repeats A_{j-1}'s cell when the minor row did not change,
        # and then A_{j-1} was found first, so a B hit at or before the A hit is a real crossing.
        use_b = found_b & (~found_a | (first_b <= first_a))
        j = np.where(use_b, first_b, first_a)
        t_a = t_first + j * inv
        line = np.floor(minor0 + j * slope) + (d_minor < 0.0)
        t_b = (line - f_minor) / np.where(d_minor == 0.0, 1.0, d_minor)
        t_hit = np.maximum(np.where(use_b, t_b, t_a), 0.0)
        t_hit[~(found_a | found_b)] = np.inf
        return t_hit


def _reason(exc: BaseException) -> str:
    return (getattr(exc, "strerror", None) or str(exc) or type(exc).__name__).replace("\n", " ")


def _is_number(value: object) -> bool:
    """A finite real number, not a boolean (a 400-digit integer is not: it has no float)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        return False
    if isinstance(value, int) and value.bit_length() > 1023:
        return False
    return math.isfinite(float(value))


def _check_resolution(value: object, source: str) -> float:
    if not _is_number(value) or float(value) <= 0.0:  # type: ignore[arg-type]
        raise MapError(
            f"{source}: resolution must be a positive number of metres per cell, got "
            f"{shown(value)}; fix the 'resolution' value, e.g. 0.05"
        )
    return float(value)  # type: ignore[arg-type]


def _check_origin(value: object, source: str) -> tuple[float, float, float]:
    if (
        not isinstance(value, (list, tuple, np.ndarray))
        or len(value) != 3
        or not all(_is_number(v) for v in value)
    ):
        raise MapError(
            f"{source}: origin must be 3 numbers [x, y, yaw], got {shown(value)}; fix the "
            "'origin' value, e.g. [0.0, 0.0, 0.0]"
        )
    return tuple(float(v) for v in value)  # type: ignore[return-value]


def _check_threshold(value: object, key: str, source: str) -> float:
    if not _is_number(value) or not 0.0 <= float(value) <= 1.0:  # type: ignore[arg-type]
        raise MapError(
            f"{source}: {key} must be a number in [0, 1], got {shown(value)}; fix the '{key}' value"
        )
    return float(value)  # type: ignore[arg-type]


def _load_image(
    cls: type[OccupancyGrid],
    path: Path,
    resolution: object,
    origin: object,
    negate: object,
    occupied_thresh: object,
    free_thresh: object,
    name: str,
    source: str,
) -> OccupancyGrid:
    """Validate map_server parameters (errors name ``source``) and threshold the image into a
    grid."""
    resolution = _check_resolution(resolution, source)
    origin = _check_origin(origin, source)
    if isinstance(negate, bool) or negate not in (0, 1):
        raise MapError(
            f"{source}: negate must be 0 or 1, got {shown(negate)}; fix the 'negate' value"
        )
    occupied_thresh = _check_threshold(occupied_thresh, "occupied_thresh", source)
    free_thresh = _check_threshold(free_thresh, "free_thresh", source)
    if free_thresh >= occupied_thresh:
        raise MapError(
            f"{source}: free_thresh {free_thresh} must be below occupied_thresh "
            f"{occupied_thresh}; fix the thresholds (map_server uses 0.196 and 0.65)"
        )
    values = _read_gray(path)[::-1]
    p = values / 255.0 if negate else (255.0 - values) / 255.0
    occupied = p > occupied_thresh
    unknown = ~occupied & ~(p < free_thresh)
    grid = cls(occupied, unknown, resolution, origin, name or path.stem)
    logger.debug(
        "loaded %s: %d x %d cells at %g m, %.0f%% free",
        path,
        values.shape[1],
        values.shape[0],
        resolution,
        100.0 * (~grid.blocked).mean(),
    )
    return grid


def _read_gray(path: Path) -> np.ndarray:
    """The image as a (rows, cols) float array of 0-255 gray values, top row first.

    The size in the header is checked against ``MAX_MAP_CELLS`` before any pixel is decoded,
    and Pillow's decompression-bomb warning is turned into the same one-line MapError.
    """
    check_input(path, what="map image", error=MapError, limit=MAX_MAP_IMAGE_BYTES)
    limit = (
        f"more than the limit of {MAX_MAP_CELLS} cells (at most {MAX_MAP_CELLS}); crop the map "
        "or save it at a coarser resolution"
    )
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(path) as image:
                width, height = image.size
                if width * height > MAX_MAP_CELLS:
                    raise MapError(f"map image {path} is {width} x {height} pixels, {limit}")
                gray = image if image.mode == "L" else image.convert("L")
                return np.asarray(gray, dtype=np.float64)
    except (Image.DecompressionBombError, Image.DecompressionBombWarning):
        raise MapError(f"map image {path} claims {limit}") from None
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError, EOFError) as exc:
        reason = (
            "not an image format Pillow knows"
            if isinstance(exc, UnidentifiedImageError)
            else _reason(exc)[:MAX_SHOWN_CHARS]
        )
        raise MapError(
            f"cannot read map image {path} ({reason}); save it as an 8-bit PGM or PNG"
        ) from None
