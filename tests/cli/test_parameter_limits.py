"""Every size parameter has a documented upper limit, checked before any work (issue 17, class 4).

``--steps 1000000000`` once allocated 22 GiB up front; huge ``--particles``, ``--physics-rate``
and ``--timeout-factor`` failed likewise, or ran for ever. Each limit is a module constant, and
the one-line error says "at most N" with the limit.
"""

import tracemalloc

import pytest

from repertoire import api
from repertoire.cli.values import MAX_SEEDS
from repertoire.learning.particle_filter import MAX_PARTICLES


def _assert_limit(result, flag, limit, tmp_path):
    assert result.code == 2, (result.out, result.err)
    lines = result.err.strip().splitlines()
    assert len(lines) == 1, result.err
    assert "Traceback" not in result.err
    assert flag in lines[0] and limit in lines[0], lines[0]
    assert not [p for p in tmp_path.iterdir() if p.name != "in"], list(tmp_path.iterdir())


NAV = ("record", "nav", "--world", "two-corridors", "--teacher", "keep-left", "--out", "d.parquet")
PARTICLES = f"{MAX_PARTICLES:,}"
ALL_SEEDS = ",".join(map(str, range(MAX_SEEDS + 1)))  # one more seed than allowed


@pytest.mark.parametrize(
    "args, flag, limit",
    [
        ((*NAV, "--steps", str(api.MAX_STEPS + 1)), "--steps", f"{api.MAX_STEPS:,}"),
        ((*NAV, "--steps", "1000000000"), "--steps", f"{api.MAX_STEPS:,}"),
        ((*NAV, "--sensor-noise", "1e300"), "--sensor-noise", f"{api.MAX_SENSOR_NOISE:g} m"),
        (
            ("record", "manip", "--task", "door", "--out", "d.parquet", "--physics-rate", "1e9"),
            "--physics-rate",
            f"{api.MAX_PHYSICS_RATE:,.0f} Hz",
        ),
        (
            ("record", "manip", "--task", "door", "--out", "d.parquet", "--max-seconds", "1e12"),
            "--max-seconds",
            f"{api.MAX_STEPS:,} control steps",
        ),
        (
            ("run", "diagram", "d.xml", "--task", "door", "--timeout-factor", "1e300"),
            "--timeout-factor",
            f"at most {api.MAX_TIMEOUT_FACTOR:g}",
        ),
        (
            ("learn", "fusion", "in/d.parquet", "--out", "p.json", "--particles", "10" + "0" * 12),
            "--particles",
            PARTICLES,
        ),
        (
            ("experiment", "scenario2", "--out", "exp", "--particles", str(MAX_PARTICLES + 1)),
            "--particles",
            PARTICLES,
        ),
        (
            ("experiment", "scenario2", "--out", "exp", "--runs", "100000000"),
            "--runs",
            f"{api.MAX_RUNS:,}",
        ),
        (
            ("experiment", "status-check", "--out", "exp", "--runs", "100000000"),
            "--runs",
            f"{api.MAX_RUNS:,}",
        ),
        (
            ("experiment", "scenario2", "--out", "exp", "--seed", ALL_SEEDS),
            "--seed",
            f"at most {MAX_SEEDS}",
        ),
        (("demo", "--out", "dd", "--runs", "5000"), "--runs", f"{api.MAX_RUNS:,}"),
        (("demo", "--out", "dd", "--steps", "1000000000"), "--steps", f"{api.MAX_STEPS:,}"),
    ],
    ids=lambda v: v if isinstance(v, str) and v.startswith("--") else None,
)
def test_a_value_above_its_limit_is_refused_before_any_work(cli, tmp_path, args, flag, limit):
    if "in/d.parquet" in args:
        import repertoire as rp

        (tmp_path / "in").mkdir()
        run = rp.record_nav("two-corridors", "keep-left", steps=50, seed=1)
        run.demonstration.write(tmp_path / "in" / "d.parquet")
    _assert_limit(cli(*args), flag, limit, tmp_path)


def test_the_api_checks_the_same_limits():
    from repertoire.errors import ParameterError

    with pytest.raises(ParameterError, match="at most"):
        api.record_manip("door", physics_rate=2 * api.MAX_PHYSICS_RATE)
    with pytest.raises(ParameterError, match=PARTICLES):
        api.fusion_estimator({"n_particles": MAX_PARTICLES + 1}, "learn_fusion")
    with pytest.raises(ParameterError, match="4294967295"):
        api.fusion_estimator({"random_state": 2**32}, "learn_fusion")
    with pytest.raises(ParameterError, match=f"{api.MAX_RUNS:,}"):
        api.run_demo(runs=api.MAX_RUNS + 1)


def test_rows_are_streamed_so_a_huge_step_budget_costs_nothing_up_front():
    """The recorder never preallocates for ``steps``: 10**9 steps stopped after 30 rows stay
    small (the 22 GiB of the issue came from sizing buffers by ``steps``)."""
    from repertoire.demonstration.record import NavLog, Recorder, repertoire_for
    from repertoire.demonstration.teachers import make_teacher
    from repertoire.world.mobile import DiffDriveRobot
    from repertoire.world.worlds import load_world

    teacher = make_teacher("keep-left")
    log = NavLog(repertoire_for(teacher))
    rows = []
    log.done = lambda robot, source, obs: rows.append(1) or len(rows) >= 30
    recorder = Recorder(DiffDriveRobot(load_world("two-corridors")), log)
    tracemalloc.start()
    try:
        run = recorder.record(teacher, steps=10**9, seed=1)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert run.steps == 30
    assert peak < 64 * 2**20, f"{peak / 2**20:.0f} MiB traced for 30 rows"
