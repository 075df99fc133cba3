#!/usr/bin/python3
"""tools/plot.py: the paper's figures from uavsim run directories.

    tools/plot RUN [--from S] [--to S] [--out DIR] [--format auto|csv|hdf5]
    tools/plot --compare RUN_A RUN_B [...] --out FILE.png [--labels A,B] [--from S] [--to S]

One run (default DIR = RUN/plots):
  fig7_plan.png            plan view (x east, y north) with terrain and obstacles, plus a zoomed
                           panel on the assembly (paper Fig. 7)
  fig7_3d.png              3-d paths (paper Fig. 6/7)
  fig8_slot_distance.png   each wingman's distance to its formation slot (paper Fig. 8)
  fig9_min_separation.png  each UAV's distance to its nearest teammate, 2 R_o dashed (paper Fig. 9)
  fig5_kinematics.png      speed, pitch rate and yaw rate against the airframe limits (paper Fig. 5)
--compare: the runs side by side in the lead plane's frame, zoomed on the assembly (paper Fig. 4,
priority against mutual avoidance).

A run directory holds run_scene.json and trajectory.csv or trajectory.h5 (metrics.json and
events.jsonl are optional). Bad input prints one line `plot: error: <file or flag>: <what>` and
exits 2 before any file is written: everything is read, checked, drawn and encoded in memory
first, then each PNG is written under a temporary name and renamed.
"""
import csv
import io
import json
import math
import os
import re
import sys
import warnings

try:
    import numpy as np
    import importlib.util as _ilu

    if _ilu.find_spec("matplotlib") is None:  # imported only to draw (see figure_png): a bad flag
        raise ImportError("No module named 'matplotlib'")  # is reported without the 1 s import
except ImportError as _e:  # pragma: no cover - depends on the interpreter that launched us
    # `uavsim plot` runs `python3 plot.py`; a python3 on PATH without numpy/matplotlib (a venv,
    # pyenv) gets one retry with Debian's interpreter, which has them
    if __name__ == "__main__" and os.path.realpath(sys.executable) != os.path.realpath(
            "/usr/bin/python3") and os.access("/usr/bin/python3", os.X_OK):
        os.execv("/usr/bin/python3", ["/usr/bin/python3", os.path.abspath(__file__)] + sys.argv[1:])
    print(f"plot: error: python: {_e}; install python3-numpy and python3-matplotlib", file=sys.stderr)
    sys.exit(2)

# tools/figure_png.py, beside this file (a script's folder is on sys.path; a test loading this
# file by its path needs it added)
_TOOLS_DIR = os.path.dirname(os.path.realpath(__file__))
if _TOOLS_DIR not in sys.path:
    sys.path.insert(0, _TOOLS_DIR)
import figure_png  # noqa: E402

HEADER = ("t_s,uav,x_m,y_m,z_m,pitch_rad,yaw_rad,speed_mps,pitch_rate_rps,yaw_rate_rps,f_l,f_pitch,"
          "f_yaw,target_x_m,target_y_m,target_z_m,phase")
CSV_COLUMNS = HEADER.split(",")
# the per-UAV numeric columns, kept as [ticks, uavs] arrays
VALUE_COLUMNS = [c for c in CSV_COLUMNS if c not in ("t_s", "uav", "phase")]
KNOWN_PHASES = ["assemble", "formation", "disperse", "loiter", "lost", "removed"]  # planner/mission.h kAllPhases
PHASE_WORD = re.compile(r"[a-z][a-z0-9_]*\Z")
H5_FORMAT = "uavsim-trajectory/1"

MAX_POINTS = 20000  # per curve; longer series are thinned (minima kept by block minimum)
PATH_VERTICES = 400000  # all paths of one panel together; more UAVs -> coarser paths
MANY_UAVS = 16  # above this, time series are drawn as swarm bands instead of one line per UAV
FIRST_WINDOW_S = 60.0  # the zoom window when the run never assembles
DPI = 110


class InputError(Exception):
    """bad user input: the message is '<file or flag>: <what is wrong and what is valid>'"""


# ------------------------------------------------------------------------------------------------
# reading


def load_json(path, what="JSON"):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except FileNotFoundError:
        raise InputError(f"{path}: file not found")
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: cannot be read: {e}")
    except json.JSONDecodeError as e:
        raise InputError(f"{path}: invalid {what}: {e}")


