"""Fixtures for the tools/plot.py tests: the module itself, the simulator binary (UAVSIM_BIN,
default <repo>/build/uavsim; tests needing it skip when it is absent), a builder of small
hand-made run directories, and a PNG writer that does not use PIL (so the heightmap reader is
not checked against itself)."""
import csv
import importlib.util
import io
import json
import os
import struct
import subprocess
import sys
import zlib

import numpy as np
import pytest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
PLOT_PY = os.path.join(REPO, "tools", "plot.py")
PYTHON = "/usr/bin/python3" if os.access("/usr/bin/python3", os.X_OK) else sys.executable


@pytest.fixture(scope="session")
def plot():
    spec = importlib.util.spec_from_file_location("uavsim_plot", PLOT_PY)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="session")
def uavsim_bin():
    path = os.environ.get("UAVSIM_BIN", os.path.join(REPO, "build", "uavsim"))
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        pytest.skip(f"simulator binary {path} not found (set UAVSIM_BIN, or build it: tools/test)")
    return path


@pytest.fixture(scope="session")
def sim_run(uavsim_bin, tmp_path_factory):
    """sim_run(scene, *flags) -> run directory made by the simulator (cached per session)"""
    cache = {}
    base = tmp_path_factory.mktemp("sim")

    def run(scene, *flags):
        key = (scene,) + flags
        if key not in cache:
            out = base / f"run{len(cache)}"
            cmd = [uavsim_bin, "run", os.path.join(REPO, "scenes", scene), "--out", str(out), "-q",
                   *flags]
            res = subprocess.run(cmd, capture_output=True, text=True)
            assert res.returncode == 0, f"{' '.join(cmd)} failed:\n{res.stderr}"
            cache[key] = str(out)
        return cache[key]

    return run


def run_plot(*args, cwd=None):
    """tools/plot.py as a user runs it: (exit code, stdout, stderr)"""
    res = subprocess.run([PYTHON, PLOT_PY, *map(str, args)], capture_output=True, text=True,
                         cwd=cwd)
    return res.returncode, res.stdout, res.stderr


@pytest.fixture
def plot_cli():
    return run_plot


# ------------------------------------------------------------------------------------------------
# hand-made runs

COLUMNS = ("t_s,uav,x_m,y_m,z_m,pitch_rad,yaw_rad,speed_mps,pitch_rate_rps,yaw_rate_rps,f_l,"
           "f_pitch,f_yaw,target_x_m,target_y_m,target_z_m,phase").split(",")
VALUES = [c for c in COLUMNS if c not in ("t_s", "uav", "phase")]


