"""tools/plot.py readers: trajectory.csv (uav as scene index or as id, RFC 4180 quoting),
trajectory.h5, run_scene.json, and PNG heightmaps (image row 0 is the north edge)."""
import json
import os

import numpy as np
import pytest

from conftest import COLUMNS, VALUES, scene_dict, synthetic_trajectory, write_csv, write_h5


def read(plot, d, fmt="auto"):
    return plot.Run(d, fmt).traj


def same_traj(a, b):
    assert np.array_equal(a.t_s, b.t_s)
    for c in VALUES:
        assert np.array_equal(a.cols[c], b.cols[c]), c
    assert [a.phase_names[k] for k in a.phase.ravel()] == [b.phase_names[k] for k in b.phase.ravel()]


# ---- CSV


def test_csv_index_column_reads_values_in_tick_by_uav_order(plot, mkrun):
    d = mkrun()
    tr = read(plot, d)
    t, cols, _ = synthetic_trajectory(["lead", "wing1", "wing2"])
    assert tr.ticks == len(t) and tr.n == 3
    assert np.array_equal(tr.t_s, t)
    # row k*n + i of the file is UAV i at tick k
    assert np.allclose(tr.cols["x_m"], cols["x_m"])
    assert np.allclose(tr.cols["y_m"][:, 1], cols["y_m"][:, 1])
    assert tr.cols["y_m"][0, 1] == 400.0 and tr.cols["y_m"][-1, 1] == -200.0
    assert tr.phase_names[:4] == ["assemble", "formation", "disperse", "loiter"]
    assert tr.phase[0, 0] == 0 and tr.phase[-1, 2] == 1


def test_csv_id_column_gives_the_same_trajectory_as_the_index_column(plot, mkrun):
    same_traj(read(plot, mkrun("by_index")), read(plot, mkrun("by_id", uav_column="id")))


def test_csv_quoted_ids_with_comma_quote_and_newline(plot, mkrun):
    ids = ["lead, the", 'wing "1"', "wing\n2"]
    d = mkrun("quoted", ids=ids, uav_column="id")
    text = open(os.path.join(d, "trajectory.csv")).read()
    assert '"lead, the"' in text and '"wing ""1"""' in text  # really RFC 4180 quoted
    tr = read(plot, d)
    ref = read(plot, mkrun("plain", ids=ids, uav_column="index"))
    same_traj(tr, ref)


@pytest.mark.parametrize("ids", [["lead", "wing1", "wing2"], ["lead, the", 'wing "1"', "wing\n2"]])
def test_csv_valid_files_take_the_numpy_path(plot, mkrun, monkeypatch, ids):
    d = mkrun(ids=ids, uav_column="id")

    def no(*a):
        raise AssertionError("the slow csv-module reader was used for a valid file")

    monkeypatch.setattr(plot, "_csv_exact", no)
    assert read(plot, d).ticks == 41


def test_csv_exact_reader_agrees_with_the_numpy_reader(plot, mkrun):
    ids = ["lead, the", 'wing "1"', "wing\n2"]
    d = mkrun(ids=ids, uav_column="id")
    scene = plot.load_scene(os.path.join(d, "run_scene.json"))
    p = os.path.join(d, "trajectory.csv")
    same_traj(plot._csv_exact(p, open(p, "rb").read(), scene), plot._csv_fast(p, scene))


def test_csv_id_that_is_another_uavs_index_is_rejected(plot, mkrun):
    # ids "1", "0": a row must match str(index) or uavs[index].id of ITS OWN index
    d = mkrun(ids=["1", "0"], uav_column="id")
    assert read(plot, d).n == 2  # the ids, in order, are fine
    p = os.path.join(d, "trajectory.csv")
    lines = open(p).read().splitlines(True)
    lines[1], lines[2] = lines[1].replace(",1,", ",0,", 1), lines[2].replace(",0,", ",1,", 1)
    # now row 0 says "0" (its index: fine) and row 1 says "1" (its index: fine) -> still valid
    open(p, "w").writelines(lines)
    assert read(plot, d).n == 2
    lines[1] = lines[1].replace(",0,", ",x,", 1)
    open(p, "w").writelines(lines)
    with pytest.raises(plot.InputError, match=r"line 2: uav 'x' must be 0 or '1'"):
        read(plot, d)


