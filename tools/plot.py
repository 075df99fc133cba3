#!/usr/bin/python3
"""tools/plot.py DIR: plots of a run directory (trajectory.csv + run_scene.json) into DIR/plots/.

  trajectories_3d.png    3-d paths, start circles, dispersal square, target triangles (paper fig. 6/7)
  trajectories_plan.png  the same in plan view (x east, y north)
  slot_distance.png      each wingman's distance to its formation slot in assemble/formation (fig. 8)
  min_separation.png     each UAV's distance to its nearest teammate, 2R_o = r_i + r_j dashed (fig. 9)
  kinematics.png         speed, pitch rate and yaw rate against the airframe limits

Colours come from run_scene.json (the palette in sim/palette.h). Exit 2 with a message naming the
file on missing or malformed input. Every PNG is written to a temp name, then renamed.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HEADER = ("t_s,uav,x_m,y_m,z_m,pitch_rad,yaw_rad,speed_mps,pitch_rate_rps,yaw_rate_rps,f_l,f_pitch,"
          "f_yaw,target_x_m,target_y_m,target_z_m,phase")
COLS = {name: i for i, name in enumerate(HEADER.split(","))}
PHASES = ["assemble", "formation", "disperse", "loiter"]
MAX_POINTS = 20000  # per curve; longer runs are thinned (minima are kept by block-minimum)


class InputError(Exception):
    pass


def load_scene(path):
    try:
        with open(path) as f:
            scene = json.load(f)
    except json.JSONDecodeError as e:
        raise InputError(f"{path}: invalid JSON: {e}")
    for key in ("dt_s", "uavs"):
        if key not in scene:
            raise InputError(f"{path}: key {key}: missing")
    for k, u in enumerate(scene["uavs"]):
        for key in ("index", "color", "collision_radius_m", "role", "start_m"):
            if key not in u:
                raise InputError(f"{path}: key uavs[{k}].{key}: missing")
    scene["uavs"] = sorted(scene["uavs"], key=lambda u: u["index"])
    return scene


def load_trajectory(path, n):
    """returns (t_s[T], data[T, n, 16] floats, phase[T, n] codes 0..3)"""
    with open(path) as f:
        header = f.readline().strip()
    if header != HEADER:
        raise InputError(f"{path}: line 1: header must be exactly {HEADER!r}")
    try:
        # numpy's C reader; phases are read separately as small ints
        num = np.loadtxt(path, delimiter=",", skiprows=1, usecols=range(16), dtype=np.float64, ndmin=2)
        ph = np.loadtxt(path, delimiter=",", skiprows=1, usecols=[16], dtype=str, ndmin=1)
    except ValueError as e:
        raise InputError(f"{path}: {e}")
    if num.shape[0] == 0 or num.shape[0] % n:
        raise InputError(f"{path}: {num.shape[0]} data rows is not a whole number of ticks of {n} uavs")
    codes = np.full(ph.shape, -1, dtype=np.int8)
    for c, name in enumerate(PHASES):
        codes[ph == name] = c
    if (codes < 0).any():
        bad = int(np.argmax(codes < 0))
        raise InputError(f"{path}: line {bad + 2}: unknown phase {ph[bad]!r}")
    T = num.shape[0] // n
    data = num.reshape(T, n, 16)
    if not (data[:, :, COLS["uav"]] == np.arange(n)[None, :]).all():
        raise InputError(f"{path}: rows must be ordered by tick, then by uav 0..{n - 1}")
    return data[:, 0, 0].copy(), data, codes.reshape(T, n)


def thin(T):
    """index stride so a curve has at most MAX_POINTS points"""
    return max(1, -(-T // MAX_POINTS))


def block_min(t, v, stride):
    """(t, v) reduced to one point per block of `stride`, keeping each block's minimum"""
    if stride == 1:
        return t, v
    m = (len(v) // stride) * stride
    vb = v[:m].reshape(-1, stride)
    k = np.nanargmin(np.where(np.isnan(vb), np.inf, vb), axis=1)
    rows = np.arange(vb.shape[0])
    return t[:m].reshape(-1, stride)[rows, k], vb[rows, k]


def save(fig, path):
    tmp = path + ".tmp"
    fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, path)


