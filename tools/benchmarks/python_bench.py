#!/usr/bin/env python3
"""Speed of the Python package, measured (never asserted: tests do not time).

    PYTHONPATH=build/python /usr/bin/python3 tools/benchmarks/python_bench.py [--repeat N]
        [--bin build/uavsim] [--scene scenes/paper_fig7.json]

Prints one table:
  - the built-in controller run from the CLI (`uavsim run SCENE --out DIR -q`, metrics.json's
    wall_time_s) and through Python (Simulator(scene).run(), the same Simulator::run timing, with
    and without out_dir), and their ratio; the goal is within 10 % of the CLI;
  - a vectorised numpy controller for the whole swarm (tools/examples/python/guidance_fig7.py),
    ticks per second of the whole run (goal: >= 5000 on paper_fig7);
  - the seam's own cost: a callable returning a constant array;
  - FormationEnv steps per second with one agent (the others fly the scene's controller).
Each figure is given as best / median of --repeat runs (the machine is shared: medians move by
+-20 %; the best of several is the steadier comparison).
"""
import argparse
import importlib.util
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "build", "python"))
import uavsim  # noqa: E402


def load_example(name):
    path = os.path.join(REPO, "tools", "examples", "python", name)
    spec = importlib.util.spec_from_file_location(name[:-3], path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def cli_wall(binary, scene_path, tmp):
    out = os.path.join(tmp, "cli")
    subprocess.run([binary, "run", scene_path, "--out", out, "-q"], check=True,
                   stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "metrics.json")) as f:
        m = json.load(f)
    return m["wall_time_s"], m["ticks"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--bin", default=os.environ.get("UAVSIM_BIN",
                                                    os.path.join(REPO, "build", "uavsim")))
    ap.add_argument("--scene", default=os.path.join(REPO, "scenes", "paper_fig7.json"))
    args = ap.parse_args()
    scene = uavsim.load_scene(args.scene)
    n = scene.size
    guidance = load_example("guidance_fig7.py").VectorGuidance(scene)
    zeros = np.zeros((n, 3), dtype=np.int8)

    cli, py_mem, py_dir, vec, seam = [], [], [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeat):
            # interleaved, so drifting load hits every figure alike
            w, ticks = cli_wall(args.bin, args.scene, tmp)
            cli.append(w)
            uavsim.Simulator(scene).run()  # warm-up after the subprocess, not counted
            py_mem.append(uavsim.Simulator(scene).run()["wall_time_s"])
            py_dir.append(uavsim.Simulator(scene, out_dir=os.path.join(tmp, "py"), force=True)
                          .run()["wall_time_s"])
            t0 = time.perf_counter()
            m = uavsim.Simulator(scene, controller=guidance).run()
            vec.append(m["ticks"] / (time.perf_counter() - t0))
            t0 = time.perf_counter()
            m = uavsim.Simulator(scene, controller=lambda obs: zeros).run()
            seam.append(m["ticks"] / (time.perf_counter() - t0))
        env = uavsim.FormationEnv(args.scene, agents=[scene.uav_ids[-1]], render_mode=None)
        env_rate = []
        for r in range(max(1, args.repeat // 2)):
            env.reset(seed=r)
            steps, t0 = 0, time.perf_counter()
            while env.agents:
                env.step({a: 0 for a in env.agents})
                steps += 1
            env_rate.append(steps / (time.perf_counter() - t0))

    med = statistics.median

    def vs_cli(x):
        return (f"{(min(x) / min(cli) - 1) * 100:+.1f} % (best), "
                f"{(med(x) / med(cli) - 1) * 100:+.1f} % (median) vs CLI")

    def ms(x):
        return f"{min(x) * 1e3:.1f} / {med(x) * 1e3:.1f} ms"

    def rate(x):  # rates: best is the largest
        return f"{max(x):.0f} / {med(x):.0f}"

    rows = [
        ("built-in (apf), CLI `uavsim run --out`", ms(cli), "", "reference"),
        ("built-in, Simulator(scene).run()", ms(py_mem), "", vs_cli(py_mem)),
        ("built-in, Simulator(scene, out_dir=D).run()", ms(py_dir), "", vs_cli(py_dir)),
        ("numpy guidance, whole swarm (Python)", "", rate(vec) + " ticks/s",
         "goal >= 5000 ticks/s"),
        ("constant callable (the seam's cost)", "", rate(seam) + " ticks/s",
         f"{1e6 / med(seam):.1f} us/tick"),
        ("FormationEnv, 1 agent, others apf", "", rate(env_rate) + " steps/s", ""),
    ]
    print(f"{scene.name}: {n} UAVs, {ticks} ticks, {args.repeat} runs each: best / median "
          f"(run wall time from Simulator::run, as metrics.json reports it)")
    w = max(len(r[0]) for r in rows)
    for r in rows:
        print(f"  {r[0]:<{w}}  {r[1]:>17}  {r[2]:>22}  {r[3]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