def test_csv_rows_out_of_uav_order_name_the_line(plot, mkrun):
    d = mkrun()
    p = os.path.join(d, "trajectory.csv")
    lines = open(p).read().splitlines(True)
    lines[5], lines[6] = lines[6], lines[5]  # file lines 6 and 7: tick 1's uav 1 and 2 swapped
    open(p, "w").writelines(lines)
    with pytest.raises(plot.InputError, match=r"trajectory.csv: line 6: uav '2' must be 1"):
        read(plot, d)


@pytest.mark.parametrize("bad,match", [
    ("nan", r"line 3: x_m 'nan' is not a finite number"),
    ("abc", r"line 3: x_m 'abc' is not a finite number"),
    ("inf", r"line 3: x_m 'inf' is not a finite number"),
])
def test_csv_bad_number_names_line_and_column(plot, mkrun, bad, match):
    d = mkrun()
    p = os.path.join(d, "trajectory.csv")
    lines = open(p).read().splitlines(True)
    f = lines[2].split(",")
    f[2] = bad
    lines[2] = ",".join(f)
    open(p, "w").writelines(lines)
    with pytest.raises(plot.InputError, match=match):
        read(plot, d)


def test_csv_structure_errors(plot, mkrun):
    d = mkrun()
    p = os.path.join(d, "trajectory.csv")
    good = open(p).read().splitlines(True)
    cases = [
        (["t_s,uav\n"] + good[1:], r"line 1: header must be exactly"),
        (good[:-1], r"122 data rows is not a whole number of ticks of 3 UAVs"),
        (good[:1], r"no data rows"),
        (good[:3] + [good[3].replace(",", ",,", 1)] + good[4:], r"line 4: 18 fields"),
    ]
    # tick 2 stamped with tick 1's time
    bad_t = list(good)
    for k in (7, 8, 9):
        bad_t[k] = good[4 + k - 7].split(",", 1)[0] + "," + good[k].split(",", 1)[1]
    cases.append((bad_t, r"line 8: t_s 0.5 does not increase \(previous tick 0.5\)"))
    for lines, match in cases:
        open(p, "w").writelines(lines)
        with pytest.raises(plot.InputError, match=match):
            read(plot, d)


def test_csv_phases_beyond_the_known_ones_are_kept_by_name(plot, mkrun):
    ids = ["lead", "wing1"]
    ph = [["assemble", "ditched"] if k < 20 else ["formation", "lost"] for k in range(41)]
    tr = read(plot, mkrun(ids=ids, phases=ph))
    known = ["assemble", "formation", "disperse", "loiter", "lost", "removed"]
    assert tr.phase_names == known + ["ditched"]
    assert tr.phase[0, 1] == 6 and tr.phase[30, 1] == 4
    assert tr.phase_mask("ditched")[:20, 1].all() and not tr.phase_mask("ditched")[:, 0].any()


def test_csv_phase_must_be_a_lowercase_word(plot, mkrun):
    ph = [["assemble", "Lost!"]] * 41
    with pytest.raises(plot.InputError, match=r"line 3: phase 'Lost!' is not a lowercase word"):
        read(plot, mkrun(ids=["lead", "wing1"], phases=ph))


# ---- HDF5


def test_h5_reads_the_same_trajectory_as_the_csv(plot, mkrun):
    d = mkrun(fmt="both", uav_column="id")
    same_traj(read(plot, d, "csv"), read(plot, d, "hdf5"))
    assert read(plot, d, "hdf5").source.endswith("trajectory.h5")


def test_h5_phase_names_come_from_the_file(plot, mkrun):
    ph = [["assemble", "lost", "formation"]] * 41
    d = mkrun(fmt="h5", phases=ph)
    tr = read(plot, d)
    assert tr.source.endswith("trajectory.h5")  # auto: no CSV, so the h5
    assert "lost" in tr.phase_names
    assert tr.phase_mask("lost")[:, 1].all() and not tr.phase_mask("lost")[:, [0, 2]].any()


