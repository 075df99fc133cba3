"""The shipped swarm scenes are what tools/make-swarm.py makes, and their sweep blocks admit only
starts the default planner can resolve: a head-on pair whose straight-line time to contact is the
block's min_time_to_conflict_s ends at least min_separation_m apart."""
import csv
import json
import os
import subprocess

import pytest

from conftest import PYTHON, REPO

MAKE_SWARM = os.path.join(REPO, "tools", "make-swarm.py")


def shipped(name):
    with open(os.path.join(REPO, "scenes", name), encoding="utf-8") as f:
        return f.read()


@pytest.mark.parametrize("n,duration", [(100, 300), (1000, 120)])
def test_shipped_swarm_is_the_generator_output(n, duration):
    out = subprocess.run([PYTHON, MAKE_SWARM, str(n), "--duration", str(duration)],
                         capture_output=True, text=True, check=True).stdout
    assert out == shipped(f"swarm_{n}.json"), (
        f"scenes/swarm_{n}.json differs from tools/make-swarm.py {n} --duration {duration}: "
        "regenerate it with --out")


@pytest.mark.parametrize("dz", [0.0, 20.0])
def test_head_on_at_the_sweep_threshold_is_resolved(uavsim_bin, tmp_path, dz):
    scene = json.loads(shipped("swarm_100.json"))
    ttc = scene["sweep"]["min_time_to_conflict_s"]
    want = scene["expect"]["min_separation_m"]
    v = 160.0
    contact = 100.0  # two Table 1 collision radii
    gap = contact + 2 * v * ttc  # flying straight on, they touch after exactly ttc
    head_on = {
        "name": "head_on", "dt_s": 0.1, "duration_s": 8, "separation_watch_m": 2000,
        "mission": scene["mission"],
        "uavs": [
            {"id": "a", "position_m": [0, 0, 1000], "yaw_deg": 0, "speed_mps": v,
             "target_m": [20000, 0, 1000]},
            {"id": "b", "position_m": [gap, 0, 1000 + dz], "yaw_deg": 180, "speed_mps": v,
             "target_m": [-20000, 0, 1000]},
        ],
    }
    path = tmp_path / "head_on.json"
    path.write_text(json.dumps(head_on))
    out = tmp_path / "run"
    subprocess.run([uavsim_bin, "run", str(path), "--out", str(out), "-q"], check=True,
                   capture_output=True)
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["collisions"] == 0
    assert metrics["min_separation_m"] >= want, (
        f"a head-on pair {ttc} s from contact ends {metrics['min_separation_m']:.1f} m apart")
    if dz > 0:
        # complementary vertical senses from the geometry, held without dithering: until they
        # have passed, the upper one (b) climbs on every tick and a descends on every tick
        pitch = {"a": set(), "b": set()}
        with open(out / "trajectory.csv", encoding="utf-8") as f:
            for row in csv.DictReader(f):
                if float(row["t_s"]) < 1.5:
                    pitch[row["uav"]].add(int(row["f_pitch"]))
        assert pitch == {"a": {-1}, "b": {1}}, pitch
