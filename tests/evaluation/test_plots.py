"""Paper-style pictures: map, red path, blue laser, green goal detections."""

import numpy as np
from PIL import Image

from repertoire.demonstration.record import NavLog, Recorder, navigation_repertoire
from repertoire.demonstration.teachers import make_teacher
from repertoire.evaluation.plots import blob_world_points, laser_world_points, plot_run
from repertoire.world.mobile import DiffDriveRobot
from repertoire.world.worlds import load_world


def _run():
    world = load_world("two-corridors").with_goal(6.0, 2.0)
    robot = DiffDriveRobot(world, sensor_noise=0.0)
    run = Recorder(robot, NavLog(navigation_repertoire())).record(
        make_teacher("center"), steps=200, start=np.array([2.0, 2.0, 0.0])
    )
    return world, run.demonstration


def test_laser_points_land_on_walls_and_blobs_on_the_target():
    world, demo = _run()
    hits = laser_world_points(demo, np.arange(len(demo)))
    assert len(hits) > 100
    assert np.mean(world.grid.clearance(hits) < 0.08) > 0.95  # hits sit on obstacle faces
    seen = blob_world_points(demo)
    assert len(seen) > 0
    np.testing.assert_allclose(seen.mean(axis=0), [6.0, 2.0], atol=0.05)


def test_plot_has_a_red_path_and_blue_laser(tmp_path):
    world, demo = _run()
    out = plot_run(demo, world.grid, tmp_path / "run.png", targets=[(6.0, 2.0)])
    pixels = np.asarray(Image.open(out).convert("RGB")).astype(int)
    red = (pixels[..., 0] > 200) & (pixels[..., 1] < 60) & (pixels[..., 2] < 60)
    blue = (pixels[..., 2] > 150) & (pixels[..., 0] < 120)
    assert red.sum() > 100 and blue.sum() > 100
    assert [p.name for p in tmp_path.iterdir()] == ["run.png"]
