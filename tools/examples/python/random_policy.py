"""A random policy in FormationEnv, the PettingZoo Parallel loop.

What it shows: the environment loop (reset(seed), step(actions) until no agent is left) with every
wingman of the Figure 7 scene as an agent choosing one of the 27 trend matrices at random each
tick, while the lead plane flies the scene's APF planner. A random trend sequence does not hold a
slot, so the returns are strongly negative; the example is the skeleton to put a policy into.

What it prints: the episode length and why it ended (a collision, or the 60 s limit), each
agent's return (the sum of its rewards: minus the slot error / 100 m per tick, minus separation
and collision penalties), its mean reward per step and its mean slot error, then the same for a
policy that always flies straight on (action 0, the trend (0, 0, 0)) for comparison. A collision
ends the episode early, so compare the per-step figures.

    PYTHONPATH=build/python /usr/bin/python3 tools/examples/python/random_policy.py [SCENE]
"""
import os
import sys

import numpy as np

import uavsim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))


def episode(env, policy, seed):
    obs, infos = env.reset(seed=seed)
    returns = {a: 0.0 for a in env.agents}
    errors = {a: [] for a in env.agents}
    steps, ended = 0, "time limit"
    while env.agents:
        actions = {a: policy(a, obs[a]) for a in env.agents}
        obs, rewards, terms, truncs, infos = env.step(actions)
        steps += 1
        for a, r in rewards.items():
            returns[a] += r
            errors[a].append(infos[a]["tracking_error_m"])
        if any(terms.values()):
            ended = "collision"
    return steps, ended, returns, {a: float(np.mean(e)) for a, e in errors.items()}


def main(argv):
    path = argv[1] if len(argv) > 1 else os.path.join(REPO, "scenes", "paper_fig7.json")
    scene = uavsim.load_scene(path)
    wingmen = scene.uav_ids[1:]
    env = uavsim.FormationEnv(path, agents=wingmen, max_steps=600, render_mode=None)
    rng = np.random.default_rng(0)
    policies = {
        "random": lambda agent, obs: int(rng.integers(27)),
        "straight": lambda agent, obs: uavsim.trend_index((0, 0, 0)),
    }
    for name, policy in policies.items():
        steps, ended, returns, err = episode(env, policy, seed=0)
        print(f"{name} policy: {steps} steps ({steps * scene.dt_s:.1f} s), ended by {ended}")
        for a in wingmen:
            print(f"  {a:8} return {returns[a]:10.1f}   per step {returns[a] / steps:7.2f}   "
                  f"mean slot error {err[a]:8.1f} m")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
