#!/usr/bin/python3
"""tools/make-swarm.py N [--duration S] [--seed K] [--out FILE]: a swarm scene of N UAVs.

The recipe of the swarm benchmark and of scenes/swarm_*.json: UAVs start on a 600 m grid, each
jittered by up to 300 m, at 800-1200 m, with random headings, at 160 m/s; each flies to its own
target area at 1000 m drawn uniformly over the grid's square, and orbits it (600 m loiter radius,
so neighbouring orbits overlap). No formation: every pair are strangers, kept apart by the
default avoidance rule. No pair starts in conflict: a UAV that, flying straight on, would touch
an earlier one within CLEAR_S seconds has its heading drawn again (twice the sweep's
min_time_to_conflict_s, so that the sweep's jitter leaves most variants feasible). The draws come
from Python's random.Random(seed) (headings drawn again from random.Random(seed + 1)), so a file
is a pure function of its arguments (tests/python/test_swarm_scenes.py regenerates the shipped
ones).
"""
import argparse
import json
import math
import random
import sys

SPEED = 160.0
CONTACT_M = 100.0  # two Table 1 collision radii
CLEAR_S = 2.0      # no pair starts this close to contact, flying straight on
CELL_M = 2 * SPEED * CLEAR_S + CONTACT_M  # a pair farther apart cannot touch within CLEAR_S


def velocity(yaw_deg):
    y = math.radians(yaw_deg)
    return (SPEED * math.cos(y), SPEED * math.sin(y), 0.0)


def touches(pa, va, pb, vb):
    """Whether a and b, flying straight on, come within CONTACT_M within CLEAR_S."""
    p = [b - a for a, b in zip(pa, pb)]
    w = [b - a for a, b in zip(va, vb)]
    w2 = sum(c * c for c in w)
    t = min(max(-sum(x * y for x, y in zip(p, w)) / w2, 0.0), CLEAR_S) if w2 > 0 else 0.0
    return math.dist((0.0, 0.0, 0.0), [x + t * y for x, y in zip(p, w)]) < CONTACT_M


def clear_starts(uavs, seed):
    """Draws again the heading of every UAV that starts in conflict with an earlier one."""
    rng = random.Random(seed + 1)
    grid = {}
    for i, u in enumerate(uavs):
        p = u["position_m"]
        cx, cy = int(p[0] // CELL_M), int(p[1] // CELL_M)
        near = [j for gx in (cx - 1, cx, cx + 1) for gy in (cy - 1, cy, cy + 1)
                for j in grid.get((gx, gy), [])]
        while any(touches(uavs[j]["position_m"], velocity(uavs[j]["yaw_deg"]), p,
                          velocity(u["yaw_deg"])) for j in near):
            u["yaw_deg"] = round(rng.uniform(-180, 180), 3)
        grid.setdefault((cx, cy), []).append(i)


def swarm(n, duration_s, seed, name=None):
    rng = random.Random(seed)
    per_row = math.ceil(math.sqrt(n))
    side = per_row * 600.0
    uavs = []
    for i in range(n):
        x = (i % per_row) * 600.0 + rng.uniform(0, 300)
        y = (i // per_row) * 600.0 + rng.uniform(0, 300)
        z = rng.uniform(800, 1200)
        yaw = rng.uniform(-180, 180)
        tx, ty = rng.uniform(0, side), rng.uniform(0, side)
        uavs.append({"id": f"u{i}", "position_m": [round(x, 3), round(y, 3), round(z, 3)],
                     "yaw_deg": round(yaw, 3), "speed_mps": 160,
                     "target_m": [round(tx, 3), round(ty, 3), 1000]})
    clear_starts(uavs, seed)
    return {
        "name": name or f"swarm_{n}",
        "description": f"{n} strangers on a jittered 600 m grid, random headings, each to its own "
                       "target area, then orbiting overlapping circles",
        "dt_s": 0.1,
        "duration_s": duration_s,
        "seed": seed,
        "mission": {"cruise_speed_mps": 160, "arrival_radius_m": 300, "loiter_radius_m": 600},
        # pairs farther apart than this are not measured in continuous time (min separation)
        "separation_watch_m": 500,
        "uavs": uavs,
        "expect": {"collisions": 0, "constraint_violations": 0, "min_separation_m": 100},
        # variants: starts moved up to 50 m, turned up to 10 degrees; one is run unless two UAVs
        # start within 200 m or, flying straight on, would touch within 1 s: the escape time of
        # two Table 1 airframes meeting head-on at 160 m/s (each turning and pitching at its full
        # 30 deg/s moves 0.5 v w t^2 off the line in both axes, so the pair opens sqrt(2) v w t^2,
        # r_i + r_j = 100 m after 0.92 s) plus the tick before either can react. Starts closer in
        # time than that collide whatever both do (tests/python/test_swarm_scenes.py)
        "sweep": {"position_jitter_m": [50, 50, 15], "yaw_jitter_deg": 10, "speed_jitter_mps": 5,
                  "min_start_separation_m": 200, "min_time_to_conflict_s": 1.0, "runs": 100},
    }


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("n", type=int)
    ap.add_argument("--duration", type=float, default=120.0)
    ap.add_argument("--seed", type=int, default=12345)
    ap.add_argument("--out", default="-")
    a = ap.parse_args(argv[1:])
    if not 1 <= a.n <= 1_000_000:
        print("make-swarm: error: N must lie in [1, 1000000]", file=sys.stderr)
        return 2
    text = json.dumps(swarm(a.n, a.duration, a.seed), indent=1) + "\n"
    if a.out == "-":
        sys.stdout.write(text)
    else:
        with open(a.out + ".tmp", "w") as f:
            f.write(text)
        import os
        os.replace(a.out + ".tmp", a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