def label(u):
    return f"{u.get('id', u['index'])} ({u['role']})"


def markers(ax, scene, three_d):
    def pt(p, **kw):
        if three_d:
            ax.scatter([p[0]], [p[1]], [p[2]], **kw)
        else:
            ax.scatter([p[0]], [p[1]], **kw)

    for u in scene["uavs"]:
        pt(u["start_m"], s=60, facecolors="none", edgecolors=u["color"], linewidths=1.5, marker="o")
        if u.get("target_m") is not None:
            pt(u["target_m"], s=70, facecolors="none", edgecolors=u["color"], linewidths=1.5, marker="^")
    for w in scene.get("waypoints_m") or []:
        pt(w, s=40, c="0.3", marker="x")
    if scene.get("disperse_point_m") is not None:
        pt(scene["disperse_point_m"], s=80, facecolors="none", edgecolors="k", linewidths=1.5, marker="s")


def plot_paths(scene, data, out):
    s = thin(data.shape[0])
    x, y, z = (data[::s, :, COLS[c]] for c in ("x_m", "y_m", "z_m"))
    # also the last tick, so paths reach their end
    x, y, z = (np.vstack([a, data[-1:, :, COLS[c]]]) for a, c in ((x, "x_m"), (y, "y_m"), (z, "z_m")))
    fig = plt.figure(figsize=(8, 6.5))
    ax = fig.add_subplot(projection="3d")
    for u in scene["uavs"]:
        i = u["index"]
        ax.plot(x[:, i], y[:, i], z[:, i], color=u["color"], lw=1.2, label=label(u))
    markers(ax, scene, True)
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
    ax.set_zlabel("z up (m)")
    ax.set_title(f"{scene.get('scene', '')}: trajectories")
    ax.legend(fontsize=7, loc="upper left")
    save(fig, os.path.join(out, "trajectories_3d.png"))

    fig, ax = plt.subplots(figsize=(8, 6.5))
    for u in scene["uavs"]:
        i = u["index"]
        ax.plot(x[:, i], y[:, i], color=u["color"], lw=1.2, label=label(u))
    markers(ax, scene, False)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
    ax.set_title(f"{scene.get('scene', '')}: plan view (o start, ^ target, s dispersal, x waypoint)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save(fig, os.path.join(out, "trajectories_plan.png"))


def plot_slot_distance(scene, t, data, phase, out):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    pos = data[:, :, COLS["x_m"]:COLS["z_m"] + 1]
    tgt = data[:, :, COLS["target_x_m"]:COLS["target_z_m"] + 1]
    s = thin(len(t))
    any_line = False
    for u in scene["uavs"]:
        i = u["index"]
        if u["role"] != "wingman":  # leaders and independents have no slot
            continue
        d = np.linalg.norm(pos[:, i] - tgt[:, i], axis=1)
        d[phase[:, i] > 1] = np.nan  # only assemble (0) and formation (1)
        ax.plot(t[::s], d[::s], color=u["color"], lw=1.2, label=label(u))
        any_line = True
    ax.set_xlabel("t (s)")
    ax.set_ylabel("distance to slot (m)")
    ax.set_title("wingmen: distance to formation slot (assemble / formation)")
    ax.grid(alpha=0.3)
    if any_line:
        ax.legend(fontsize=7)
    save(fig, os.path.join(out, "slot_distance.png"))


def plot_min_separation(scene, t, data, out, events):
    n = data.shape[1]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    if n < 2:
        ax.text(0.5, 0.5, "single UAV: no separation", ha="center", transform=ax.transAxes)
        save(fig, os.path.join(out, "min_separation.png"))
        return
    pos = data[:, :, COLS["x_m"]:COLS["z_m"] + 1]
    r = np.array([u["collision_radius_m"] for u in scene["uavs"]], dtype=float)
    s = thin(len(t))
    thresholds = set()
    for u in scene["uavs"]:
        i = u["index"]
        others = [j for j in range(n) if j != i]
        d = np.linalg.norm(pos[:, others] - pos[:, i:i + 1], axis=2).min(axis=1)
        tt, dd = block_min(t, d, s)
        ax.plot(tt, dd, color=u["color"], lw=1.2, label=label(u))
        thresholds.add(float(np.min(r[i] + r[others])))
    for th in sorted(thresholds):
        ax.axhline(th, color="k", ls="--", lw=1, label=f"2R_o = {th:g} m")
    ct = [e["t_s"] for e in events if e.get("type") == "collision" and "t_s" in e]
    cs = [e.get("separation_m", np.nan) for e in events if e.get("type") == "collision" and "t_s" in e]
    if ct:
        ax.scatter(ct, cs, color="#e60000", marker="x", zorder=5, label="collision events")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("distance to nearest teammate (m)")
    ax.set_title("minimum distance to teammates")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save(fig, os.path.join(out, "min_separation.png"))


def plot_kinematics(scene, t, data, out):
    s = thin(len(t))
    rows = [("speed_mps", "speed (m/s)", ("speed_min_mps", "speed_max_mps"), False),
            ("pitch_rate_rps", "pitch rate (rad/s)", ("pitch_rate_max_rps",), True),
            ("yaw_rate_rps", "yaw rate (rad/s)", ("yaw_rate_max_rps",), True)]
    fig, axes = plt.subplots(3, 1, figsize=(8, 8.5), sharex=True)
    for ax, (col, ylabel, keys, symmetric) in zip(axes, rows):
        limits = set()
        for u in scene["uavs"]:
            i = u["index"]
            ax.plot(t[::s], data[::s, i, COLS[col]], color=u["color"], lw=1.0, label=label(u))
            for k in keys:
                if k in u:
                    limits.add(float(u[k]))
                    if symmetric:
                        limits.add(-float(u[k]))
        for lim in sorted(limits):
            ax.axhline(lim, color="k", ls="--", lw=1)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0].set_title("speed and turn rates (dashed: limits from run_scene.json)")
    axes[0].legend(fontsize=7, ncol=2)
    axes[-1].set_xlabel("t (s)")
    save(fig, os.path.join(out, "kinematics.png"))


