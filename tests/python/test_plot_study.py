"""tools/plot_study.py: the picture of `uavsim study priority` (study.png): drawn from a hand-made
study.json (24 orders with a collision and unmeasured figures, and 100 orders of a swarm), bad
input refused with exit 2 and nothing written, and the file `uavsim study` writes itself."""
import json
import os
import struct
import subprocess

import pytest

from conftest import PYTHON, REPO

PLOT_STUDY = os.path.join(REPO, "tools", "plot_study.py")
FIGURES = [
    ("collisions", "", "lower"), ("min_separation_m", "m", "higher"),
    ("assembly_time_s", "s", "lower"), ("formation_error_rms_m", "m", "lower"),
    ("path_length_m", "m", "lower"), ("all_arrived_time_s", "s", "lower"),
]


def run_plot_study(*args):
    res = subprocess.run([PYTHON, PLOT_STUDY, *map(str, args)], capture_output=True, text=True)
    return res.returncode, res.stdout, res.stderr


def make_study(n, formation=True):
    ids = ["lead"] + [f"wing{k}" for k in range(1, 5)] if formation else [f"u{k}" for k in range(n)]

    def run(k, kind="order"):
        r = {"kind": kind, "avoidance": "priority", "order": ids, "scene_order": k == 0,
             "collisions": 1 if k == 3 else 0, "min_separation_m": 120.0 + 3 * (k % 7),
             "assembly_time_s": (25.0 + k % 5) if formation and k != 5 else None,
             "formation_error_rms_m": 3.0 + 0.1 * k if formation else None,
             "path_length_m": 1e5 + 10 * k, "all_arrived_time_s": 170.0 + k if k % 4 else None}
        if kind == "order":
            r["index"] = k
        return r

    runs = [run(k) for k in range(n)]
    figures = [{"name": a, "unit": u, "better": b, "meaning": a} for a, u, b in FIGURES]
    agg = {}
    for a, u, b in FIGURES:
        vals = [(r[a], r["index"]) for r in runs if r[a] is not None]
        if not vals:
            agg[a] = {"best": None, "worst": None}
            continue
        vals.sort(key=lambda v: (-v[0] if b == "higher" else v[0], v[1]))
        agg[a] = {"best": {"index": vals[0][1], "order": ids, "value": vals[0][0]},
                  "worst": {"index": vals[-1][1], "order": ids, "value": vals[-1][0]}}
    return {"study": "priority", "scene": "test_scene", "avoidance": "priority" if formation
            else "priority_all", "duration_s": 200, "contact_m": 100,
            "orders": {"mode": "all" if formation else "random", "count": n, "seed": 3,
                       "fixed": ["lead"] if formation else [], "permuted": ids[1:]},
            "figures": figures, "aggregate": agg,
            "baselines": {"mutual": run(1, "mutual"), "none": dict(run(2, "none"), collisions=2,
                                                                   min_separation_m=10.0)},
            "runs": runs}


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    return struct.unpack(">II", head[16:24])


@pytest.mark.parametrize("n,formation", [(24, True), (100, False)])
def test_draws_a_png(tmp_path, n, formation):
    study = tmp_path / "study.json"
    study.write_text(json.dumps(make_study(n, formation)))
    rc, out, err = run_plot_study(study)
    assert rc == 0, err
    w, h = png_size(tmp_path / "study.png")  # default: beside the json
    assert w > 1000 and h > 1000
    assert not [p for p in os.listdir(tmp_path) if ".tmp" in p]


def test_check_mode():
    assert run_plot_study("--check")[0] == 0


@pytest.mark.parametrize("content,says", [
    (None, "file not found"),
    ("{", "invalid JSON"),
    (json.dumps({"study": "sweep"}), "not a priority study"),
    (json.dumps(dict(make_study(3), runs=[])), "key runs"),
    (json.dumps(dict(make_study(3), runs=[{"index": 0, "min_separation_m": "far"}])),
     "runs[0].min_separation_m"),
])
def test_bad_input_exits_2_and_writes_nothing(tmp_path, content, says):
    study = tmp_path / "study.json"
    if content is not None:
        study.write_text(content)
    rc, _, err = run_plot_study(study, "--out", tmp_path / "x.png")
    assert rc == 2
    assert err.startswith("plot_study: error: ") and says in err, err
    assert not (tmp_path / "x.png").exists()


def test_bad_flags(tmp_path):
    study = tmp_path / "study.json"
    study.write_text(json.dumps(make_study(4)))
    for args, says in [(["--frobnicate"], "--frobnicate"), ([], "exactly one"),
                       (["--out", tmp_path / "no/such/dir/x.png"], "--out"),
                       (["--out"], "--out")]:
        rc, _, err = run_plot_study(*([study] if args != [] else []), *args)
        assert rc == 2 and says in err, (args, err)


def test_uavsim_study_writes_the_png(uavsim_bin, tmp_path):
    out = tmp_path / "s"
    res = subprocess.run([uavsim_bin, "study", "priority", os.path.join(REPO, "scenes",
                          "paper_fig7.json"), "--orders", "3", "--duration", "15", "-q",
                          "--out", str(out)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert sorted(os.listdir(out)) == ["study.csv", "study.json", "study.png"]
    assert png_size(out / "study.png")[0] > 1000
    study = json.loads((out / "study.json").read_text())
    assert len(study["runs"]) == 3 and all(r["order"][0] == "lead" for r in study["runs"])
    assert "wrote" in res.stdout and "study.png" in res.stdout