def _finite(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _vec(path, key, v, n):
    if not (isinstance(v, list) and len(v) == n and all(_finite(a) for a in v)):
        raise InputError(f"{path}: key {key}: must be {n} finite numbers, not {json.dumps(v)[:60]}")
    return [float(a) for a in v]


def load_scene(path):
    """run_scene.json, checked for the keys the plots use; uavs sorted by scene index"""
    scene = load_json(path)
    if not isinstance(scene, dict):
        raise InputError(f"{path}: must hold a JSON object")
    uavs = scene.get("uavs")
    if not isinstance(uavs, list) or not uavs:
        raise InputError(f"{path}: key uavs: must be a non-empty array")
    from matplotlib.colors import is_color_like
    for k, u in enumerate(uavs):
        if not isinstance(u, dict):
            raise InputError(f"{path}: key uavs[{k}]: must be an object")
        for key in ("index", "color", "collision_radius_m", "role", "start_m"):
            if key not in u:
                raise InputError(f"{path}: key uavs[{k}].{key}: missing")
        if not isinstance(u["index"], int) or isinstance(u["index"], bool):
            raise InputError(f"{path}: key uavs[{k}].index: must be an integer")
        if not is_color_like(u["color"]):
            raise InputError(f"{path}: key uavs[{k}].color: {u['color']!r} is not a colour (#rrggbb)")
        if not (_finite(u["collision_radius_m"]) and u["collision_radius_m"] > 0):
            raise InputError(f"{path}: key uavs[{k}].collision_radius_m: must be a positive number")
        u["start_m"] = _vec(path, f"uavs[{k}].start_m", u["start_m"], 3)
        if u.get("target_m") is not None:
            u["target_m"] = _vec(path, f"uavs[{k}].target_m", u["target_m"], 3)
        u["id"] = str(u.get("id", u["index"]))
    uavs.sort(key=lambda u: u["index"])
    if [u["index"] for u in uavs] != list(range(len(uavs))):
        raise InputError(f"{path}: key uavs[].index: must be 0..{len(uavs) - 1}, each once")
    if len({u["id"] for u in uavs}) != len(uavs):
        raise InputError(f"{path}: key uavs[].id: ids must be unique")
    scene["waypoints_m"] = [_vec(path, f"waypoints_m[{k}]", w, 3)
                            for k, w in enumerate(scene.get("waypoints_m") or [])]
    if scene.get("disperse_point_m") is not None:
        scene["disperse_point_m"] = _vec(path, "disperse_point_m", scene["disperse_point_m"], 3)
    obstacles = scene.get("obstacles") or []
    if not isinstance(obstacles, list):
        raise InputError(f"{path}: key obstacles: must be an array")
    for k, o in enumerate(obstacles):
        _check_obstacle(path, k, o)
    scene["obstacles"] = obstacles
    return scene


def _check_obstacle(path, k, o):
    key = f"obstacles[{k}]"
    kind = o.get("type") if isinstance(o, dict) else None
    if kind == "sphere":
        o["center_m"] = _vec(path, key + ".center_m", o.get("center_m"), 3)
        need = ("radius_m",)
    elif kind == "box":
        o["center_m"] = _vec(path, key + ".center_m", o.get("center_m"), 3)
        o["half_extents_m"] = _vec(path, key + ".half_extents_m", o.get("half_extents_m"), 3)
        need = ()
    elif kind == "cylinder":
        o["center_m"] = _vec(path, key + ".center_m", o.get("center_m"), 2)
        need = ("radius_m", "z_min_m", "z_max_m")
    else:
        raise InputError(f"{path}: key {key}.type: must be sphere, box or cylinder")
    for n in need:
        if not _finite(o.get(n)):
            raise InputError(f"{path}: key {key}.{n}: must be a finite number")


def load_events(path):
    """events.jsonl as a list of dicts ([] when the file is absent)"""
    events = []
    if not os.path.exists(path):
        return events
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.readlines()
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: cannot be read: {e}")
    for k, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            e = json.loads(line)
        except json.JSONDecodeError as err:
            raise InputError(f"{path}: line {k}: invalid JSON: {err}")
        if not isinstance(e, dict) or not _finite(e.get("t_s")):
            raise InputError(f"{path}: line {k}: an event must be an object with a finite t_s")
        events.append(e)
    return events


def load_metrics(path):
    """metrics.json as a dict ({} when the file is absent)"""
    if not os.path.exists(path):
        return {}
    m = load_json(path)
    if not isinstance(m, dict):
        raise InputError(f"{path}: must hold a JSON object")
    return m


class Trajectory:
    """a run's samples: t_s[T]; cols[name] -> [T, n] floats (VALUE_COLUMNS); phase[T, n] codes
    into phase_names. Ticks are rows of every array; UAVs are columns, in scene index order."""

    def __init__(self, source, t_s, cols, phase, phase_names):
        self.source, self.t_s, self.cols, self.phase, self.phase_names = (
            source, t_s, cols, phase, list(phase_names))

    @property
    def ticks(self):
        return self.t_s.shape[0]

    @property
    def n(self):
        return self.phase.shape[1]

    def pos(self):
        """positions [T, n, 3] (x east, y north, z up; m)"""
        return np.stack([self.cols["x_m"], self.cols["y_m"], self.cols["z_m"]], axis=2)

    def target(self):
        return np.stack([self.cols["target_x_m"], self.cols["target_y_m"], self.cols["target_z_m"]],
                        axis=2)

    def phase_mask(self, *names):
        """[T, n] True where the UAV is in one of the named phases"""
        codes = [k for k, p in enumerate(self.phase_names) if p in names]
        return np.isin(self.phase, codes)

    def window(self, t0, t1):
        """the ticks with t0 <= t_s <= t1"""
        k0, k1 = window_slice(self.t_s, t0, t1)
        return Trajectory(self.source, self.t_s[k0:k1], {c: a[k0:k1] for c, a in self.cols.items()},
                          self.phase[k0:k1], self.phase_names)


def _phase_codes(names_per_row, source, first_line):
    """phase strings [rows] -> (codes [rows] int16, names); the 4 known phases keep codes 0..3,
    any other lowercase word is appended in order of first appearance"""
    as_bytes = names_per_row.dtype.kind == "S"
    codes = np.full(names_per_row.shape, -1, dtype=np.int16)
    names = list(KNOWN_PHASES)
    for c, name in enumerate(KNOWN_PHASES):
        codes[names_per_row == (name.encode() if as_bytes else name)] = c
    rest = np.flatnonzero(codes < 0)
    if rest.size:
        uniq, first = np.unique(names_per_row[rest], return_index=True)
        for k in np.argsort(first):
            raw, row = uniq[k], int(rest[first[k]])
            name = raw.decode("utf-8", "replace") if as_bytes else str(raw)
            if not PHASE_WORD.match(name):
                raise InputError(f"{source}: line {first_line(row)}: phase {name!r} is not a "
                                 f"lowercase word (e.g. {', '.join(KNOWN_PHASES)})")
            codes[names_per_row == raw] = len(names)
            names.append(name)
    return codes, names


def _check_order(t, n, source, first_line):
    """rows must come tick by tick: one t_s per tick, strictly increasing"""
    T = t.shape[0] // n
    tt = t.reshape(T, n)
    same = tt == tt[:, :1]
    if not same.all():
        row = int(np.argmin(same.ravel()))
        raise InputError(f"{source}: line {first_line(row)}: t_s {tt.ravel()[row]:g} differs from "
                         f"the tick's first row ({tt[row // n, 0]:g}); rows must be ordered by tick, "
                         f"then by scene index 0..{n - 1}")
    if T > 1:
        up = np.diff(tt[:, 0]) > 0
        if not up.all():
            k = int(np.argmin(up)) + 1
            raise InputError(f"{source}: line {first_line(k * n)}: t_s {tt[k, 0]:g} does not "
                             f"increase (previous tick {tt[k - 1, 0]:g})")
    return tt[:, 0].copy()


def _rows_check(rows, n, source):
    if rows == 0:
        raise InputError(f"{source}: no data rows")
    if rows % n:
        raise InputError(f"{source}: {rows} data rows is not a whole number of ticks of {n} UAVs")


class _Retry(Exception):
    """the fast CSV path met something it cannot judge precisely; the exact reader decides"""


def read_trajectory_csv(path, scene):
    """trajectory.csv -> Trajectory. The `uav` column may hold each row's scene index (today) or the
    UAV's id (quoted per RFC 4180 where needed). numpy's C parser reads the file (it handles RFC
    4180 quotes: doubled quotes, commas and newlines inside them, at no cost to unquoted files);
    anything it cannot judge exactly goes to the csv module, which names the line at fault."""
    try:
        with open(path, "rb") as f:
            buf = f.read()
    except OSError as e:
        raise InputError(f"{path}: cannot be read: {e}")
    nl = buf.find(b"\n")
    header = (buf[:nl] if nl >= 0 else buf).rstrip(b"\r").decode("utf-8", "replace")
    if header != HEADER:
        raise InputError(f"{path}: line 1: header must be exactly {HEADER!r}")
    try:
        return _csv_fast(path, scene)
    except _Retry:
        return _csv_exact(path, buf, scene)


def _csv_fast(path, scene):
    ids = [u["id"].encode("utf-8") for u in scene["uavs"]]
    n = len(ids)
    # byte strings (latin-1 maps every byte to one character and back, so UTF-8 ids survive);
    # one byte wider than any valid value, so a truncated longer value never matches one
    uav_w = max(max(len(i) for i in ids), len(str(n - 1))) + 1
    dtype = [(c, "f8") for c in CSV_COLUMNS]
    dtype[1] = ("uav", f"S{uav_w}")
    dtype[-1] = ("phase", "S32")
    try:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "input contained no data": judged below
            # from the path: numpy reads a file faster than a BytesIO of it
            a = np.loadtxt(path, delimiter=",", skiprows=1, dtype=dtype, ndmin=1,
                           encoding="latin1", quotechar='"')
    except (ValueError, UnicodeDecodeError):
        raise _Retry()
    rows = a.shape[0]
    if rows == 0 or rows % n:
        raise _Retry()
    T = rows // n
    uav = a["uav"]
    by_index = uav == np.tile(np.array([str(i).encode() for i in range(n)]), T)
    if not by_index.all():
        by_id = uav == np.tile(np.array(ids), T)
        if not (by_index | by_id).all():
            raise _Retry()
    if (np.char.str_len(a["phase"]) >= 32).any():
        raise _Retry()
    for c in CSV_COLUMNS:
        if c not in ("uav", "phase") and not np.isfinite(a[c]).all():
            raise _Retry()
    try:
        codes, names = _phase_codes(a["phase"], path, lambda r: r + 2)
        t = _check_order(a["t_s"], n, path, lambda r: r + 2)
    except InputError:  # blank lines would make r + 2 wrong: let the exact reader say where
        raise _Retry()
    cols = {c: a[c].reshape(T, n) for c in VALUE_COLUMNS}
    return Trajectory(path, t, cols, codes.reshape(T, n), names)


def _csv_exact(path, buf, scene):
    ids = [u["id"] for u in scene["uavs"]]
    n = len(ids)
    try:
        text = buf.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(f"{path}: not UTF-8 text: {e}")
    reader = csv.reader(io.StringIO(text, newline=""), strict=True)
    next(reader)  # the header, already checked
    nums, phases, lines = [], [], []
    prev = reader.line_num
    try:
        for row in reader:
            line, prev = prev + 1, reader.line_num  # a record may span lines (quoted newlines)
            if not row:
                continue
            if len(row) != len(CSV_COLUMNS):
                raise InputError(f"{path}: line {line}: {len(row)} fields; the header has "
                                 f"{len(CSV_COLUMNS)}")
            i = len(lines) % n
            if row[1] != str(i) and row[1] != ids[i]:
                raise InputError(f"{path}: line {line}: uav {row[1]!r} must be {i} or {ids[i]!r} "
                                 f"(uavs[{i}] of run_scene.json): rows are ordered by tick, then "
                                 f"by scene index")
            nums.append(row[:1] + row[2:-1])
            phases.append(row[-1])
            lines.append(line)
    except csv.Error as e:
        raise InputError(f"{path}: line {reader.line_num}: malformed CSV: {e}")
    _rows_check(len(lines), n, path)
    try:
        a = np.array(nums, dtype=np.float64)
        ok = np.isfinite(a)
    except ValueError:
        ok = None
    if ok is None or not ok.all():
        for r, row in enumerate(nums):
            for k, v in enumerate(row):
                try:
                    good = math.isfinite(float(v))
                except ValueError:
                    good = False
                if not good:
                    col = CSV_COLUMNS[0] if k == 0 else CSV_COLUMNS[k + 1]
                    raise InputError(f"{path}: line {lines[r]}: {col} {v!r} is not a finite number")
    T = len(lines) // n
    codes, names = _phase_codes(np.array(phases), path, lambda r: lines[r])
    t = _check_order(a[:, 0], n, path, lambda r: lines[r])
    cols = {c: a[:, k + 1].reshape(T, n) for k, c in enumerate(VALUE_COLUMNS)}
    return Trajectory(path, t, cols, codes.reshape(T, n), names)


def _h5_str(v):
    if isinstance(v, bytes):
        return v.decode("utf-8")
    if isinstance(v, np.ndarray) and v.shape == ():
        return _h5_str(v[()])
    return str(v)


def read_trajectory_h5(path, scene):
    """trajectory.h5 -> Trajectory: group /trajectory with one 1-D dataset per CSV column (uav as
    uav_index, phase as a code into the root attribute phase_names); root attribute format."""
    try:
        import h5py
    except ImportError as e:
        raise InputError(f"{path}: reading HDF5 needs h5py (python3-h5py): {e}")
    try:
        f = h5py.File(path, "r")
    except (OSError, ValueError) as e:
        raise InputError(f"{path}: not a readable HDF5 file: {e}")
    n = len(scene["uavs"])
    with f:
        fmt = _h5_str(f.attrs.get("format", ""))
        if fmt != H5_FORMAT:
            raise InputError(f"{path}: attribute format is {fmt!r}; this tool reads {H5_FORMAT!r}")
        g = f.get("trajectory")
        if not isinstance(g, h5py.Group):
            raise InputError(f"{path}: group /trajectory: missing")
        names = ["t_s", "uav_index"] + VALUE_COLUMNS + ["phase"]
        data, rows = {}, None
        for name in names:
            ds = g.get(name)
            if not isinstance(ds, h5py.Dataset) or ds.ndim != 1 or ds.dtype.kind not in "iuf":
                raise InputError(f"{path}: dataset /trajectory/{name}: missing or not a 1-D numeric "
                                 f"dataset")
            if rows is None:
                rows = ds.shape[0]
            elif ds.shape[0] != rows:
                raise InputError(f"{path}: dataset /trajectory/{name}: {ds.shape[0]} rows, but "
                                 f"/trajectory/t_s has {rows}")
            data[name] = ds[()]
        if "phase_names" not in f.attrs:
            raise InputError(f"{path}: attribute phase_names: missing")
        phase_names = [_h5_str(p) for p in np.atleast_1d(f.attrs["phase_names"])]
        ids = None
        if "uav_ids" in f:
            ids = [_h5_str(s) for s in f["uav_ids"][()]]
    _rows_check(rows, n, path)
    T = rows // n
    want = [u["id"] for u in scene["uavs"]]
    if ids is not None and ids != want:
        raise InputError(f"{path}: dataset /uav_ids {ids[:4]} does not match the ids of "
                         f"run_scene.json {want[:4]}")
    bad = data["uav_index"].astype(np.int64) != np.tile(np.arange(n), T)
    if bad.any():
        r = int(np.argmax(bad))
        raise InputError(f"{path}: /trajectory/uav_index[{r}] is {data['uav_index'][r]}, must be "
                         f"{r % n}: rows are ordered by tick, then by scene index")
    ph = data["phase"].astype(np.int64)
    bad = (ph < 0) | (ph >= len(phase_names))
    if bad.any():
        r = int(np.argmax(bad))
        raise InputError(f"{path}: /trajectory/phase[{r}] is {ph[r]}; phase_names has "
                         f"{len(phase_names)} entries")
    for name in ["t_s"] + VALUE_COLUMNS:
        fin = np.isfinite(data[name])
        if not fin.all():
            r = int(np.argmin(fin))
            raise InputError(f"{path}: /trajectory/{name}[{r}] is not finite")
    t = _check_order(data["t_s"].astype(np.float64), n, path, lambda r: f"row {r}")
    cols = {c: data[c].astype(np.float64).reshape(T, n) for c in VALUE_COLUMNS}
    return Trajectory(path, t, cols, ph.astype(np.int16).reshape(T, n), phase_names)


def find_trajectory(run_dir, fmt):
    """the trajectory file to read: the CSV when both exist, unless fmt says hdf5"""
    csv_path = os.path.join(run_dir, "trajectory.csv")
    h5_path = os.path.join(run_dir, "trajectory.h5")
    if fmt == "csv" or (fmt == "auto" and os.path.isfile(csv_path)):
        if not os.path.isfile(csv_path):
            raise InputError(f"{csv_path}: file not found (--format csv)")
        return csv_path, read_trajectory_csv
    if not os.path.isfile(h5_path):
        if fmt == "hdf5":
            raise InputError(f"{h5_path}: file not found (--format hdf5)")
        raise InputError(f"{run_dir}: neither trajectory.csv nor trajectory.h5 found")
    return h5_path, read_trajectory_h5


class Heightmap:
    """z[j, i] (m) at x = x0 + sx i / (nx - 1), y = y0 + sy j / (ny - 1): row 0 is the SOUTH edge
    here, while the PNG's row 0 is its north edge (as in sim/heightmap.cpp)"""

    def __init__(self, path, origin_m, size_m, z):
        self.path, self.origin_m, self.size_m, self.z = path, origin_m, size_m, z

    def grid(self):
        ny, nx = self.z.shape
        xs = self.origin_m[0] + self.size_m[0] * np.arange(nx) / (nx - 1)
        ys = self.origin_m[1] + self.size_m[1] * np.arange(ny) / (ny - 1)
        return xs, ys

    def extent(self):
        x0, y0 = self.origin_m
        return x0, x0 + self.size_m[0], y0, y0 + self.size_m[1]


def load_heightmap(terrain, scene_path):
    """a heightmap terrain block of run_scene.json -> Heightmap (None for flat ground)"""
    if not isinstance(terrain, dict) or terrain.get("kind", "flat") != "heightmap":
        return None
    key = "terrain"
    path = terrain.get("heightmap")
    if not isinstance(path, str) or not path:
        raise InputError(f"{scene_path}: key {key}.heightmap: must be a PNG path")
    if not os.path.isabs(path):
        path = os.path.join(os.path.dirname(os.path.abspath(scene_path)), path)
    origin = _vec(scene_path, key + ".origin_m", terrain.get("origin_m", [0, 0]), 2)
    size = _vec(scene_path, key + ".size_m", terrain.get("size_m"), 2)
    if min(size) <= 0:
        raise InputError(f"{scene_path}: key {key}.size_m: must be positive")
    hmin, hmax = terrain.get("height_min_m", 0.0), terrain.get("height_max_m")
    if not (_finite(hmin) and _finite(hmax) and hmax > hmin):
        raise InputError(f"{scene_path}: key {key}.height_max_m: must be a number above "
                         f"height_min_m")
    try:
        from PIL import Image
    except ImportError as e:
        raise InputError(f"{path}: reading a heightmap needs PIL (python3-pil): {e}")
    try:
        with Image.open(path) as im:
            im.load()
            if im.format != "PNG":
                raise InputError(f"{path}: heightmap is {im.format}, a PNG is expected")
            w, h = im.size
            if min(w, h) < 2 or max(w, h) > 4096:
                raise InputError(f"{path}: heightmap is {w}x{h} pixels; 2x2 to 4096x4096 are valid")
            if im.mode in ("I", "I;16", "I;16B", "I;16L"):  # 16-bit grey
                g = np.asarray(im, dtype=np.float64) / 65535.0
            else:  # 1..8-bit grey, grey + alpha, palette, RGB: pixels must be grey
                rgb = np.asarray(im.convert("RGB"), dtype=np.float64)
                grey = (rgb[..., 0] == rgb[..., 1]) & (rgb[..., 0] == rgb[..., 2])
                if not grey.all():
                    r, c = np.unravel_index(int(np.argmin(grey)), grey.shape)
                    raise InputError(f"{path}: pixel ({c}, {r}) is coloured; a heightmap must be "
                                     f"grayscale")
                g = rgb[..., 0] / 255.0
    except FileNotFoundError:
        raise InputError(f"{path}: heightmap file not found ({scene_path} key {key}.heightmap)")
    except InputError:
        raise
    except Exception as e:  # PIL raises many kinds on corrupt files
        raise InputError(f"{path}: not a readable PNG heightmap: {e}")
    if g.max() > 1.0 or g.min() < 0.0:
        raise InputError(f"{path}: grey values outside 0..65535")
    z = hmin + (hmax - hmin) * g[::-1]  # image row 0 is the north edge: flip to south-first
    return Heightmap(path, origin, size, np.ascontiguousarray(z))


class Run:
    """one run directory, read and checked"""

    def __init__(self, run_dir, fmt="auto"):
        if not os.path.isdir(run_dir):
            raise InputError(f"{run_dir}: not a run directory (no such directory)")
        self.dir = run_dir
        self.scene_path = os.path.join(run_dir, "run_scene.json")
        self.scene = load_scene(self.scene_path)
        path, reader = find_trajectory(run_dir, fmt)
        self.traj = reader(path, self.scene)
        self.events = load_events(os.path.join(run_dir, "events.jsonl"))
        self.metrics = load_metrics(os.path.join(run_dir, "metrics.json"))
        self.heightmap = load_heightmap(self.scene.get("terrain"), self.scene_path)

    @property
    def uavs(self):
        return self.scene["uavs"]

    def name(self):
        return self.scene.get("scene") or os.path.basename(os.path.normpath(self.dir))


# ------------------------------------------------------------------------------------------------
# analysis: pure functions on arrays


def parse_time(flag, text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        v = float("nan")
    if not math.isfinite(v):
        raise InputError(f"{flag}: {text!r} is not a finite number of seconds")
    return v


def check_window(t_from, t_to, t_s, source):
    """the window [t_from, t_to] (None = the run's start/end) checked against a run's ticks t_s;
    returns (t0, t1). Errors name the flag and the valid range."""
    first, last = float(t_s[0]), float(t_s[-1])
    rng = f"the run {source} covers [{first:g}, {last:g}] s"
    t0 = first if t_from is None else t_from
    t1 = last if t_to is None else t_to
    if t_from is not None and t_from >= (last if t_to is None else t_to):
        if t_to is None:
            raise InputError(f"--from: {t_from:g} s is not before the run's end; {rng}")
        raise InputError(f"--from: {t_from:g} s must be less than --to {t_to:g} s; {rng}")
    if t_to is not None and t_to <= first:
        raise InputError(f"--to: {t_to:g} s is not after the run's start; {rng}")
    if t_from is not None and t_from > last:
        raise InputError(f"--from: {t_from:g} s is after the run's end; {rng}")
    k0, k1 = window_slice(t_s, t0, t1)
    if k1 <= k0:
        raise InputError(f"{'--from' if t_from is not None else '--to'}: the window "
                         f"[{t0:g}, {t1:g}] s holds no recorded tick; {rng}")
    return t0, t1


def window_slice(t_s, t0, t1):
    """tick index range [k0, k1) of the ticks with t0 <= t_s <= t1 (t_s increasing)"""
    return int(np.searchsorted(t_s, t0, "left")), int(np.searchsorted(t_s, t1, "right"))


def assembly_time(metrics, events):
    """(t_s, where from) of the formation's assembly: metrics.json, else the first 'assembled'
    event, else (None, None)"""
    t = metrics.get("assembly_time_s")
    if _finite(t):
        return float(t), "metrics.json"
    for e in events:
        if e.get("type") == "assembled":
            return float(e["t_s"]), "events.jsonl"
    return None, None


def zoom_window(t_first, t_last, t_asm):
    """the assembly window: from the start until assembly plus a margin of max(5 s, 25 %) that
    shows the formed-up formation, or the first FIRST_WINDOW_S when the run never assembles"""
    if t_asm is None:
        end = t_first + FIRST_WINDOW_S
    else:
        end = t_asm + max(5.0, 0.25 * (t_asm - t_first))
    return t_first, min(end, t_last)


def bbox(xs, ys, pad_frac=0.06, min_pad=50.0):
    """(x0, x1, y0, y1) around the finite points, padded by pad_frac of the larger side (at least
    min_pad metres), so a point on the edge is not drawn on the frame"""
    xs = np.asarray(xs, dtype=float).ravel()
    ys = np.asarray(ys, dtype=float).ravel()
    ok = np.isfinite(xs) & np.isfinite(ys)
    xs, ys = xs[ok], ys[ok]
    if xs.size == 0:
        return -1.0, 1.0, -1.0, 1.0
    x0, x1, y0, y1 = xs.min(), xs.max(), ys.min(), ys.max()
    pad = max(min_pad, pad_frac * max(x1 - x0, y1 - y0))
    return float(x0 - pad), float(x1 + pad), float(y0 - pad), float(y1 + pad)


def fit_aspect(box, aspect):
    """box grown about its centre (never shrunk) so that width / height == aspect"""
    x0, x1, y0, y1 = box
    w, h = x1 - x0, y1 - y0
    if w < aspect * h:
        w = aspect * h
    else:
        h = w / aspect
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    return cx - w / 2, cx + w / 2, cy - h / 2, cy + h / 2


def box_union(*boxes):
    boxes = [b for b in boxes if b is not None]
    return (min(b[0] for b in boxes), max(b[1] for b in boxes), min(b[2] for b in boxes),
            max(b[3] for b in boxes))


def leader_frame(pos, lead_pos, lead_yaw):
    """world positions pos [T, n, 3] -> (forward, right, up) [T, n] in the lead plane's heading
    frame: forward along its horizontal heading (yaw from +x east towards +y north), right
    horizontal to the right of it, up vertical; origin at the lead plane"""
    d = pos - lead_pos[:, None, :]
    c, s = np.cos(lead_yaw)[:, None], np.sin(lead_yaw)[:, None]
    forward = d[..., 0] * c + d[..., 1] * s
    right = d[..., 0] * s - d[..., 1] * c
    return forward, right, d[..., 2]


def _walk(best, q, j, tgt, step, sk, sp, sg, sorig, qkey, qpos):
    """advance every query q (flat tick*n+uav index into best) through the sorted candidates
    j, j+step, ... while they stay in group tgt and their key gap is below the query's best"""
    N = sk.size
    while q.size:
        jc = np.clip(j, 0, N - 1)  # out of range fails the group test below, or j != jc
        ok = np.flatnonzero((j == jc) & (sg[jc] == tgt) & (step * (sk[jc] - qkey) < best[q]))
        q, j, tgt, qkey, qpos = q[ok], j[ok], tgt[ok], qkey[ok], qpos[ok]
        d = np.sqrt(((sp[j] - qpos) ** 2).sum(axis=1))
        d[sorig[j] == q] = np.inf  # not itself
        best[q] = np.minimum(best[q], d)
        j = j + step


def _sorted_by(group, key, pos):
    order = np.lexsort((key, group))
    return order, group[order], key[order], pos[order]


def nearest_teammate(pos, strip_m=None):
    """distance [T, n] from each UAV to its nearest teammate at each tick (inf when n < 2).

    Exact, and not O(n^2) per tick. Points are sorted by (tick, strip along axis b, coordinate
    along axis a), a and b being the axes of largest spread and strips strip_m wide. Each UAV walks
    outwards in its own and the two adjacent strips, stopping once the gap along a alone reaches
    the nearest distance found so far; any UAV whose nearest teammate is farther than strip_m
    (which the strips could miss) then walks the whole tick sorted along a. Every walk of every
    tick advances together as one numpy array. strip_m defaults to the 99th percentile of the
    nearest distances on a sample of ticks, so that few UAVs need the fallback."""
    T, n, _ = pos.shape
    N = T * n
    best = np.full(N, np.inf)
    if n < 2:
        return best.reshape(T, n)
    spread = (pos.max(axis=1) - pos.min(axis=1)).max(axis=0)
    a, b = np.argsort(-spread, kind="stable")[:2]
    flat = pos.reshape(N, 3)
    key = flat[:, a]
    tick = np.repeat(np.arange(T), n)
    ids = np.arange(N)
    if strip_m is None:
        sample = np.unique(np.linspace(0, T - 1, min(T, 16)).astype(int))
        d = nearest_teammate(pos[sample], strip_m=np.inf)
        strip_m = float(np.percentile(d, 99)) if np.isfinite(d).all() else np.inf
        strip_m = max(strip_m, 1e-3)
    if math.isfinite(strip_m):
        s = np.floor((flat[:, b] - flat[:, b].min()) / strip_m).astype(np.int64)
        S = int(s.max()) + 2  # strip s+1 of a tick never reaches the next tick's strip 0
        gid = tick * S + s
        order, sg, sk, sp = _sorted_by(gid, key, flat)
        # where (group, key) would sort: the float composite need not be exact, since every walk
        # goes both ways from the split and judges by the true key gap
        k0, kr = key.min(), max(float(np.ptp(key)), 1e-9) * 1.001
        comp = sg + (sk - k0) / kr
        for o in (0, -1, 1):  # its own strip first: the bound it finds prunes the others
            tgt = gid + o
            start = np.searchsorted(comp, tgt + (key - k0) / kr)
            _walk(best, ids, start, tgt, 1, sk, sp, sg, order, key, flat)
            _walk(best, ids, start - 1, tgt, -1, sk, sp, sg, order, key, flat)
    far = np.flatnonzero(best > strip_m) if math.isfinite(strip_m) else ids
    if far.size:  # the plain sweep along a, tick by tick, for what the strips may have missed
        order, sg, sk, sp = _sorted_by(tick, key, flat)
        rank = np.empty(N, dtype=np.int64)
        rank[order] = ids
        for step in (1, -1):
            _walk(best, far, rank[far] + step, tick[far], step, sk, sp, sg, order, key[far],
                  flat[far])
    return best.reshape(T, n)


def stride_for(T, n=1, budget=MAX_POINTS):
    """index stride so that n curves of T samples hold at most `budget` points together"""
    return max(1, -(-(T * n) // budget))


def thin_index(T, stride):
    """sample indices 0, stride, ... plus the last one, so a thinned path still reaches its end"""
    idx = np.arange(0, T, stride)
    if T and idx[-1] != T - 1:
        idx = np.append(idx, T - 1)
    return idx


def block_min(t, v, stride):
    """(t, v) reduced to one point per block of `stride` samples, keeping each block's minimum
    (and its time), so a thinned separation curve never hides a close approach"""
    if stride == 1:
        return t, v
    m = (len(v) // stride) * stride
    tb = [t[:m].reshape(-1, stride)]
    vb = [v[:m].reshape(-1, stride)]
    rows = np.arange(vb[0].shape[0])
    k = np.argmin(np.where(np.isnan(vb[0]), np.inf, vb[0]), axis=1)
    tt, vv = tb[0][rows, k], vb[0][rows, k]
    if m < len(v):  # the tail block
        j = m + int(np.argmin(np.where(np.isnan(v[m:]), np.inf, v[m:])))
        tt, vv = np.append(tt, t[j]), np.append(vv, v[j])
    return tt, vv


# ------------------------------------------------------------------------------------------------
# drawing helpers


def uav_label(u):
    return f"{u['id']} ({u['role']})"


def window_text(t0, t1):
    return f"t {t0:g}-{t1:g} s"


def paths_collection(x, y, colors, lw, z=None, alpha=1.0):
    """one artist for all paths: x, y (and z) are [T, n]; thinned to PATH_VERTICES in all (a
    quarter of that in 3-d, where every vertex is projected in Python-side matplotlib code)"""
    from matplotlib.collections import LineCollection
    T, n = x.shape
    budget = PATH_VERTICES if z is None else PATH_VERTICES // 4
    idx = thin_index(T, stride_for(T, n, budget) if n > 1 else stride_for(T))
    if z is None:
        segs = np.stack([x[idx], y[idx]], axis=2).transpose(1, 0, 2)
        return LineCollection(segs, colors=colors, linewidths=lw, alpha=alpha)
    from mpl_toolkits.mplot3d.art3d import Line3DCollection
    segs = np.stack([x[idx], y[idx], z[idx]], axis=2).transpose(1, 0, 2)
    return Line3DCollection(segs, colors=colors, linewidths=lw, alpha=alpha)


def terrain_cmap():
    """matplotlib's 'terrain' without its blue low end, which would read as water"""
    from matplotlib.colors import LinearSegmentedColormap
    import matplotlib as mpl
    base = mpl.colormaps["terrain"]
    return LinearSegmentedColormap.from_list("land", base(np.linspace(0.25, 1.0, 256)))


def draw_terrain(ax, hm, with_lines=True):
    """filled height contours of the heightmap; returns the mappable for a colorbar"""
    xs, ys = hm.grid()
    z = hm.z
    step = max(1, -(-max(z.shape) // 400))  # contouring more than 400 samples a side adds nothing
    xs, ys, z = xs[::step], ys[::step], z[::step, ::step]
    levels = np.linspace(float(z.min()), float(z.max()) + 1e-9, 12)
    cs = ax.contourf(xs, ys, z, levels=levels, cmap=terrain_cmap(), alpha=0.6, zorder=0)
    if with_lines:
        ax.contour(xs, ys, z, levels=levels, colors="0.35", linewidths=0.35, alpha=0.6, zorder=0.5)
    return cs


def draw_obstacles(ax, scene):
    """obstacles in plan: circles for cylinders and spheres, rectangles for boxes"""
    from matplotlib.patches import Circle, Rectangle
    patches = []
    for o in scene["obstacles"]:
        c = o["center_m"]
        if o["type"] == "box":
            h = o["half_extents_m"]
            p = Rectangle((c[0] - h[0], c[1] - h[1]), 2 * h[0], 2 * h[1])
        else:
            p = Circle((c[0], c[1]), o["radius_m"])
        p.set(facecolor="0.45", edgecolor="0.1", alpha=0.55, hatch="///", lw=1.0, zorder=2)
        ax.add_patch(p)
        patches.append(p)
    return patches


def obstacles_box(scene):
    xs, ys = [], []
    for o in scene["obstacles"]:
        c = o["center_m"]
        hx, hy = (o["half_extents_m"][:2] if o["type"] == "box" else (o["radius_m"],) * 2)
        xs += [c[0] - hx, c[0] + hx]
        ys += [c[1] - hy, c[1] + hy]
    return (min(xs), max(xs), min(ys), max(ys)) if xs else None


def scene_points(scene):
    """(x, y) of the scene's markers: starts, targets, waypoints, dispersal point"""
    pts = [u["start_m"] for u in scene["uavs"]]
    pts += [u["target_m"] for u in scene["uavs"] if u.get("target_m") is not None]
    pts += scene["waypoints_m"]
    if scene.get("disperse_point_m") is not None:
        pts.append(scene["disperse_point_m"])
    a = np.array(pts, dtype=float)
    return a[:, 0], a[:, 1]


def draw_markers(ax, scene, small, three_d=False):
    """start circles, target triangles, waypoint crosses, the dispersal square (paper Fig. 7)"""
    uavs = scene["uavs"]
    colors = [u["color"] for u in uavs]
    s = 6 if small else 60

    def pts(a):
        a = np.asarray(a, dtype=float).reshape(-1, 3)
        return (a[:, 0], a[:, 1], a[:, 2]) if three_d else (a[:, 0], a[:, 1])

    ax.scatter(*pts([u["start_m"] for u in uavs]), s=s, facecolors="none", edgecolors=colors,
               linewidths=1.3, marker="o", zorder=4)
    tg = [u for u in uavs if u.get("target_m") is not None]
    if tg:
        ax.scatter(*pts([u["target_m"] for u in tg]), s=s * 1.2, facecolors="none",
                   edgecolors=[u["color"] for u in tg], linewidths=1.3, marker="^", zorder=4)
    if scene["waypoints_m"]:
        ax.scatter(*pts(scene["waypoints_m"]), s=45, c="0.2", marker="x", zorder=4)
    if scene.get("disperse_point_m") is not None:
        ax.scatter(*pts(scene["disperse_point_m"]), s=90, facecolors="none", edgecolors="k",
                   linewidths=1.5, marker="s", zorder=4)


def marker_handles(scene, extra=()):
    from matplotlib.lines import Line2D
    h = [Line2D([], [], ls="", marker="o", mfc="none", mec="0.2", label="start")]
    if any(u.get("target_m") is not None for u in scene["uavs"]):
        h.append(Line2D([], [], ls="", marker="^", mfc="none", mec="0.2", label="target area"))
    if scene["waypoints_m"]:
        h.append(Line2D([], [], ls="", marker="x", color="0.2", label="waypoint"))
    if scene.get("disperse_point_m") is not None:
        h.append(Line2D([], [], ls="", marker="s", mfc="none", mec="k", label="dispersal point"))
    if scene["obstacles"]:
        from matplotlib.patches import Patch
        h.append(Patch(facecolor="0.45", edgecolor="0.1", alpha=0.55, hatch="///", label="obstacle"))
    return h + list(extra)


def uav_handles(scene):
    from matplotlib.lines import Line2D
    uavs = scene["uavs"]
    if len(uavs) > MANY_UAVS:
        return [Line2D([], [], color="0.4", lw=0.8, label=f"paths of {len(uavs)} UAVs")]
    return [Line2D([], [], color=u["color"], lw=1.6, label=uav_label(u)) for u in uavs]


def legend_row(fig, gs_cell, handles, ncol):
    """a legend in its own axes below the panels, so it never covers data"""
    ax = fig.add_subplot(gs_cell)
    ax.axis("off")
    ax.legend(handles=handles, loc="center", ncol=ncol, fontsize=8, frameon=False,
              handlelength=1.8, columnspacing=1.4)
    return ax


def write_atomic(path, data):
    try:
        figure_png.write_atomic(path, data, f"{path}.tmp{os.getpid()}")
    except OSError as e:
        raise InputError(f"{path}: cannot be written: {e.strerror or e}")


# ------------------------------------------------------------------------------------------------
# figures of one run


def plan_frame(scene, tr, explicit_window):
    """frame of the whole plan view: the paths in the window, plus the scene's markers and
    obstacles when the whole run is shown"""
    full = bbox(tr.cols["x_m"], tr.cols["y_m"])
    if not explicit_window:
        full = box_union(full, bbox(*scene_points(scene)), obstacles_box(scene))
    return full


def choose_zoom(run, tr, explicit_window):
    """the assembly panel: (window (t0, t1), frame box) or (None, None), and why not.
    The window runs from the start until assembly plus a margin (zoom_window), clipped to the
    ticks shown; the frame holds every position in it (and the starts, if the window opens at the
    run's start). No panel when the run starts assembled, when the window misses the ticks shown,
    or when the frame would not be much smaller than the whole view."""
    t_first, t_last = float(run.traj.t_s[0]), float(run.traj.t_s[-1])
    t_asm = run_t_asm(run)
    if t_asm is not None and t_asm <= t_first + 1e-9:
        return None, None, "no assembly zoom: assembled at the start"
    z0, z1 = zoom_window(t_first, t_last, t_asm)
    z0, z1 = max(z0, float(tr.t_s[0])), min(z1, float(tr.t_s[-1]))
    k0, k1 = window_slice(tr.t_s, z0, z1)
    if k1 - k0 < 2:
        return None, None, "no assembly zoom: the assembly is outside --from/--to"
    zt = tr.window(z0, z1)
    zb = bbox(zt.cols["x_m"], zt.cols["y_m"], pad_frac=0.08)
    if z0 <= t_first + 1e-9:
        uavs = run.uavs
        zb = box_union(zb, bbox([u["start_m"][0] for u in uavs], [u["start_m"][1] for u in uavs],
                                pad_frac=0.08))
    full = plan_frame(run.scene, tr, explicit_window)
    if (zb[1] - zb[0]) > 0.6 * (full[1] - full[0]) and (zb[3] - zb[2]) > 0.6 * (full[3] - full[2]):
        return None, None, "no assembly zoom: it would show most of the plan view"
    return (z0, z1), zb, ""


def fig_plan(run, tr, zoom, zoom_box, explicit_window):
    """paper Fig. 7 in plan: (a) the whole run, (b) zoomed on the assembly window `zoom` ((t0, t1)
    or None) framed on zoom_box (see choose_zoom). Terrain contours with a colorbar and obstacles
    are drawn under the paths."""
    scene, uavs = run.scene, run.uavs
    n = len(uavs)
    small = n > MANY_UAVS
    colors = [u["color"] for u in uavs]
    lw = 0.5 if small else 1.3
    x, y = tr.cols["x_m"], tr.cols["y_m"]
    full = plan_frame(scene, tr, explicit_window)
    full_aspect = min(max((full[1] - full[0]) / (full[3] - full[2]), 0.8), 2.6)
    panels = [("full", full, full_aspect)]
    zb = None
    if zoom is not None:
        za = min(max((zoom_box[1] - zoom_box[0]) / (zoom_box[3] - zoom_box[2]), 0.8), 2.0)
        zb = fit_aspect(zoom_box, za)
        panels.append(("zoom", zb, za))
    height = 5.2
    widths = [height * a for _, _, a in panels]
    scale = min(1.0, 15.0 / sum(widths))
    handles = uav_handles(scene) + marker_handles(
        scene, _assembled_handle() if zb is not None and run_t_asm(run) is not None else ())
    ncol = min(len(handles), 6)
    legend_h = 0.28 * (-(-len(handles) // ncol)) + 0.25
    fig = figure_png.new_figure(
        figsize=(sum(widths) * scale + 1.3, height * scale + legend_h + 0.6), layout="constrained")
    gs = fig.add_gridspec(2, len(panels), width_ratios=[w for w in widths],
                          height_ratios=[height * scale, legend_h])
    mappable = None
    axes = []
    for k, (kind, box, aspect) in enumerate(panels):
        ax = fig.add_subplot(gs[0, k])
        axes.append(ax)
        if run.heightmap is not None:
            mappable = draw_terrain(ax, run.heightmap)
        draw_obstacles(ax, scene)
        if kind == "full":
            ax.add_collection(paths_collection(x, y, colors, lw))
            title = f"(a) {run.name()}: plan view"
            if explicit_window:
                title += f", {window_text(tr.t_s[0], tr.t_s[-1])}"
        else:
            zt = tr.window(*zoom)
            ax.add_collection(paths_collection(zt.cols["x_m"], zt.cols["y_m"], colors, lw * 1.2))
            t_asm = run_t_asm(run)
            if t_asm is not None and zoom[0] <= t_asm <= zoom[1]:
                k_asm = min(int(np.searchsorted(tr.t_s, t_asm)), tr.ticks - 1)
                ax.scatter(x[k_asm], y[k_asm], s=18 if not small else 5, c=colors, zorder=5,
                           edgecolors="k", linewidths=0.5)
                title = f"(b) assembly: {window_text(*zoom)} (assembled at {t_asm:g} s)"
            else:
                title = f"(b) first {zoom[1] - zoom[0]:g} s ({window_text(*zoom)}; no assembly)"
            # where (b) lies in (a)
            from matplotlib.patches import Rectangle
            axes[0].add_patch(Rectangle((box[0], box[2]), box[1] - box[0], box[3] - box[2],
                                        fill=False, ls="--", lw=1.0, ec="k", zorder=6))
            axes[0].annotate("(b)", (box[1], box[3]), xytext=(3, 3), textcoords="offset points",
                             fontsize=8)
        draw_markers(ax, scene, small)
        b = fit_aspect(box, aspect)
        ax.set_xlim(b[0], b[1])
        ax.set_ylim(b[2], b[3])
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x east (m)")
        ax.set_ylabel("y north (m)")
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.25)
        ax.ticklabel_format(useOffset=False, style="plain")
    if mappable is not None:
        cb = fig.colorbar(mappable, ax=axes, shrink=0.85, pad=0.01)
        cb.set_label("terrain height (m)")
    legend_row(fig, gs[1, :], handles, ncol)
    return fig


def _assembled_handle():
    from matplotlib.lines import Line2D
    return [Line2D([], [], ls="", marker="o", mfc="0.6", mec="k", ms=5, label="at assembly")]


def run_t_asm(run):
    return assembly_time(run.metrics, run.events)[0]


def fig_3d(run, tr, explicit_window):
    """paper Fig. 6/7: the 3-d paths with starts, targets, waypoints and the dispersal point"""
    scene, uavs = run.scene, run.uavs
    n = len(uavs)
    small = n > MANY_UAVS
    colors = [u["color"] for u in uavs]
    x, y, z = tr.cols["x_m"], tr.cols["y_m"], tr.cols["z_m"]
    fig = figure_png.new_figure(figsize=(9, 7.2), layout="constrained")
    # mplot3d sorts artists by depth, which puts a terrain surface over the paths: draw in a
    # fixed order instead (terrain, obstacles, paths, markers)
    ax = fig.add_subplot(projection="3d", computed_zorder=False)
    # limits from the paths (and the markers when the whole run is shown)
    xs_, ys_, zs_ = [x.ravel()], [y.ravel()], [z.ravel()]
    if not explicit_window:
        px, py = scene_points(scene)
        pz = np.array([p[2] for p in ([u["start_m"] for u in uavs]
                                      + [u["target_m"] for u in uavs if u.get("target_m")]
                                      + scene["waypoints_m"]
                                      + ([scene["disperse_point_m"]] if scene.get(
                                          "disperse_point_m") else []))])
        xs_.append(px)
        ys_.append(py)
        zs_.append(pz)
        for o in scene["obstacles"]:
            zs_.append(np.array(_obstacle_z(o)))
    bx = bbox(np.concatenate(xs_), np.concatenate(ys_))
    zz = np.concatenate(zs_)
    z0, z1 = float(zz.min()), float(zz.max())
    # mplot3d does not clip: the terrain is cropped to the frame, which it then must fit in
    surface = _terrain_crop(run.heightmap, bx) if run.heightmap is not None else None
    if surface is not None:
        z0, z1 = min(z0, float(surface[2].min())), max(z1, float(surface[2].max()))
    zp = max(50.0, 0.08 * (z1 - z0))
    zlim = (z0 - zp, z1 + zp)
    ax.set_xlim(bx[0], bx[1])
    ax.set_ylim(bx[2], bx[3])
    ax.set_zlim(*zlim)
    if surface is not None:
        ax.plot_surface(*surface, cmap=terrain_cmap(), alpha=0.5, linewidth=0, antialiased=False,
                        rcount=64, ccount=64, zorder=0)
    for o in scene["obstacles"]:
        _obstacle_3d(ax, o, zlim)
    ax.add_collection3d(paths_collection(x, y, colors, 0.5 if small else 1.3, z=z))
    draw_markers(ax, scene, small, three_d=True)
    wx, wy = bx[1] - bx[0], bx[3] - bx[2]
    ax.set_box_aspect((1.0, min(max(wy / wx, 0.3), 1.5), 0.45))
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
    ax.set_zlabel("z up (m, exaggerated)")
    title = f"{run.name()}: trajectories"
    if explicit_window:
        title += f", {window_text(tr.t_s[0], tr.t_s[-1])}"
    ax.set_title(title)
    handles = uav_handles(scene) + marker_handles(scene)
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(0.0, 1.0), ncol=1,
              framealpha=0.8)
    return fig


def _terrain_crop(hm, box):
    """(X, Y, Z) of the heightmap samples inside box, at most ~60 a side (None if < 2x2)"""
    xs, ys = hm.grid()
    ix = np.flatnonzero((xs >= box[0]) & (xs <= box[1]))
    iy = np.flatnonzero((ys >= box[2]) & (ys <= box[3]))
    if ix.size < 2 or iy.size < 2:
        return None
    step = max(1, -(-max(ix.size, iy.size) // 60))
    ix, iy = ix[::step], iy[::step]
    X, Y = np.meshgrid(xs[ix], ys[iy])
    return X, Y, hm.z[np.ix_(iy, ix)]


def _obstacle_z(o):
    if o["type"] == "cylinder":
        return o["z_min_m"], o["z_max_m"]
    h = o["radius_m"] if o["type"] == "sphere" else o["half_extents_m"][2]
    return o["center_m"][2] - h, o["center_m"][2] + h


def _obstacle_3d(ax, o, zlim):
    kw = dict(color="0.45", alpha=0.35, linewidth=0, zorder=1)
    if o["type"] == "cylinder":
        lo, hi = max(o["z_min_m"], zlim[0]), min(o["z_max_m"], zlim[1])
        if lo >= hi:
            return
        a, zz = np.meshgrid(np.linspace(0, 2 * np.pi, 24), [lo, hi])
        c, r = o["center_m"], o["radius_m"]
        ax.plot_surface(c[0] + r * np.cos(a), c[1] + r * np.sin(a), zz, **kw)
    elif o["type"] == "sphere":
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 20), np.linspace(0, np.pi, 12))
        c, r = o["center_m"], o["radius_m"]
        ax.plot_surface(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v),
                        c[2] + r * np.cos(v), **kw)
    else:
        c, h = np.array(o["center_m"]), np.array(o["half_extents_m"])
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        p = c + corners * h
        p[:, 2] = np.clip(p[:, 2], *zlim)
        for i in range(8):
            for j in range(i + 1, 8):
                if np.count_nonzero(corners[i] != corners[j]) == 1:
                    ax.plot(*zip(p[i], p[j]), color="0.3", lw=1.0)


def _band(ax, t, values, color, label):
    """many UAVs: the median and the 5-95 % and min-max bands across UAVs, per tick"""
    p = np.nanpercentile(values, [0, 5, 50, 95, 100], axis=1)
    ax.fill_between(t, p[0], p[4], color=color, alpha=0.15, lw=0, label=f"{label}: min-max")
    ax.fill_between(t, p[1], p[3], color=color, alpha=0.35, lw=0, label=f"{label}: 5-95 %")
    ax.plot(t, p[2], color=color, lw=1.2, label=f"{label}: median")


def fig_slot_distance(run, tr):
    """paper Fig. 8: each wingman's distance to its slot in the assemble and formation phases,
    on a linear and a log scale (the log one shows the few-metre tracking error after assembly)"""
    uavs = run.uavs
    wing = [u["index"] for u in uavs if u["role"] == "wingman"]
    fig = figure_png.new_figure(figsize=(9, 6.6), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    t = tr.t_s
    if not wing:
        for ax in axes:
            ax.text(0.5, 0.5, "no wingmen in this run: no formation slots", ha="center",
                    va="center", transform=ax.transAxes)
        axes[0].set_title("wingmen: distance to formation slot")
        axes[1].set_xlabel("t (s)")
        return fig
    d = np.linalg.norm(tr.pos()[:, wing] - tr.target()[:, wing], axis=2)
    d[~tr.phase_mask("assemble", "formation")[:, wing]] = np.nan
    idx = thin_index(len(t), stride_for(len(t)))
    t_asm = run_t_asm(run)
    tol = (run.scene.get("mission") or {}).get("assembly_tolerance_m", 20.0)
    for k, ax in enumerate(axes):
        if len(wing) > MANY_UAVS:
            _band(ax, t[idx], d[idx], "tab:blue", f"{len(wing)} wingmen")
        else:
            for j, i in enumerate(wing):
                ax.plot(t[idx], d[idx, j], color=uavs[i]["color"], lw=1.2, label=uav_label(uavs[i]))
        if t_asm is not None and t[0] <= t_asm <= t[-1]:
            ax.axvline(t_asm, color="k", ls=":", lw=1, label=f"assembled ({t_asm:g} s)")
        ax.grid(alpha=0.3)
    axes[1].axhline(tol, color="k", ls="--", lw=1, label=f"assembly tolerance {tol:g} m")
    axes[1].set_yscale("log")
    pos_d = d[np.isfinite(d) & (d > 0)]
    if pos_d.size:
        axes[1].set_ylim(max(0.1, float(pos_d.min()) * 0.7), float(pos_d.max()) * 1.5)
    axes[0].set_ylabel("distance to slot (m)")
    axes[1].set_ylabel("distance to slot (m, log)")
    axes[1].set_xlabel("t (s)")
    axes[0].set_title("wingmen: distance to their formation slot (assemble and formation phases)")
    axes[0].legend(fontsize=7, ncol=3, loc="upper right")
    axes[1].legend(handles=axes[1].get_legend_handles_labels()[0][-1:], fontsize=7,
                   loc="upper right")
    return fig


def fig_min_separation(run, tr, nearest):
    """paper Fig. 9: each UAV's distance to its nearest teammate, 2 R_o dashed, collisions
    crossed; for many UAVs the swarm minimum and percentile bands instead of one line each"""
    uavs = run.uavs
    n = len(uavs)
    fig = figure_png.new_figure(figsize=(9, 4.8), layout="constrained")
    ax = fig.add_subplot()
    t = tr.t_s
    if n < 2:
        ax.text(0.5, 0.5, "a single UAV: no separation", ha="center", transform=ax.transAxes)
        return fig
    stride = stride_for(len(t))
    if n > MANY_UAVS:
        idx = thin_index(len(t), stride)
        _band(ax, t[idx], nearest[idx], "tab:blue", "nearest teammate")
        tt, dd = block_min(t, nearest.min(axis=1), stride)
        ax.plot(tt, dd, color="tab:red", lw=1.2, label="swarm minimum")
    else:
        for u in uavs:
            tt, dd = block_min(t, nearest[:, u["index"]], stride)
            ax.plot(tt, dd, color=u["color"], lw=1.2, label=uav_label(u))
    r = np.array([u["collision_radius_m"] for u in uavs])
    # 2 R_o = r_i + r_j: the smallest sum each UAV can meet (one line when all radii are equal)
    two_r = sorted({float(r[i] + np.delete(r, i).min()) for i in range(n)})
    for th in two_r[:3]:
        ax.axhline(th, color="tab:red", ls="--", lw=1.2, label=f"2 R_o = {th:g} m")
    coll = [e for e in run.events if e.get("type") == "collision" and e.get("kind", "uav") == "uav"
            and t[0] <= e["t_s"] <= t[-1]]
    if coll:
        ax.scatter([e["t_s"] for e in coll], [e.get("separation_m", 0.0) for e in coll],
                   color="#e60000", marker="x", s=50, zorder=5, label="collision")
    m = run.metrics
    title = "minimum distance to teammates (sampled each recorded tick)"
    if _finite(m.get("min_separation_m")) and _finite(m.get("min_separation_time_s")) and \
            t[0] <= m["min_separation_time_s"] <= t[-1]:
        pair = "-".join(str(p) for p in (m.get("min_separation_pair") or []))
        title += (f"; continuous-time minimum {m['min_separation_m']:.1f} m"
                  f"{' (' + pair + ')' if pair else ''} at {m['min_separation_time_s']:.1f} s")
        ax.scatter([m["min_separation_time_s"]], [m["min_separation_m"]], marker="v", s=40,
                   color="k", zorder=6, label="continuous-time minimum")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("distance to nearest teammate (m)")
    ax.set_title(title, fontsize=9)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=3 if n <= MANY_UAVS else 2, loc="best")
    return fig


def rate_limits(uavs, key):
    """[n] each UAV's limit for a rate (inf where run_scene.json gives none)"""
    return np.array([float(u.get(key, np.inf)) for u in uavs])


def block_extreme(v, stride):
    """[T, n] -> [ceil(T / stride), n]: per block of ticks the sample of largest magnitude (with
    its sign), so thinning never hides a rate at or beyond its limit"""
    if stride == 1:
        return v
    T, n = v.shape
    pad = (-T) % stride
    vp = np.concatenate([v, np.zeros((pad, n))]) if pad else v
    vb = vp.reshape(-1, stride, n)
    k = np.abs(vb).argmax(axis=1)
    return np.take_along_axis(vb, k[:, None, :], axis=1)[:, 0, :]


def fig_kinematics(run, tr):
    """paper Fig. 5's point in numbers: speed, pitch rate and yaw rate against each UAV's limits.
    Under the trend matrix (eq. 4) a rate is -limit, 0 or +limit, which as lines is a solid block,
    so the rates are strips (one row per UAV, colour = rate / its limit, beyond the limit in
    black), and the bottom panel gives the largest |rate| / limit over the UAVs against 1."""
    from matplotlib.colors import ListedColormap
    uavs = run.uavs
    n = len(uavs)
    t = tr.t_s
    T = len(t)
    fig = figure_png.new_figure(figsize=(9, 9.6), layout="constrained")
    strip_h = min(2.6, max(1.3, 0.25 * n))
    axes = fig.subplots(4, 1, sharex=True, height_ratios=[2.4, strip_h, strip_h, 2.0])
    # speed against its range
    ax = axes[0]
    idx = thin_index(T, stride_for(T))
    v = tr.cols["speed_mps"]
    if n > MANY_UAVS:
        _band(ax, t[idx], v[idx], "tab:blue", f"{n} UAVs")
        ax.legend(fontsize=7, loc="lower right", ncol=3)
    else:
        for u in uavs:
            ax.plot(t[idx], v[idx, u["index"]], color=u["color"], lw=1.0, label=uav_label(u))
        ax.legend(fontsize=7, ncol=min(n, 5), loc="lower right")
    lo, hi = rate_limits(uavs, "speed_min_mps"), rate_limits(uavs, "speed_max_mps")
    lo[~np.isfinite(lo)] = -np.inf
    for lim in sorted({float(a) for a in np.concatenate([lo, hi]) if np.isfinite(a)})[:6]:
        ax.axhline(lim, color="k", ls="--", lw=1)
    speed_out = int(((v < lo - 1e-9) | (v > hi + 1e-9)).sum())
    ax.set_ylabel("speed (m/s)")
    ax.grid(alpha=0.3)
    # rate strips, at most 400 columns (a column at least ~2 px wide), each the extreme of its
    # ticks, so a single tick beyond the limit still shows
    stride = stride_for(T, budget=400)
    dt = float(np.median(np.diff(t))) if T > 1 else 1.0
    ratio_max = {}
    over = ListedColormap(["black"])
    mappable = None
    for ax, col, key, name in ((axes[1], "pitch_rate_rps", "pitch_rate_max_rps", "pitch rate"),
                               (axes[2], "yaw_rate_rps", "yaw_rate_max_rps", "yaw rate")):
        lim = rate_limits(uavs, key)
        r = tr.cols[col] / lim[None, :]
        ratio_max[name] = np.abs(r).max(axis=1)
        rb = block_extreme(r, stride)
        # a column is a block of `stride` ticks, each dt long (the last one may hold fewer)
        ext = (t[0], t[0] + rb.shape[0] * stride * dt, n - 0.5, -0.5)
        kw = dict(aspect="auto", interpolation="nearest", extent=ext)
        mappable = ax.imshow(rb.T, cmap="RdBu_r", vmin=-1, vmax=1, **kw)
        beyond = np.ma.masked_where(np.abs(rb.T) <= 1 + 1e-9, np.ones_like(rb.T))
        if beyond.count():
            ax.imshow(beyond, cmap=over, **kw)
        ax.set_xlim(t[0], t[-1])
        ax.set_ylim(n - 0.5, -0.5)
        if n <= MANY_UAVS:
            ax.set_yticks(range(n), [u["id"] for u in uavs], fontsize=7)
        else:
            ax.set_ylabel("UAV index")
        ax.set_title(f"{name} / limit, per UAV (black: beyond its limit)", fontsize=8, loc="left")
    cb = fig.colorbar(mappable, ax=axes[1:3], shrink=0.9, pad=0.01)
    cb.set_label("rate / limit")
    # the largest |rate| / limit over the UAVs, per block of at least 1 s (per tick it would only
    # flicker between 0 and 1), drawn as steps
    ax = axes[3]
    bstride = max(stride, int(round(1.0 / dt)) if dt > 0 else 1)
    top = max([1.0] + [float(rm.max()) for rm in ratio_max.values()])
    log = top > 4
    floor = 0.05
    for name, color in (("pitch rate", "tab:purple"), ("yaw rate", "tab:orange")):
        vb = block_extreme(ratio_max[name][:, None], bstride)[:, 0]
        tb_ = t[::bstride]
        vb = np.maximum(vb, floor) if log else vb
        ax.step(np.append(tb_, t[-1]), np.append(vb, vb[-1]), where="post", color=color, lw=1.0,
                label=f"max |{name}| / limit, per {bstride * dt:.3g} s")
    ax.axhline(1.0, color="k", ls="--", lw=1, label="limit")
    if log:
        ax.set_yscale("log")
        ax.set_ylim(floor * 0.8, top * 1.5)
    else:
        ax.set_ylim(0, max(1.15, top * 1.05))
    ax.set_ylabel("|rate| / limit")
    ax.legend(fontsize=7, loc="upper right", ncol=3)
    ax.grid(alpha=0.3)
    ax.set_xlabel("t (s)")
    rates_out = int(sum((np.abs(tr.cols[c] / rate_limits(uavs, k)[None, :]) > 1 + 1e-9).sum()
                        for c, k in (("pitch_rate_rps", "pitch_rate_max_rps"),
                                     ("yaw_rate_rps", "yaw_rate_max_rps"))))
    verdict = ("every sample inside its limits" if speed_out + rates_out == 0 else
               f"{speed_out} speed and {rates_out} rate samples beyond their limits")
    axes[0].set_title(f"{run.name()}: speed and turn rates against each UAV's limits (dashed); "
                      f"{verdict}", fontsize=9)
    return fig


# ------------------------------------------------------------------------------------------------
# --compare: paper Fig. 4


def compare_frame(runs):
    """'leader' when every run has a lead plane (positions are then drawn in its heading frame),
    else 'world'"""
    return "leader" if all(any(u["role"] == "leader" for u in r.uavs) for r in runs) else "world"


def relative_positions(run, tr, frame):
    """(horizontal a, horizontal b, vertical) [T, n] for the compare view: in the leader frame
    (right, forward, up) relative to the lead plane, else (x east, y north, z up)"""
    if frame == "leader":
        lead = next(u["index"] for u in run.uavs if u["role"] == "leader")
        pos = tr.pos()
        fwd, right, up = leader_frame(pos, pos[:, lead], tr.cols["yaw_rad"][:, lead])
        tpos = tr.target()
        tf, tr_, tu = leader_frame(tpos, pos[:, lead], tr.cols["yaw_rad"][:, lead])
        return (right, fwd, up), (tr_, tf, tu)
    return ((tr.cols["x_m"], tr.cols["y_m"], tr.cols["z_m"]),
            (tr.cols["target_x_m"], tr.cols["target_y_m"], tr.cols["target_z_m"]))


def fig_compare(runs, labels, window, explicit_window):
    """paper Fig. 4: the runs side by side on one shared frame and scale. Top row: plan; bottom
    row: seen from behind (height), where the paper's point shows: under priority the senior
    wingman flies straight and level while the junior climbs out of its way; under mutual
    avoidance both dodge."""
    from matplotlib.ticker import MaxNLocator
    frame = compare_frame(runs)
    cols = []
    for run in runs:
        t0 = max(window[0], float(run.traj.t_s[0]))
        t1 = min(window[1], float(run.traj.t_s[-1]))
        tr = run.traj.window(t0, t1)
        (a, b, c), (ta, tb, tc) = relative_positions(run, tr, frame)
        cols.append((run, tr, a, b, c, ta, tb, tc))
    # one frame for all: every UAV in the window, and the wingmen's slots at its end (the lead
    # plane's own target is its next waypoint, far ahead)
    def slots(run, ta, tb):
        wing = [u["index"] for u in run.uavs if u["role"] == "wingman"]
        return bbox(ta[-1:, wing], tb[-1:, wing], 0.08, 30.0) if wing else None

    plan = box_union(*[box_union(bbox(a, b, 0.08, 30.0), slots(run, ta, tb))
                       for run, _, a, b, _, ta, tb, _ in cols])
    side = box_union(*[bbox(a, c, 0.08, 30.0) for _, _, a, _, c, _, _, _ in cols])
    pw, ph = plan[1] - plan[0], plan[3] - plan[2]
    sh = max(side[3] - side[2], 0.25 * ph)
    mid = (side[2] + side[3]) / 2  # a flat side view is given the height its row has anyway
    side = (plan[0], plan[1], mid - sh / 2, mid + sh / 2)
    col_w = 4.6
    k = len(runs)
    plan_h = min(max(col_w * ph / pw, 2.5), 7.0)
    side_h = min(max(col_w * sh / pw, 1.4), 3.5)
    n_handles = min(len(runs[0].uavs), MANY_UAVS) + 4
    legend_h = 0.3 * -(-n_handles // max(2, int((col_w * k + 0.8) / 1.7))) + 0.2
    fig = figure_png.new_figure(figsize=(col_w * k + 0.8, plan_h + side_h + legend_h + 1.2), layout="constrained")
    gs = fig.add_gridspec(3, k, height_ratios=[plan_h, side_h, legend_h])
    if frame == "leader":
        xl, yl, zl = "right of lead plane (m)", "forward of lead plane (m)", "up from lead plane (m)"
        frame_text = ("the lead plane's frame: forward along its heading, right horizontal; "
                      "lead plane at (0, 0)")
        rows_text = "top: plan, bottom: seen from behind"
    else:
        xl, yl, zl = "x east (m)", "y north (m)", "z up (m)"
        frame_text = "the world frame (not every run has a lead plane)"
        rows_text = "top: plan, bottom: seen from the south"
    ax0 = None
    for j, ((run, tr, a, b, c, ta, tb, tc), label) in enumerate(zip(cols, labels)):
        axp = fig.add_subplot(gs[0, j], sharex=ax0, sharey=ax0)
        axs = fig.add_subplot(gs[1, j], sharex=axp)
        if ax0 is None:
            ax0, ax_side0 = axp, axs
        else:
            axs.sharey(ax_side0)
        colors = [u["color"] for u in run.uavs]
        small = len(run.uavs) > MANY_UAVS
        for ax, v, tv in ((axp, b, tb), (axs, c, tc)):
            ax.add_collection(paths_collection(a, v, colors, 0.6 if small else 1.5))
            ax.scatter(a[0], v[0], s=50, facecolors="none", edgecolors=colors, lw=1.3, zorder=4)
            ax.scatter(a[-1], v[-1], s=22, c=colors, edgecolors="k", lw=0.5, zorder=5)
            wing = [u["index"] for u in run.uavs if u["role"] == "wingman"]
            if wing:
                ax.scatter(ta[-1, wing], tv[-1, wing], s=60, marker="x", c="k", lw=1.2, zorder=6)
            if frame == "leader":
                ax.scatter([0], [0], marker="^" if ax is axp else "o", s=70, c="k", zorder=6)
            ax.grid(alpha=0.3)
            ax.set_aspect("equal", adjustable="box")
            ax.xaxis.set_major_locator(MaxNLocator(6))
        m = run.metrics
        info = []
        t_asm = run_t_asm(run)
        info.append(f"assembled at {t_asm:g} s" if t_asm is not None else "not assembled")
        if _finite(m.get("min_separation_m")):
            info.append(f"min separation {m['min_separation_m']:.0f} m")
        axp.set_title(f"{label}\n{', '.join(info)}", fontsize=10)
        axp.set_xlabel(xl)
        axs.set_xlabel(xl)
        if j == 0:
            axp.set_ylabel(yl)
            axs.set_ylabel(zl)
        else:
            axp.tick_params(labelleft=False)
            axs.tick_params(labelleft=False)
    ax0.set_xlim(plan[0], plan[1])
    ax0.set_ylim(plan[2], plan[3])
    ax_side0.set_ylim(side[2], side[3])
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color=u["color"], lw=1.6, label=uav_label(u))
               for u in runs[0].uavs[:MANY_UAVS]]
    handles += [Line2D([], [], ls="", marker="o", mfc="none", mec="0.2", label="start of window"),
                Line2D([], [], ls="", marker="o", mfc="0.6", mec="k", label="end of window")]
    if any(u["role"] == "wingman" for r in runs for u in r.uavs):
        handles.append(Line2D([], [], ls="", marker="x", color="k", label="slot at end"))
    if frame == "leader":
        handles.append(Line2D([], [], ls="", marker="^", color="k", label="lead plane"))
    legend_row(fig, gs[2, :], handles, min(len(handles), max(2, int(fig.get_figwidth() / 1.7))))
    fig.suptitle(f"{' vs '.join(labels)}, {window_text(*window)}; {rows_text}\n"
                 f"positions in {frame_text}", fontsize=10)
    return fig


# ------------------------------------------------------------------------------------------------
# command line


USAGE = """\
usage: tools/plot RUN [--from S] [--to S] [--out DIR] [--format auto|csv|hdf5]
       tools/plot --compare RUN_A RUN_B [...] --out FILE.png [--labels A,B,...] [--from S] [--to S]

The paper's figures from uavsim run directories (run_scene.json plus trajectory.csv or .h5).

One run, into DIR (default RUN/plots):
  fig7_plan.png            plan view with terrain and obstacles, and a zoomed panel on the
                           assembly (start until assembly plus a margin; else the first 60 s)
  fig7_3d.png              3-d paths (paper Fig. 6/7)
  fig8_slot_distance.png   wingmen's distance to their formation slots (paper Fig. 8)
  fig9_min_separation.png  distance to the nearest teammate against 2 R_o (paper Fig. 9)
  fig5_kinematics.png      speed, pitch rate and yaw rate against the limits (paper Fig. 5)
--compare: the runs side by side in the lead plane's frame (forward, right) and from behind,
zoomed on the assembly, like the paper's Fig. 4 (priority against mutual avoidance).

options:
  --from S, --to S    only the ticks with S_from <= t_s <= S_to (seconds, inside the run)
  --out PATH          output directory (one run) or PNG file (--compare)
  --labels A,B,...    one label per run for --compare (default: each run's avoidance mode)
  --format F          auto (trajectory.csv if present, else trajectory.h5), csv or hdf5
  -h, --help          this text
Exit status 0 on success, 2 on bad input (one line 'plot: error: ...'; nothing is written)."""


def parse_args(argv):
    """argv (without the program name) -> dict of options; InputError on anything invalid"""
    opts = {"runs": [], "from": None, "to": None, "out": None, "labels": None, "format": "auto",
            "compare": False, "help": False}
    valued = {"--from": "from", "--to": "to", "--out": "out", "--labels": "labels",
              "--format": "format"}
    k = 0
    while k < len(argv):
        a = argv[k]
        flag, eq, val = a.partition("=") if a.startswith("--") else (a, "", "")
        if flag in ("-h", "--help"):
            opts["help"] = True
        elif flag == "--compare":
            opts["compare"] = True
        elif flag in valued:
            if not eq:
                if k + 1 >= len(argv):
                    raise InputError(f"{flag}: needs a value")
                k += 1
                val = argv[k]
            opts[valued[flag]] = val
        elif a.startswith("-") and len(a) > 1 and not _is_number(a):
            raise InputError(f"{a}: unknown flag; valid: --from, --to, --out, --compare, --labels, "
                             f"--format, -h")
        else:
            opts["runs"].append(a)
        k += 1
    if opts["help"]:
        return opts
    if opts["format"] not in ("auto", "csv", "hdf5"):
        raise InputError(f"--format: {opts['format']!r}; valid: auto, csv, hdf5")
    for f in ("from", "to"):
        if opts[f] is not None:
            opts[f] = parse_time(f"--{f}", opts[f])
    if opts["compare"]:
        if len(opts["runs"]) < 2:
            raise InputError("--compare: needs at least two run directories")
        if not opts["out"]:
            raise InputError("--out: --compare needs --out FILE.png")
        if not opts["out"].lower().endswith(".png"):
            raise InputError(f"--out: {opts['out']!r}: --compare writes one PNG file (FILE.png)")
        if opts["labels"] is not None:
            labels = [s.strip() for s in opts["labels"].split(",")]
            if len(labels) != len(opts["runs"]) or not all(labels):
                raise InputError(f"--labels: {len(labels)} labels for {len(opts['runs'])} runs; "
                                 f"give one non-empty label per run, comma-separated")
            opts["labels"] = labels
    else:
        if opts["labels"] is not None:
            raise InputError("--labels: only with --compare")
        if len(opts["runs"]) != 1:
            raise InputError(f"RUN: {'no run directory given' if not opts['runs'] else 'one run directory expected (use --compare for several)'}; "
                             f"usage: tools/plot RUN [--from S] [--to S] [--out DIR]")
    return opts


def _is_number(s):
    try:
        float(s)
        return True
    except ValueError:
        return False


def default_labels(runs):
    labels = [r.scene.get("avoidance") or os.path.basename(os.path.normpath(r.dir)) for r in runs]
    if len(set(labels)) < len(labels):  # the same mode twice: say which run is which
        labels = [f"{lab} ({os.path.basename(os.path.normpath(r.dir))})"
                  for lab, r in zip(labels, runs)]
    return labels


def plan_single(opts):
    """everything for one run, drawn and encoded: [(path, png bytes)], summary"""
    run = Run(opts["runs"][0], opts["format"])
    out = opts["out"] or os.path.join(run.dir, "plots")
    if os.path.exists(out) and not os.path.isdir(out):
        raise InputError(f"--out: {out}: exists and is not a directory")
    explicit = opts["from"] is not None or opts["to"] is not None
    t0, t1 = check_window(opts["from"], opts["to"], run.traj.t_s, run.dir)
    tr = run.traj.window(t0, t1)
    zoom, zoom_box, why = choose_zoom(run, tr, explicit)
    nearest = nearest_teammate(tr.pos())
    figs = [("fig7_plan.png", lambda: fig_plan(run, tr, zoom, zoom_box, explicit)),
            ("fig7_3d.png", lambda: fig_3d(run, tr, explicit)),
            ("fig8_slot_distance.png", lambda: fig_slot_distance(run, tr)),
            ("fig9_min_separation.png", lambda: fig_min_separation(run, tr, nearest)),
            ("fig5_kinematics.png", lambda: fig_kinematics(run, tr))]
    blobs = [(os.path.join(out, name), figure_png.png_bytes(make(), DPI)) for name, make in figs]
    summary = (f"plot: wrote {len(blobs)} figures to {out} ({', '.join(n for n, _ in figs)}): "
               f"{run.name()}, {len(run.uavs)} UAVs, {tr.ticks} ticks, {window_text(t0, t1)}"
               + (f", assembly zoom {window_text(*zoom)}" if zoom else f", {why}"))
    return out, blobs, summary


def plan_compare(opts):
    runs = [Run(d, opts["format"]) for d in opts["runs"]]
    labels = opts["labels"] or default_labels(runs)
    explicit = opts["from"] is not None or opts["to"] is not None
    for r in runs:
        check_window(opts["from"], opts["to"], r.traj.t_s, r.dir)
    if explicit:
        lo = max(float(r.traj.t_s[0]) for r in runs) if opts["from"] is None else opts["from"]
        hi = min(float(r.traj.t_s[-1]) for r in runs) if opts["to"] is None else opts["to"]
        window = (lo, hi)
    else:  # the assembly of every run: the longest of their assembly windows
        lo = min(float(r.traj.t_s[0]) for r in runs)
        window = (lo, max(zoom_window(float(r.traj.t_s[0]), float(r.traj.t_s[-1]),
                                      run_t_asm(r))[1] for r in runs))
    out = opts["out"]
    parent = os.path.dirname(os.path.abspath(out))
    if os.path.isdir(out):
        raise InputError(f"--out: {out}: is a directory; --compare writes one PNG file")
    if os.path.exists(parent) and not os.path.isdir(parent):
        raise InputError(f"--out: {parent}: is not a directory")
    fig = fig_compare(runs, labels, window, explicit)
    blobs = [(out, figure_png.png_bytes(fig, DPI))]
    summary = (f"plot: wrote {out}: {len(runs)} runs side by side ({', '.join(labels)}), "
               f"{window_text(*window)}, {compare_frame(runs)} frame")
    return parent, blobs, summary


def main(argv):
    try:
        opts = parse_args(argv)
        if opts["help"]:
            print(USAGE)
            return 0
        out_dir, blobs, summary = (plan_compare if opts["compare"] else plan_single)(opts)
        # everything is read, checked, drawn and encoded: only now touch the file system
        try:
            os.makedirs(out_dir, exist_ok=True)
        except OSError as e:
            raise InputError(f"--out: {out_dir}: cannot be created: {e.strerror or e}")
        for path, data in blobs:
            write_atomic(path, data)
    except InputError as e:
        print(f"plot: error: {e}", file=sys.stderr)
        return 2
    print(summary)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