def test_auto_prefers_the_csv_when_both_exist(plot, mkrun):
    d = mkrun(fmt="both")
    assert read(plot, d).source.endswith("trajectory.csv")
    assert read(plot, d, "hdf5").source.endswith("trajectory.h5")
    os.remove(os.path.join(d, "trajectory.csv"))
    with pytest.raises(plot.InputError, match=r"trajectory.csv: file not found \(--format csv\)"):
        read(plot, d, "csv")


def _h5_case(plot, mkrun, edit, match):
    import h5py
    d = mkrun(edit.__name__, fmt="h5")
    with h5py.File(os.path.join(d, "trajectory.h5"), "a") as f:
        edit(f)
    with pytest.raises(plot.InputError, match=match):
        read(plot, d)


def test_h5_errors(plot, mkrun):
    import h5py

    def fmt(f):
        f.attrs["format"] = "uavsim-trajectory/2"

    def missing(f):
        del f["trajectory/yaw_rate_rps"]

    def short(f):
        data = f["trajectory/z_m"][:-1]
        del f["trajectory/z_m"]
        f["trajectory"].create_dataset("z_m", data=data)

    def ids(f):
        del f["uav_ids"]
        f.create_dataset("uav_ids", data=["lead", "wingX", "wing2"],
                         dtype=h5py.string_dtype("utf-8"))

    def order(f):
        f["trajectory/uav_index"][4] = 2

    def phase(f):
        f["trajectory/phase"][0] = 9

    def group(f):
        del f["trajectory"]

    def names(f):
        del f.attrs["phase_names"]

    _h5_case(plot, mkrun, fmt, r"attribute format is 'uavsim-trajectory/2'")
    _h5_case(plot, mkrun, missing, r"/trajectory/yaw_rate_rps: missing")
    _h5_case(plot, mkrun, short, r"/trajectory/z_m: 122 rows, but /trajectory/t_s has 123")
    _h5_case(plot, mkrun, ids, r"/uav_ids .* does not match the ids of run_scene.json")
    _h5_case(plot, mkrun, order, r"uav_index\[4\] is 2, must be 1")
    _h5_case(plot, mkrun, phase, r"phase\[0\] is 9; phase_names has 4 entries")
    _h5_case(plot, mkrun, group, r"trajectory.h5: group /trajectory: missing")
    _h5_case(plot, mkrun, names, r"trajectory.h5: attribute phase_names: missing")


def test_h5_that_is_not_hdf5(plot, mkrun):
    d = mkrun(fmt="h5")
    open(os.path.join(d, "trajectory.h5"), "w").write("not hdf5")
    with pytest.raises(plot.InputError, match=r"trajectory.h5: not a readable HDF5 file"):
        read(plot, d)


# ---- run_scene.json


def test_scene_unknown_keys_are_ignored_and_uavs_sorted_by_index(plot, tmp_path):
    s = scene_dict(["a", "b"])
    s["mission"] = {"loiter_radius_m": 600}
    s["future_key"] = [1, 2]
    s["uavs"].reverse()
    p = tmp_path / "run_scene.json"
    p.write_text(json.dumps(s))
    scene = plot.load_scene(str(p))
    assert [u["id"] for u in scene["uavs"]] == ["a", "b"]


@pytest.mark.parametrize("edit,match", [
    (lambda s: s.pop("uavs"), r"key uavs: must be a non-empty array"),
    (lambda s: s["uavs"][1].pop("color"), r"key uavs\[1\].color: missing"),
    (lambda s: s["uavs"][1].update(color="notacolour"), r"uavs\[1\].color: 'notacolour' is not"),
    (lambda s: s["uavs"][1].update(index=5), r"uavs\[\].index: must be 0..1, each once"),
    (lambda s: s["uavs"][0].update(start_m=[0, 1]), r"uavs\[0\].start_m: must be 3 finite"),
    (lambda s: s.update(obstacles=[{"type": "cone"}]), r"obstacles\[0\].type: must be sphere"),
    (lambda s: s.update(obstacles=[{"type": "cylinder", "center_m": [0, 0], "radius_m": 5}]),
     r"obstacles\[0\].z_min_m: must be a finite number"),
])
def test_scene_errors_name_the_key(plot, tmp_path, edit, match):
    s = scene_dict(["a", "b"])
    edit(s)
    p = tmp_path / "run_scene.json"
    p.write_text(json.dumps(s))
    with pytest.raises(plot.InputError, match=match):
        plot.load_scene(str(p))


