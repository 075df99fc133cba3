#!/usr/bin/python3
"""tools/plot_study.py: the picture of a priority study (`uavsim study priority`).

    tools/plot_study.py DIR/study.json [--out FILE.png]    (default: study.png beside the json)
    tools/plot_study.py --check                              exit 0 when numpy and matplotlib exist

`uavsim study` runs it to draw DIR/study.png. Top: every order's minimum separation against its
assembly time (against the time to all arrivals when nothing assembles, as in a swarm), dots red
where the order had a collision, mutual avoidance and no avoidance marked, the contact distance
dashed. Below: one panel per figure of merit with the orders ranked best to worst, mutual and none
as lines, the scene's own order circled. Readable for the 24 orders of a five-UAV formation and for
100 random orders of a swarm (orders are numbered; the numbers are study.json's "index").

Bad input prints `plot_study: error: <file or flag>: <what>` and exits 2 before anything is
written; the PNG is written under a temporary name and renamed.
"""
import json
import math
import os
import sys

try:
    import importlib.util as _ilu

    if _ilu.find_spec("numpy") is None or _ilu.find_spec("matplotlib") is None:
        raise ImportError("No module named 'numpy' or 'matplotlib'")
except ImportError as _e:  # pragma: no cover - depends on the interpreter that launched us
    # a python3 on PATH without them (a venv, pyenv) gets one retry with Debian's interpreter
    if __name__ == "__main__" and os.path.realpath(sys.executable) != os.path.realpath(
            "/usr/bin/python3") and os.access("/usr/bin/python3", os.X_OK):
        os.execv("/usr/bin/python3", ["/usr/bin/python3", os.path.abspath(__file__)] + sys.argv[1:])
    print(f"plot_study: error: python: {_e}; install python3-numpy and python3-matplotlib",
          file=sys.stderr)
    sys.exit(2)

# tools/figure_png.py, beside this file (a script's folder is on sys.path; a test loading this
# file by its path needs it added)
_TOOLS_DIR = os.path.dirname(os.path.realpath(__file__))
if _TOOLS_DIR not in sys.path:
    sys.path.insert(0, _TOOLS_DIR)
import figure_png  # noqa: E402

DPI = 110
LABEL_ALL_UP_TO = 30  # orders: above this only the best and worst are numbered in the scatter
ORDER_COLOR, COLLIDED_COLOR = "#1f77b4", "#d62728"
MUTUAL_COLOR, NONE_COLOR, SCENE_COLOR = "#ff7f0e", "#7f7f7f", "#2ca02c"


class InputError(Exception):
    """bad user input: '<file or flag>: <what is wrong>'"""


def load_study(path):
    try:
        with open(path, encoding="utf-8") as f:
            s = json.load(f)
    except FileNotFoundError:
        raise InputError(f"{path}: file not found")
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: cannot be read: {e}")
    except json.JSONDecodeError as e:
        raise InputError(f"{path}: invalid JSON: {e}")
    if not isinstance(s, dict) or s.get("study") != "priority":
        raise InputError(f"{path}: not a priority study (no \"study\": \"priority\")")
    for key in ("runs", "figures", "baselines", "orders", "scene"):
        if key not in s:
            raise InputError(f"{path}: key {key}: missing")
    if not isinstance(s["runs"], list) or not s["runs"]:
        raise InputError(f"{path}: key runs: must be a non-empty array")
    names = [f.get("name") for f in s["figures"] if isinstance(f, dict)]
    for k, r in enumerate(s["runs"]):
        if not isinstance(r, dict) or not isinstance(r.get("index"), int):
            raise InputError(f"{path}: key runs[{k}]: must be an object with an integer index")
        for n in names:
            v = r.get(n)
            if v is not None and not (isinstance(v, (int, float)) and not isinstance(v, bool)
                                      and math.isfinite(v)):
                raise InputError(f"{path}: key runs[{k}].{n}: must be a finite number or null")
    return s


def _values(runs, name):
    return [r.get(name) for r in runs]


