"""tools/plot.py end to end: the files it writes, its one-line errors (exit 2, nothing written),
--compare, and runs made by the simulator (UAVSIM_BIN; skipped when it is absent)."""
import json
import os

import numpy as np
import pytest
from PIL import Image

FIGURES = ["fig5_kinematics.png", "fig7_3d.png", "fig7_plan.png", "fig8_slot_distance.png",
           "fig9_min_separation.png"]


def pngs_ok(paths):
    for p in paths:
        with Image.open(p) as im:
            assert im.format == "PNG" and im.size[0] > 300 and im.size[1] > 200, p
            # not a blank canvas
            assert len(set(im.convert("L").getdata())) > 8, p


def assert_error(res, *needles):
    code, out, err = res
    assert code == 2, (code, out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("plot: error: "), err
    for n in needles:
        assert n in lines[0], (n, lines[0])
    assert out == ""


# ---- hand-made runs


def test_one_run_writes_the_five_paper_figures(plot_cli, mkrun):
    d = mkrun()
    code, out, err = plot_cli(d)
    assert code == 0, err
    plots = os.path.join(d, "plots")
    assert sorted(os.listdir(plots)) == FIGURES  # the paper's names; no old names, no temp files
    pngs_ok(os.path.join(plots, f) for f in FIGURES)
    assert len(out.strip().splitlines()) == 1 and out.startswith(f"plot: wrote 5 figures to {plots}")
    assert "assembly zoom t 0-13 s" in out


def test_out_dir_from_to_and_id_column(plot_cli, mkrun, tmp_path):
    d = mkrun(uav_column="id", ids=["lead", "wing, 1", "wing2"])
    out = tmp_path / "elsewhere" / "p"
    code, stdout, err = plot_cli(d, "--from", "2", "--to", "6", "--out", out)
    assert code == 0, err
    assert sorted(os.listdir(out)) == FIGURES
    assert not os.path.exists(os.path.join(d, "plots"))
    assert "9 ticks, t 2-6 s" in stdout


def test_hdf5_only_run(plot_cli, mkrun):
    d = mkrun(fmt="h5")
    code, out, err = plot_cli(d, "--format", "hdf5")
    assert code == 0, err
    assert sorted(os.listdir(os.path.join(d, "plots"))) == FIGURES


def test_terrain_and_obstacles_are_drawn(plot, mkrun, write_png):
    hm = write_png("hm.png", [[65535, 0], [0, 0]])
    obstacles = [{"type": "cylinder", "center_m": [1000, 300], "radius_m": 60, "z_min_m": 0,
                  "z_max_m": 900},
                 {"type": "sphere", "center_m": [2000, -300, 1000], "radius_m": 120},
                 {"type": "box", "center_m": [2500, 0, 300], "half_extents_m": [200, 150, 500]}]
    terrain = {"kind": "heightmap", "heightmap": hm, "origin_m": [-500, -1000],
               "size_m": [4000, 2000], "height_min_m": 0, "height_max_m": 800}
    run = plot.Run(mkrun(terrain=terrain, obstacles=obstacles))
    zoom, box, _ = plot.choose_zoom(run, run.traj, False)
    fig = plot.fig_plan(run, run.traj, zoom, box, False)
    ax = fig.axes[0]
    from matplotlib.patches import Circle, Rectangle
    circles = [p for p in ax.patches if isinstance(p, Circle)]
    boxes = [p for p in ax.patches if isinstance(p, Rectangle) and p.get_hatch()]
    assert sorted((c.center, c.radius) for c in circles) == [((1000, 300), 60), ((2000, -300), 120)]
    assert len(boxes) == 1 and boxes[0].get_xy() == (2300, -150)
    assert boxes[0].get_width() == 400 and boxes[0].get_height() == 300
    # a height colorbar, spanning the map's heights
    cbars = [a for a in fig.axes if a.get_ylabel() == "terrain height (m)"]
    assert len(cbars) == 1
    lo, hi = cbars[0].get_ylim()
    assert lo == pytest.approx(0.0, abs=1) and hi == pytest.approx(800.0, abs=1)


def test_compare_writes_one_png_with_default_labels(plot_cli, plot, mkrun, tmp_path):
    a = mkrun("a", avoidance="priority")
    b = mkrun("b", avoidance="mutual", t_asm=12.0, metrics={"assembly_time_s": 12.0})
    out = tmp_path / "cmp" / "fig4.png"
    code, stdout, err = plot_cli("--compare", a, b, "--out", out)
    assert code == 0, err
    pngs_ok([out])
    assert os.listdir(out.parent) == ["fig4.png"]
    # the longer assembly window of the two: 12 s + 5 s
    assert "(priority, mutual), t 0-17 s, leader frame" in stdout
    code, stdout, err = plot_cli("--compare", a, b, "--out", out, "--labels", "P,M", "--to", "5")
    assert code == 0, err
    assert "(P, M), t 0-5 s" in stdout


def test_default_labels_disambiguate_equal_modes(plot, mkrun):
    runs = [plot.Run(mkrun("x")), plot.Run(mkrun("y"))]
    assert plot.default_labels(runs) == ["priority (x)", "priority (y)"]


def test_compare_frame_falls_back_to_world_without_a_leader(plot, mkrun):
    r1 = plot.Run(mkrun("lead"))
    r2 = plot.Run(mkrun("none", roles=["independent"] * 3))
    assert plot.compare_frame([r1, r1]) == "leader" and plot.compare_frame([r1, r2]) == "world"
    (right, fwd, up), _ = plot.relative_positions(r1, r1.traj, "leader")
    # wing1 ends in its slot 250 m behind and 200 m right of the leader
    assert right[-1, 1] == pytest.approx(200.0) and fwd[-1, 1] == pytest.approx(-250.0)
    assert np.allclose(right[:, 0], 0) and np.allclose(fwd[:, 0], 0)


def test_help(plot_cli):
    code, out, err = plot_cli("-h")
    assert code == 0 and err == ""
    assert out.startswith("usage: tools/plot RUN") and "--compare" in out and "fig9_min_sep" in out


@pytest.mark.parametrize("args,needles", [
    ([], ["RUN: no run directory given"]),
    (["{d}", "--from", "nan"], ["--from: 'nan' is not a finite number"]),
    (["{d}", "--from", "9", "--to", "3"], ["--from: 9 s must be less than --to 3 s", "[0, 20] s"]),
    (["{d}", "--from", "50"], ["--from: 50 s is not before the run's end", "[0, 20] s"]),
    (["{d}", "--to", "-1"], ["--to: -1 s is not after the run's start"]),
    (["{d}", "--frm", "1"], ["--frm: unknown flag"]),
    (["{d}", "--format", "xml"], ["--format: 'xml'; valid: auto, csv, hdf5"]),
    (["{d}", "--format", "hdf5"], ["trajectory.h5: file not found"]),
    (["{d}", "{d}"], ["one run directory expected"]),
    (["--compare", "{d}"], ["--compare: needs at least two run directories"]),
    (["--compare", "{d}", "{d}"], ["--out: --compare needs --out FILE.png"]),
    (["--compare", "{d}", "{d}", "--out", "{d}/x.jpg"], ["writes one PNG file"]),
    (["--compare", "{d}", "{d}", "--out", "{d}/x.png", "--labels", "a"], ["--labels: 1 labels"]),
    (["{d}/nothere"], ["nothere: not a run directory"]),
])
def test_bad_flags_exit_2_with_one_line_and_write_nothing(plot_cli, mkrun, args, needles):
    d = mkrun()
    before = sorted(os.listdir(d))
    assert_error(plot_cli(*[a.format(d=d) for a in args]), *needles)
    assert sorted(os.listdir(d)) == before


def _break(d, name, text):
    with open(os.path.join(d, name), "w") as f:
        f.write(text)


@pytest.mark.parametrize("breakage,needles", [
    (lambda d: os.remove(os.path.join(d, "run_scene.json")), ["run_scene.json: file not found"]),
    (lambda d: _break(d, "run_scene.json", "{"), ["run_scene.json: invalid JSON"]),
    (lambda d: os.remove(os.path.join(d, "trajectory.csv")),
     ["neither trajectory.csv nor trajectory.h5"]),
    (lambda d: _break(d, "trajectory.csv", "t_s,uav\n"), ["trajectory.csv: line 1: header"]),
    (lambda d: _break(d, "events.jsonl", '{"t_s": 1}\nnot json\n'), ["events.jsonl: line 2"]),
    (lambda d: _break(d, "metrics.json", "[1"), ["metrics.json: invalid JSON"]),
])
def test_bad_files_exit_2_and_write_nothing(plot_cli, mkrun, breakage, needles):
    d = mkrun()
    breakage(d)
    assert_error(plot_cli(d), *needles)
    assert not os.path.exists(os.path.join(d, "plots"))


@pytest.mark.parametrize("png", [None, b"\x89PNG\r\n\x1a\ngarbage", b"GIF89a"])
def test_unreadable_heightmap_exits_2_and_writes_nothing(plot_cli, mkrun, tmp_path, png):
    hm = tmp_path / "hm.png"
    if png is not None:
        hm.write_bytes(png)
    terrain = {"kind": "heightmap", "heightmap": str(hm), "origin_m": [0, 0],
               "size_m": [1000, 1000], "height_min_m": 0, "height_max_m": 500}
    d = mkrun(terrain=terrain)
    assert_error(plot_cli(d), "hm.png")
    assert not os.path.exists(os.path.join(d, "plots"))


def test_existing_figures_are_replaced_only_after_everything_succeeded(plot_cli, mkrun):
    d = mkrun()
    assert plot_cli(d)[0] == 0
    plan = os.path.join(d, "plots", "fig7_plan.png")
    before = open(plan, "rb").read()
    assert_error(plot_cli(d, "--from", "3", "--to", "2"), "--from")
    assert open(plan, "rb").read() == before


def test_out_that_is_a_file(plot_cli, mkrun):
    d = mkrun()
    _break(d, "afile", "x")
    assert_error(plot_cli(d, "--out", os.path.join(d, "afile")), "exists and is not a directory")


# ---- runs made by the simulator


def test_simulator_fig7_run_end_to_end(plot_cli, plot, sim_run):
    d = sim_run("paper_fig7.json")
    code, out, err = plot_cli(d)
    assert code == 0, err
    assert sorted(os.listdir(os.path.join(d, "plots"))) == FIGURES
    pngs_ok(os.path.join(d, "plots", f) for f in FIGURES)
    run = plot.Run(d)
    m = json.load(open(os.path.join(d, "metrics.json")))
    # the zoom ends at the metrics' assembly time plus its margin
    t_asm = m["assembly_time_s"]
    assert f"assembly zoom t 0-{t_asm + max(5, 0.25 * t_asm):g} s" in out
    # the sampled nearest-teammate minimum can only be above the continuous-time one, and at
    # 10 samples a second not by much
    sampled = float(plot.nearest_teammate(run.traj.pos()).min())
    assert m["min_separation_m"] - 1e-6 <= sampled <= 1.05 * m["min_separation_m"]


def test_simulator_fig4_compare_and_slots_in_the_leader_frame(plot_cli, plot, sim_run, tmp_path):
    pri = sim_run("paper_fig4_swap.json")
    mut = sim_run("paper_fig4_swap.json", "--avoidance", "mutual")
    out = tmp_path / "fig4.png"
    code, stdout, err = plot_cli("--compare", pri, mut, "--out", out)
    assert code == 0, err
    assert "(priority, mutual)" in stdout and "leader frame" in stdout
    pngs_ok([out])
    # after assembly each wingman sits in its slot: scene slots_body_m [[-250, 200, 0],
    # [-250, -200, 0]] are (forward, right, up); assembly tolerance 20 m
    run = plot.Run(pri)
    (right, fwd, up), _ = plot.relative_positions(run, run.traj.window(40, 60), "leader")
    assert np.allclose(fwd[:, 1:], -250.0, atol=20) and np.allclose(up[:, 1:], 0.0, atol=20)
    assert np.allclose(right[:, 1], 200.0, atol=20) and np.allclose(right[:, 2], -200.0, atol=20)


@pytest.mark.parametrize("scene", ["ridge_crossing.json", "obstacle_towers.json"])
def test_simulator_terrain_and_obstacle_scenes(plot_cli, sim_run, scene):
    d = sim_run(scene)
    code, out, err = plot_cli(d, "--from", "10", "--to", "60")
    assert code == 0, err
    assert sorted(os.listdir(os.path.join(d, "plots"))) == FIGURES
    assert "t 10-60 s" in out


def test_simulator_run_with_a_broken_heightmap_writes_nothing(plot_cli, sim_run, tmp_path):
    import shutil
    src = sim_run("ridge_crossing.json")
    d = tmp_path / "ridge"
    shutil.copytree(src, d, ignore=shutil.ignore_patterns("plots"))
    scene = json.load(open(d / "run_scene.json"))
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"\x89PNG\r\n\x1a\n\x00")
    scene["terrain"]["heightmap"] = str(bad)
    (d / "run_scene.json").write_text(json.dumps(scene))
    assert_error(plot_cli(d), "bad.png: not a readable PNG heightmap")
    assert not (d / "plots").exists()
