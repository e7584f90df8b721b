"""How fast a bag imports as a demonstration (target: over 20x the bag's real time), against
reading the same messages with rosbags alone.

    $ python benchmarks/bench_rosbag_import.py                 # the three shared Neato bags
    $ python benchmarks/bench_rosbag_import.py --repeats 5 path/to/bag ...

For each bag: the median wall time of ``read_rosbag(bag)`` (open, read /cmd_vel, /scan, /odom
and /tf_static, resample onto 10 Hz, clean the scans, compute the nine primitives' votes from
every scan, build and validate the table) and of the same reading with ``rosbags`` alone (open
the bag and deserialize every message of those topics, nothing else), each after one untimed
warm-up run (imports). Prints one JSON line: per bag its duration [s], both times, bag seconds
per wall second of the import (``realtime``, the figure the target is about) and the import's
time over rosbags' (``ratio_to_rosbags``: what our conversion costs on top of reading); then
the smallest ``realtime`` over the bags. Exits with 2 and one line when no bag is found.
"""

from __future__ import annotations

import argparse
import json
import logging
import statistics
import sys
import time
from pathlib import Path

SHARED = (
    Path(__file__).resolve().parents[1].parent / "shared" / "data" / "logs" / "neato-comprobo24"
)
TOPICS = ("/cmd_vel", "/scan", "/odom", "/tf_static")


def _rosbags_alone(bag: Path) -> None:
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        conns = [c for c in reader.connections if c.topic in TOPICS]
        for connection, _, raw in reader.messages(connections=conns):
            reader.deserialize(raw, connection.msgtype)


def _median(fn, repeats: int) -> float:  # type: ignore[no-untyped-def]
    fn()  # warm-up: imports, caches
    times = []
    for _ in range(repeats):
        began = time.perf_counter()
        fn()
        times.append(time.perf_counter() - began)
    return statistics.median(times)


def main(argv: list[str] | None = None) -> dict[str, object]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bags", nargs="*", type=Path, help="bags (default: the shared Neato bags)")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    bags = (
        args.bags or sorted(p for p in SHARED.iterdir() if p.is_dir())
        if SHARED.is_dir()
        else args.bags
    )
    if not bags:
        print(f"no bag given and {SHARED} is not beside the clone", file=sys.stderr)
        raise SystemExit(2)
    logging.disable(logging.WARNING)  # the Neato bags' skipped-topic warnings
    from repertoire.demonstration.rosbag import read_rosbag

    figures: dict[str, object] = {}
    worst = float("inf")
    for bag in bags:
        duration = read_rosbag(bag).meta["source"]["duration"]
        ours = _median(lambda bag=bag: read_rosbag(bag), args.repeats)
        alone = _median(lambda bag=bag: _rosbags_alone(bag), args.repeats)
        figures[bag.name] = {
            "duration_s": round(duration, 2),
            "import_s": round(ours, 3),
            "rosbags_s": round(alone, 3),
            "realtime": round(duration / ours, 1),
            "ratio_to_rosbags": round(ours / alone, 2),
        }
        worst = min(worst, duration / ours)
    figures["min_realtime"] = round(worst, 1)
    figures["target_realtime"] = 20.0
    print(json.dumps(figures))
    return figures


if __name__ == "__main__":
    main()
