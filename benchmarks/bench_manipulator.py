"""Real-time factor of recording a manipulator demonstration, against bare MuJoCo stepping.

    $ python benchmarks/bench_manipulator.py                      # door, seed 0, 3 repeats
    $ python benchmarks/bench_manipulator.py --task window --repeats 1 --physics-rate 1000

Prints one JSON line. The timed loop is the whole recording (``Recorder.record`` with a
``ManipLog``): the scripted teacher (its spacemouse model and the behavior fusion), the robot's
whole-body damped-least-squares control, MuJoCo physics at ``--physics-rate`` and the wrist
wrench, pose, twist, task state and fixtures observed at every control step (``--rate``), the
row logged, then the Parquet table built:

    teacher (spacemouse + fuse) --> ManipAction --> MobileManipulator.step (DLS + n x mj_step
         ^                                          + wrench + fixtures) --> row
         +---------------------------------- observation ----------------------------------+

Two references run the same number of physics steps of the same model in the same process:
``bare``, ``mujoco.mj_step`` alone from the robot's reset state (no control, no sensing), and
``robot``, ``MobileManipulator.step`` with a zero twist (the robot layer without our
teacher, fusion and logging). ``ratio_vs_bare`` is recording time over bare time, so the
whole overhead above physics is visible; ``ratio_vs_robot`` isolates this layer's share.
Runs on one core: BLAS threads are pinned to 1 before NumPy loads.
"""

# ruff: noqa: E402  (BLAS threads are pinned before NumPy loads)
from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import json
import platform
import sys
import time

import mujoco
import numpy as np

import repertoire
from repertoire.demonstration.record_manip import ManipLog, Recorder, check_rates, steps_for
from repertoire.demonstration.teachers import make_teacher
from repertoire.errors import RepertoireError
from repertoire.world.manipulator import ManipAction, MobileManipulator


def main(argv: list[str] | None = None) -> int:
    """Time the recording and both references; print one JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="door")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--rate", type=float, default=50.0, help="control rate [Hz]")
    parser.add_argument("--physics-rate", type=float, default=500.0, help="physics rate [Hz]")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    try:
        check_rates(args.rate, args.physics_rate)
        make_teacher(args.task, seed=args.seed)
        robot = MobileManipulator(args.task, physics_rate=args.physics_rate, control_rate=args.rate)
    except RepertoireError as err:
        print(f"bench_manipulator: error: {err}", file=sys.stderr)
        return 2
    recorder = Recorder(robot, ManipLog())
    record_s, sim_s, steps, run = [], 0.0, 0, None
    for _ in range(args.repeats):
        start = time.perf_counter()
        run = recorder.record(
            make_teacher(args.task, seed=args.seed), seed=args.seed, steps=steps_for(robot, 240.0)
        )
        record_s.append(time.perf_counter() - start)
        sim_s, steps = run.seconds, run.steps
    substeps = round(args.physics_rate / args.rate)
    physics_steps = steps * substeps

    model, data = robot.model, robot.data
    bare_s = []
    for _ in range(args.repeats):
        robot.reset(args.seed)
        start = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(model, data, nstep=substeps)
        bare_s.append(time.perf_counter() - start)

    robot_s = []
    zero = ManipAction(np.zeros(6))
    for _ in range(args.repeats):
        robot.reset(args.seed)
        start = time.perf_counter()
        for _ in range(steps):
            robot.step(zero)
        robot_s.append(time.perf_counter() - start)

    rec, bare, rob = min(record_s), min(bare_s), min(robot_s)
    print(
        json.dumps(
            {
                "task": args.task,
                "seed": args.seed,
                "control_rate_hz": args.rate,
                "physics_rate_hz": args.physics_rate,
                "control_steps": steps,
                "physics_steps": physics_steps,
                "simulated_s": round(sim_s, 3),
                "record_s": round(rec, 4),
                "real_time_factor": round(sim_s / rec, 1),
                "bare_mj_step_s": round(bare, 4),
                "bare_real_time_factor": round(sim_s / bare, 1),
                "robot_step_s": round(rob, 4),
                "robot_real_time_factor": round(sim_s / rob, 1),
                "ratio_vs_bare": round(rec / bare, 2),
                "ratio_vs_robot": round(rec / rob, 2),
                "us_per_control_step": round(1e6 * rec / steps, 1),
                "our_us_per_control_step": round(1e6 * (rec - rob) / steps, 1),
                "target_real_time_factor": 20.0,
                "meets_target": sim_s / rec >= 20.0,
                "door_angle": round(run.door_angle, 3),
                "wiped": round(run.wiped, 3),
                "max_force_N": round(run.max_force, 1),
                "labels": run.labels,
                "record_s_runs": [round(v, 4) for v in record_s],
                "versions": {
                    "repertoire": repertoire.__version__,
                    "mujoco": mujoco.__version__,
                    "numpy": np.__version__,
                    "python": platform.python_version(),
                },
            }
        )
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