def load_events(path):
    events = []
    if not os.path.isfile(path):
        return events
    with open(path) as f:
        for k, line in enumerate(f, 1):
            line = line.strip()
            if not line:
                continue
            try:
                events.append(json.loads(line))
            except json.JSONDecodeError as e:
                raise InputError(f"{path}: line {k}: invalid JSON: {e}")
    return events


def main(argv):
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print("usage: tools/plot DIR   (writes DIR/plots/*.png)", file=sys.stderr)
        return 2
    d = argv[1]
    scene_path = os.path.join(d, "run_scene.json")
    traj_path = os.path.join(d, "trajectory.csv")
    try:
        for p in (scene_path, traj_path):
            if not os.path.isfile(p):
                raise InputError(f"{p}: file not found")
        scene = load_scene(scene_path)
        t, data, phase = load_trajectory(traj_path, len(scene["uavs"]))
        events = load_events(os.path.join(d, "events.jsonl"))
    except InputError as e:
        print(f"plot: {e}", file=sys.stderr)
        return 2
    out = os.path.join(d, "plots")
    os.makedirs(out, exist_ok=True)
    plot_paths(scene, data, out)
    plot_slot_distance(scene, t, data, phase, out)
    plot_min_separation(scene, t, data, out, events)
    plot_kinematics(scene, t, data, out)
    print(f"plot: wrote 5 plots to {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