def test_scene_invalid_json(plot, tmp_path):
    p = tmp_path / "run_scene.json"
    p.write_text('{"uavs": [')
    with pytest.raises(plot.InputError, match=r"run_scene.json: invalid JSON"):
        plot.load_scene(str(p))


# ---- heightmaps


def terrain(path, **kw):
    t = {"kind": "heightmap", "heightmap": path, "origin_m": [1000.0, 2000.0],
         "size_m": [300.0, 100.0], "height_min_m": 100.0, "height_max_m": 1100.0}
    t.update(kw)
    return t


def test_heightmap_row_0_is_north_16_bit(plot, write_png, tmp_path):
    # 4 wide, 2 tall: the top (north) row is white, the bottom (south) row black
    p = write_png("hm16.png", [[65535] * 4, [0, 0, 0, 32768]], bit_depth=16)
    hm = plot.load_heightmap(terrain(p), str(tmp_path / "run_scene.json"))
    xs, ys = hm.grid()
    assert np.allclose(xs, [1000, 1100, 1200, 1300]) and np.allclose(ys, [2000, 2100])
    assert np.allclose(hm.z[1], 1100.0)  # z[j] is at ys[j]: the north row is the top image row
    assert np.allclose(hm.z[0, :3], 100.0)
    assert hm.z[0, 3] == pytest.approx(100.0 + 1000.0 * 32768 / 65535)
    assert hm.extent() == (1000.0, 1300.0, 2000.0, 2100.0)


def test_heightmap_8_bit_and_grey_palette_scale_to_grey_max(plot, write_png, tmp_path):
    sp = str(tmp_path / "run_scene.json")
    p8 = write_png("hm8.png", [[255, 51], [0, 0]], bit_depth=8)
    hm = plot.load_heightmap(terrain(p8), sp)
    assert np.allclose(hm.z[1], [1100.0, 100.0 + 1000.0 * 51 / 255])
    pal = [(0, 0, 0), (51, 51, 51), (255, 255, 255)]
    pp = write_png("hmp.png", [[2, 1], [0, 0]], bit_depth=8, color_type=3, palette=pal)
    assert np.allclose(plot.load_heightmap(terrain(pp), sp).z, hm.z)


def test_heightmap_relative_path_is_relative_to_the_scene_file(plot, write_png, tmp_path):
    write_png("rel.png", [[0, 0], [65535, 65535]])
    hm = plot.load_heightmap(terrain("rel.png"), str(tmp_path / "run_scene.json"))
    assert np.allclose(hm.z[0], 1100.0) and np.allclose(hm.z[1], 100.0)


def test_heightmap_errors(plot, write_png, tmp_path):
    sp = str(tmp_path / "run_scene.json")
    coloured = write_png("c.png", [[0, 1]], bit_depth=8, color_type=3,
                         palette=[(0, 0, 0), (255, 0, 0)])
    with pytest.raises(plot.InputError, match=r"c.png: heightmap is 2x1 pixels"):
        plot.load_heightmap(terrain(coloured), sp)
    coloured = write_png("c2.png", [[0, 1], [0, 0]], bit_depth=8, color_type=3,
                         palette=[(0, 0, 0), (255, 0, 0)])
    with pytest.raises(plot.InputError, match=r"c2.png: pixel \(1, 0\) is coloured"):
        plot.load_heightmap(terrain(coloured), sp)
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"\x89PNG\r\n\x1a\nnot really")
    with pytest.raises(plot.InputError, match=r"junk.png: not a readable PNG heightmap"):
        plot.load_heightmap(terrain(str(junk)), sp)
    with pytest.raises(plot.InputError, match=r"missing.png: heightmap file not found"):
        plot.load_heightmap(terrain(str(tmp_path / "missing.png")), sp)
    good = write_png("g.png", [[0, 0], [0, 0]])
    with pytest.raises(plot.InputError, match=r"key terrain.height_max_m: must be a number above"):
        plot.load_heightmap(terrain(good, height_max_m=50.0), sp)
    assert plot.load_heightmap({"kind": "flat", "ground_z_m": 0.0}, sp) is None
