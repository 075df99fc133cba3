"""Cross-entropy search for a linear policy flying one wingman into its slot.

What it shows: a small learning loop on FormationEnv. One wingman of the Figure 7 scene is the
agent; the lead plane and the other wingmen fly the paper's APF planner in the same run. The
policy is linear: from the slot error and the velocity error in the agent's body frame (forward,
right, up; in units of 100 m and 100 m/s) plus a bias, a 3 x 7 matrix W gives three numbers,
each mapped to a trend entry (f_l, f_pitch, f_yaw) = +1 above 0.5, -1 below -0.5, else 0, i.e.
a desired speed, climb and turn mapped to the nearest trend. The cross-entropy method samples
W from a Gaussian, flies each sample for a few episodes (sweep variants of the scene, the same
ones for every sample, so candidates are compared on equal starts), refits the Gaussian to the
best quarter, and repeats.

What it prints: per iteration the best and the elite mean of the episode's mean reward per step
(reward: minus the slot error / 100 m per tick, minus separation and collision penalties), then
the mean reward per step and the mean slot error of the initial policy (W = 0: fly straight on)
and of the final one (the Gaussian's mean) on the training variants and on variants not seen
in training, and for reference the slot error when the APF flies that wingman too. It finishes
in well under a minute on a 2-core machine (more --iterations buy a little more).

    PYTHONPATH=build/python /usr/bin/python3 tools/examples/python/cem_wingman.py
        [--agent wing2] [--iterations 12] [--population 20] [--steps 350] [--seed 0]
"""
import argparse
import os
import sys
import time

import numpy as np

import uavsim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))

# trend (f_l, f_pitch, f_yaw) -> action index, by the base-3 code of f + 1
CODE_TO_ACTION = np.empty(27, dtype=np.int64)
for k, f in enumerate(uavsim.TRENDS):
    CODE_TO_ACTION[int(((f + 1) * [9, 3, 1]).sum())] = k


def features(o):
    """slot error (body, /100 m), velocity error (body, /100 m/s), bias"""
    err = o[3:6] / 100.0
    dv = (o[6:9] - np.array([o[0], 0.0, 0.0])) / 100.0  # own velocity is (speed, 0, 0) in body
    return np.concatenate([err, dv, [1.0]])


def act(W, o):
    u = W @ features(o)
    f = (u > 0.5).astype(int) - (u < -0.5).astype(int)
    return int(CODE_TO_ACTION[int(((f + 1) * [9, 3, 1]).sum())])


def evaluate(env, agent, W, variants):
    """(mean reward per step, mean slot error in m) over one episode per variant"""
    rewards, errors = [], []
    for v in variants:
        obs, _ = env.reset(options={"variant": int(v)})
        total, n, err = 0.0, 0, 0.0
        while env.agents:
            obs, r, _, _, info = env.step({agent: act(W, obs[agent])})
            total += r[agent]
            err += info[agent]["tracking_error_m"]
            n += 1
        rewards.append(total / n)
        errors.append(err / n)
    return float(np.mean(rewards)), float(np.mean(errors))


def apf_slot_error(base, agent, variants, steps):
    """mean slot error (m) of the agent when the scene's own controller flies it too"""
    i = base.uav_ids.index(agent)
    errors = []
    for v in variants:
        sim = uavsim.Simulator(base.variant(int(v)))
        err = 0.0
        for _ in range(steps):
            sim.step()
            st = sim.state()
            err += float(np.linalg.norm(st["target_m"][i] - st["pos_m"][i]))
        errors.append(err / steps)
    return float(np.mean(errors))


def feasible_variants(scene, rng, count):
    out = []
    while len(out) < count:
        s = int(rng.integers(0, 2 ** 63 - 1))
        v = scene.variant(s)
        if v.infeasibility():
            continue
        try:
            v.validate()
        except ValueError:
            continue
        out.append(s)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scene", default=os.path.join(REPO, "scenes", "paper_fig7.json"))
    ap.add_argument("--agent", default="wing2")
    ap.add_argument("--iterations", type=int, default=12)
    ap.add_argument("--population", type=int, default=20)
    ap.add_argument("--episodes", type=int, default=2, help="training variants per candidate")
    ap.add_argument("--steps", type=int, default=350, help="ticks per episode")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    t0 = time.perf_counter()
    rng = np.random.default_rng(args.seed)
    env = uavsim.FormationEnv(args.scene, agents=[args.agent], max_steps=args.steps,
                              render_mode=None)
    train = feasible_variants(env.scene, rng, args.episodes)
    held_out = feasible_variants(env.scene, rng, 3)

    shape = (3, 7)
    mu = np.zeros(shape)
    sigma = np.full(shape, 0.5)
    n_elite = max(2, args.population // 4)
    print(f"{os.path.basename(args.scene)}: agent {args.agent}, the others fly "
          f"{env.scene.controller}; {args.steps} ticks ({args.steps * env.scene.dt_s:.0f} s) "
          f"per episode, {args.episodes} training variants")
    for it in range(args.iterations):
        cands = mu + sigma * rng.standard_normal((args.population,) + shape)
        scores = np.array([evaluate(env, args.agent, W, train)[0] for W in cands])
        elite = cands[np.argsort(scores)[::-1][:n_elite]]
        mu = elite.mean(axis=0)
        # the elite's spread, plus a little noise that fades, so the search does not stall early
        sigma = elite.std(axis=0) + 0.2 * (1 - it / args.iterations) + 0.02
        best = np.sort(scores)[::-1]
        print(f"  iteration {it + 1:2}: best {best[0]:8.2f}   elite mean "
              f"{best[:n_elite].mean():8.2f}   (mean reward per step)")

    zero = np.zeros(shape)
    rows = [("initial policy (W = 0)", zero), ("final policy (CEM mean)", mu)]
    print(f"\n{'':26}{'training variants':>28}{'unseen variants':>28}")
    print(f"{'':26}{'reward/step':>14}{'slot error':>14}{'reward/step':>14}{'slot error':>14}")
    for name, W in rows:
        r_tr, e_tr = evaluate(env, args.agent, W, train)
        r_ho, e_ho = evaluate(env, args.agent, W, held_out)
        print(f"{name:26}{r_tr:14.2f}{e_tr:12.1f} m{r_ho:14.2f}{e_ho:12.1f} m")
    e_tr = apf_slot_error(env.scene, args.agent, train, args.steps)
    e_ho = apf_slot_error(env.scene, args.agent, held_out, args.steps)
    print(f"{'the apf flying it (ref.)':26}{'':14}{e_tr:12.1f} m{'':14}{e_ho:12.1f} m")
    print(f"\n{time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