def _label(fig):
    return fig["name"] + (f" [{fig['unit']}]" if fig.get("unit") else "")


def _order_text(ids, limit=12):
    return ">".join(ids) if len(ids) <= limit else ">".join(ids[:8]) + f">... ({len(ids)})"


def _focus(ax, values, axis="y"):
    """limits that show `values` (the orders and mutual) well; anything else may fall outside"""
    vals = [v for v in values if v is not None]
    if not vals:
        return None
    lo, hi = min(vals), max(vals)
    pad = (hi - lo) * 0.12 if hi > lo else max(1.0, abs(hi) * 0.05)
    lim = (lo - pad, hi + pad)
    (ax.set_ylim if axis == "y" else ax.set_xlim)(*lim)
    return lim


def _off_scale(ax, lim, value, text, color):
    """a note at the top or bottom edge for a level outside the y limits; False when inside"""
    if lim is None or lim[0] <= value <= lim[1]:
        return False
    above = value > lim[1]
    ax.annotate(f"{text} ({'above' if above else 'below'})", (0.99, 0.97 if above else 0.03),
                xycoords="axes fraction", ha="right", va="top" if above else "bottom",
                fontsize=8, color=color, fontweight="bold")
    return True


def draw(study):
    """the study's figure, as PNG bytes"""
    from matplotlib.lines import Line2D
    from matplotlib.ticker import MaxNLocator

    runs = study["runs"]
    figs = {f["name"]: f for f in study["figures"]}
    base = study["baselines"]
    n = len(runs)
    collided = [bool(r.get("collisions")) for r in runs]
    colors = [COLLIDED_COLOR if c else ORDER_COLOR for c in collided]
    scene_k = [k for k, r in enumerate(runs) if r.get("scene_order")]

    fig = figure_png.new_figure(figsize=(13, 11.5), layout="constrained")
    gs = fig.add_gridspec(3, 3, height_ratios=[2.3, 1, 1])
    ax = fig.add_subplot(gs[0, :])

    # x of the scatter: assembly time when anything assembled, else time to all arrivals, else
    # the total path length
    xname = next((k for k in ("assembly_time_s", "all_arrived_time_s", "path_length_m")
                  if k in figs and any(v is not None for v in _values(runs, k))), None)
    yname = "min_separation_m"
    if xname is not None and yname in figs:
        xs, ys = _values(runs, xname), _values(runs, yname)
        pts = [(k, x, y) for k, (x, y) in enumerate(zip(xs, ys)) if x is not None and y is not None]
        ax.scatter([p[1] for p in pts], [p[2] for p in pts], s=36 if n <= 60 else 22,
                   c=[colors[p[0]] for p in pts], alpha=0.85, zorder=3, edgecolors="white",
                   linewidths=0.5)
        for k in scene_k:
            if xs[k] is not None and ys[k] is not None:
                ax.scatter([xs[k]], [ys[k]], s=150, facecolors="none", edgecolors=SCENE_COLOR,
                           linewidths=1.8, zorder=4)
        agg = study.get("aggregate", {})
        marked = set()
        for key in (yname, xname):
            for end in ("best", "worst"):
                p = agg.get(key, {}).get(end)
                if isinstance(p, dict) and isinstance(p.get("index"), int):
                    marked.add(p["index"])
        for k, x, y in pts:
            idx = runs[k]["index"]
            if n <= LABEL_ALL_UP_TO or idx in marked:
                ax.annotate(str(idx), (x, y), textcoords="offset points", xytext=(4, 3),
                            fontsize=8, color="#333333", zorder=5)
        # the orders (and mutual avoidance) set the scale; no avoidance usually falls far
        # below, and is then noted at the edge rather than squashing the orders into a line
        mut = base.get("mutual") or {}
        ylim = _focus(ax, [p[2] for p in pts] + [mut.get(yname)])
        xlim = _focus(ax, [p[1] for p in pts] + [mut.get(xname)], axis="x")
        for key, marker, color in (("mutual", "*", MUTUAL_COLOR), ("none", "X", NONE_COLOR)):
            b = base.get(key)
            if not b or b.get(yname) is None:
                continue
            note = key + (f": {b.get('collisions')} collision(s)" if b.get("collisions") else "")
            bx, by = b.get(xname), b[yname]
            if bx is None:
                note += f", {xname} not measured"
            outside = bx is None or ylim is None or not (ylim[0] <= by <= ylim[1]) or (
                xlim is not None and not (xlim[0] <= bx <= xlim[1]))
            if outside:
                where = f"{by:.1f} m" + ("" if bx is None else f" at {bx:.1f}")
                ax.annotate(f"{note}: {where} (off scale)", (0.99, 0.03 if key == "none" else 0.09),
                            xycoords="axes fraction", ha="right", va="bottom", fontsize=9,
                            color=color, fontweight="bold")
                continue
            ax.scatter([bx], [by], marker=marker, s=260 if marker == "*" else 150,
                       c=color, edgecolors="black", linewidths=0.8, zorder=6)
            ax.annotate(note, (bx, by), textcoords="offset points", xytext=(9, -4),
                        fontsize=9, color=color, fontweight="bold", zorder=7)
        contact = study.get("contact_m")
        if isinstance(contact, (int, float)) and contact > 0 and ylim and contact >= ylim[0]:
            ax.axhline(contact, color=COLLIDED_COLOR, ls="--", lw=1)
            ax.annotate(f"contact r_i + r_j = {contact:g} m", (0.01, contact),
                        xycoords=("axes fraction", "data"), textcoords="offset points",
                        xytext=(0, 3), fontsize=8, color=COLLIDED_COLOR)
        ax.set_xlabel(_label(figs[xname]) + (" (lower is better)"))
        ax.set_ylabel(_label(figs[yname]) + " (higher is better)")
        ax.grid(True, alpha=0.3)
        handles = [
            Line2D([], [], ls="", marker="o", color=ORDER_COLOR, label="priority order (number = index)"),
            Line2D([], [], ls="", marker="o", color=COLLIDED_COLOR, label="order with a collision"),
            Line2D([], [], ls="", marker="o", mfc="none", mec=SCENE_COLOR, ms=11, mew=1.8,
                   label="the scene's own order"),
            Line2D([], [], ls="", marker="*", color=MUTUAL_COLOR, mec="black", ms=14,
                   label="mutual avoidance"),
            Line2D([], [], ls="", marker="X", color=NONE_COLOR, mec="black", ms=10,
                   label="no avoidance"),
        ]
        ax.legend(handles=handles, loc="upper left", fontsize=8, framealpha=0.85)
        # the extremes by minimum separation, spelled out
        a = agg.get(yname, {})
        lines = []
        for end in ("best", "worst"):
            p = a.get(end)
            if isinstance(p, dict) and p.get("value") is not None:
                lines.append(f"{end} separation: [{p['index']}] {p['value']:.1f} m  "
                             f"{_order_text(p.get('order', []))}")
        if lines:
            ax.text(0.99, 0.99, "\n".join(lines), transform=ax.transAxes, ha="right", va="top",
                    fontsize=8, family="monospace",
                    bbox=dict(boxstyle="round", fc="white", ec="#cccccc", alpha=0.9))
    o = study["orders"]
    who = "wingmen permuted, lead plane first" if o.get("fixed") else "every UAV permuted"
    mode = "every order" if o.get("mode") == "all" else f"random orders (seed {o.get('seed')})"
    ax.set_title(f"{study['scene']}: {n} priority orders ({mode}; {who}) under "
                 f"{study.get('avoidance', '?')}, against mutual and no avoidance; "
                 f"{study.get('duration_s', 0):g} s each", fontsize=11)

    # one panel per figure: the orders ranked best to worst
    panels = [f for f in study["figures"] if f["name"] in figs][:6]
    for p, f in enumerate(panels):
        a2 = fig.add_subplot(gs[1 + p // 3, p % 3])
        name = f["name"]
        vals = _values(runs, name)
        higher = f.get("better") == "higher"
        ranked = sorted((k for k in range(n) if vals[k] is not None),
                        key=lambda k: (-vals[k] if higher else vals[k], runs[k]["index"]))
        missing = n - len(ranked)
        xr = list(range(1, len(ranked) + 1))
        a2.scatter(xr, [vals[k] for k in ranked], s=16 if n <= 60 else 9,
                   c=[colors[k] for k in ranked], zorder=3)
        for k in scene_k:
            if k in ranked:
                a2.scatter([ranked.index(k) + 1], [vals[k]], s=80, facecolors="none",
                           edgecolors=SCENE_COLOR, linewidths=1.5, zorder=4)
        mv = (base.get("mutual") or {}).get(name)
        lim = _focus(a2, [vals[k] for k in ranked] + [mv])
        for key, color, ls in (("mutual", MUTUAL_COLOR, "-"), ("none", NONE_COLOR, "--")):
            b = base.get(key)
            if b and b.get(name) is not None:
                v = b[name]
                a2.axhline(v, color=color, ls=ls, lw=1.4, label=key)
                _off_scale(a2, lim, v, f"{key} {v:.0f}" if abs(v) >= 1000 else f"{key} {v:.1f}",
                           color)
        if n <= LABEL_ALL_UP_TO and ranked:
            for end in (0, len(ranked) - 1):
                k = ranked[end]
                a2.annotate(str(runs[k]["index"]), (end + 1, vals[k]), textcoords="offset points",
                            xytext=(3, 3), fontsize=7)
        title = f"{name} ({'higher' if higher else 'lower'} is better)"
        if missing:
            title += f"\n{missing} of {n} orders not measured"
            nb = [k for k in ("mutual", "none") if base.get(k) and base[k].get(name) is None]
            if nb:
                title += "; nor " + " / ".join(nb)
        a2.set_title(title, fontsize=9)
        a2.set_xlabel("orders, best to worst", fontsize=8)
        if f.get("unit"):
            a2.set_ylabel(f["unit"], fontsize=8)
        a2.tick_params(labelsize=7)
        a2.xaxis.set_major_locator(MaxNLocator(integer=True))
        a2.grid(True, alpha=0.3)
        if not ranked:
            a2.text(0.5, 0.5, "not measured", transform=a2.transAxes, ha="center", va="center")
            a2.set_xticks([])
            a2.set_yticks([])
        if p == 0:
            a2.legend(fontsize=7, loc="best")
    return figure_png.png_bytes(fig, DPI)


def write_atomic(path, data):
    try:
        figure_png.write_atomic(path, data, f"{path}.tmp-{os.getpid()}")
    except OSError as e:
        raise InputError(f"{path}: cannot be written: {e}")


def main(argv):
    if argv == ["--check"]:
        return 0
    args, out = [], None
    i = 0
    while i < len(argv):
        if argv[i] == "--out":
            if i + 1 >= len(argv):
                raise InputError("--out: needs a file name")
            out = argv[i + 1]
            i += 2
        elif argv[i] in ("-h", "--help"):
            print(__doc__)
            return 0
        elif argv[i].startswith("-"):
            raise InputError(f"{argv[i]}: unknown flag (valid: --out FILE.png, --check)")
        else:
            args.append(argv[i])
            i += 1
    if len(args) != 1:
        raise InputError("study.json: give exactly one study file")
    out = out or os.path.join(os.path.dirname(args[0]) or ".", "study.png")
    parent = os.path.dirname(os.path.abspath(out))
    if os.path.isdir(out) or not os.path.isdir(parent):
        raise InputError(f"--out {out}: is a directory, or its folder does not exist")
    study = load_study(args[0])
    write_atomic(out, draw(study))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except InputError as e:
        print(f"plot_study: error: {e}", file=sys.stderr)
        sys.exit(2)