def synthetic_trajectory(ids, ticks=41, dt=0.5, t_asm=8.0, phases=None):
    """a lead plane flying east at 160 m/s from (0, 0, 1000); wingmen start 400 m abeam and
    close linearly onto slots 250 m behind and 200 m to the side by t_asm. Returns
    (t [T], cols {name: [T, n]}, phase names [T][n])."""
    n = len(ids)
    t = np.arange(ticks) * dt
    lead = np.stack([160.0 * t, np.zeros_like(t), np.full_like(t, 1000.0)], axis=1)
    cols = {c: np.zeros((ticks, n)) for c in VALUES}
    cols["speed_mps"][:] = 160.0
    for i in range(n):
        if i == 0:
            p = lead
            tgt = np.tile([30000.0, 0.0, 1000.0], (ticks, 1))
        else:
            side = 200.0 if i % 2 else -200.0  # slot: right (south) for odd wingmen
            slot = lead + np.array([-250.0 * ((i + 1) // 2), -side, 0.0])
            start = lead + np.array([-250.0 * ((i + 1) // 2), 2 * side, 0.0])
            a = (np.clip(t / t_asm, 0, 1) if t_asm > 0 else np.ones_like(t))[:, None]
            p = start * (1 - a) + slot * a
            tgt = slot
        for k, c in enumerate(("x_m", "y_m", "z_m")):
            cols[c][:, i] = p[:, k]
            cols["target_" + c][:, i] = tgt[:, k]
    cols["yaw_rate_rps"][1::3, 1:] = 0.5235987755982988  # some bang-bang turning
    cols["f_yaw"][1::3, 1:] = 1
    if phases is None:
        phases = [["assemble" if tt < t_asm else "formation"] * n for tt in t]
    return t, cols, phases


def scene_dict(ids, roles=None, terrain=None, obstacles=None, avoidance="priority"):
    palette = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2"]
    roles = roles or (["leader"] + ["wingman"] * (len(ids) - 1))
    uavs = []
    for i, uid in enumerate(ids):
        uavs.append({"id": uid, "index": i, "role": roles[i], "color": palette[i % len(palette)],
                     "collision_radius_m": 50.0, "speed_min_mps": 100.0, "speed_max_mps": 300.0,
                     "pitch_rate_max_rps": 0.5235987755982988,
                     "yaw_rate_max_rps": 0.5235987755982988,
                     "start_m": [0.0, 0.0, 1000.0], "target_m": None})
    return {"scene": "synthetic", "avoidance": avoidance, "dt_s": 0.5, "uavs": uavs,
            "waypoints_m": [[30000.0, 0.0, 1000.0]], "disperse_point_m": None,
            "terrain": terrain or {"kind": "flat", "ground_z_m": 0.0},
            "obstacles": obstacles or []}


def write_csv(path, ids, t, cols, phases, uav_column="index"):
    """rows by tick, then scene index; uav = index or id (csv module quoting: RFC 4180)"""
    n = len(ids)
    buf = io.StringIO(newline="")
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for k in range(len(t)):
        for i in range(n):
            row = [repr(float(t[k])), str(i) if uav_column == "index" else ids[i]]
            row += [repr(float(cols[c][k, i])) for c in VALUES]
            row.append(phases[k][i])
            w.writerow(row)
    with open(path, "w", newline="") as f:
        f.write(buf.getvalue())


def write_h5(path, ids, t, cols, phases, phase_names=("assemble", "formation", "disperse",
                                                        "loiter")):
    """the trajectory.h5 layout the simulator is to write (see tools/plot.py read_trajectory_h5)"""
    import h5py
    n = len(ids)
    T = len(t)
    names = list(phase_names)
    for row in phases:
        for p in row:
            if p not in names:
                names.append(p)
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "uavsim-trajectory/1"
        f.attrs["record_every"] = 1
        f.attrs.create("phase_names", names, dtype=h5py.string_dtype("utf-8"))
        f.create_dataset("uav_ids", data=list(ids), dtype=h5py.string_dtype("utf-8"))
        g = f.create_group("trajectory")

        def put(name, data, dtype, units):
            ds = g.create_dataset(name, data=np.asarray(data).astype(dtype))
            ds.attrs["units"] = units

        put("t_s", np.repeat(t, n), "f8", "s")
        put("uav_index", np.tile(np.arange(n), T), "i4", "1")
        for c in VALUES:
            kind = "i1" if c.startswith("f_") else "f8"
            put(c, cols[c].reshape(-1), kind, "1" if kind == "i1" else c.rsplit("_", 1)[-1])
        put("phase", [names.index(p) for row in phases for p in row], "u1", "1")


@pytest.fixture
def mkrun(tmp_path):
    """mkrun(name, ids=..., uav_column='index'|'id', fmt='csv'|'h5'|'both', metrics=..., ...)
    -> a hand-made run directory (a lead plane and wingmen assembling by t_asm)"""
    def make(name="run", ids=("lead", "wing1", "wing2"), uav_column="index", fmt="csv",
             metrics=None, events=None, t_asm=8.0, ticks=41, terrain=None, obstacles=None,
             phases=None, avoidance="priority", roles=None):
        d = tmp_path / name
        d.mkdir()
        ids = list(ids)
        t, cols, ph = synthetic_trajectory(ids, ticks=ticks, t_asm=t_asm, phases=phases)
        scene = scene_dict(ids, roles=roles, terrain=terrain, obstacles=obstacles,
                           avoidance=avoidance)
        for i in range(len(ids)):
            scene["uavs"][i]["start_m"] = [float(cols[c][0, i]) for c in ("x_m", "y_m", "z_m")]
        (d / "run_scene.json").write_text(json.dumps(scene, indent=1))
        if fmt in ("csv", "both"):
            write_csv(d / "trajectory.csv", ids, t, cols, ph, uav_column)
        if fmt in ("h5", "both"):
            write_h5(d / "trajectory.h5", ids, t, cols, ph)
        m = {"assembly_time_s": t_asm, "min_separation_m": 200.0} if metrics is None else metrics
        (d / "metrics.json").write_text(json.dumps(m))
        ev = events if events is not None else [{"t_s": t_asm, "type": "assembled"}]
        (d / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in ev))
        return str(d)

    return make


# ------------------------------------------------------------------------------------------------
# PNGs written by hand


def png_bytes(rows, bit_depth=16, color_type=0, palette=None):
    """a PNG from a 2-d list of samples (grey, color type 0) or palette indices (color type 3)"""
    h, w = len(rows), len(rows[0])
    raw = b""
    for r in rows:
        if bit_depth == 16:
            raw += b"\x00" + b"".join(struct.pack(">H", v) for v in r)
        else:
            raw += b"\x00" + bytes(r)

    def chunk(tag, data):
        return (struct.pack(">I", len(data)) + tag + data
                + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF))

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, bit_depth,
                                                             color_type, 0, 0, 0))
    if palette is not None:
        png += chunk(b"PLTE", b"".join(bytes(c) for c in palette))
    return png + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


@pytest.fixture
def write_png(tmp_path):
    def write(name, rows, **kw):
        p = tmp_path / name
        p.write_bytes(png_bytes(rows, **kw))
        return str(p)

    return write


# ------------------------------------------------------------------------------------------------
# the uavsim package (tests/python/test_api*.py, test_env*.py)

BUILD_PYTHON = os.path.join(REPO, "build", "python")


@pytest.fixture(scope="session")
def uavsim():
    """the uavsim package from PYTHONPATH (or build/python). Absent: the test is skipped, unless
    UAVSIM_REQUIRE_PYTHON is set (tools/test sets it), when a missing module is a failure."""
    try:
        import uavsim as mod
    except ImportError as first:
        if os.path.isdir(BUILD_PYTHON) and BUILD_PYTHON not in sys.path:
            sys.path.insert(0, BUILD_PYTHON)
        try:
            import uavsim as mod
        except ImportError:
            why = (f"the uavsim Python package is not importable ({first}); build it (tools/build)"
                   f" and run with PYTHONPATH=build/python")
            if os.environ.get("UAVSIM_REQUIRE_PYTHON"):
                pytest.fail(why + " [UAVSIM_REQUIRE_PYTHON is set]", pytrace=False)
            pytest.skip(why)
    return mod


def scene_path(name):
    """a shipped scene file"""
    return os.path.join(REPO, "scenes", name)


@pytest.fixture
def write_scene(tmp_path):
    """write_scene(dict, name='scene.json') -> path of a scene file holding that JSON"""
    def write(data, name="scene.json"):
        p = tmp_path / name
        p.write_text(json.dumps(data, indent=1))
        return str(p)

    return write


def read_trajectory(run_dir):
    """trajectory.csv as {column: numpy array} (phase as str)"""
    with open(os.path.join(run_dir, "trajectory.csv"), newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    cols = {}
    for k, name in enumerate(header):
        vals = [r[k] for r in body]
        if name in ("phase", "uav"):  # uav: the UAV's id
            cols[name] = np.array(vals)
        elif name in ("f_l", "f_pitch", "f_yaw"):
            cols[name] = np.array([int(v) for v in vals])
        else:
            cols[name] = np.array([float(v) for v in vals])
    return cols


@pytest.fixture(scope="session")
def trajectory_reader():
    return read_trajectory
