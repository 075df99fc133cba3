"""A guidance law in numpy flying the paper's Figure 7 mission, against the built-in APF planner.

What it shows: a Python controller for the whole swarm, vectorised (no Python loop over UAVs),
behind the same seam as the C++ controllers. Each tick it forms one desired velocity per UAV (a
wingman's slot velocity plus a proportional pull onto the slot, the lead plane's commanded
velocity, a target area at cruise speed, an orbit), adds a reactive push away from every senior
teammate (the paper's priority rule, section 4.2) inside its safety distance, and maps it to the
nearest trend matrix f in {-1, 0, 1}^3 (eq. 4-5). It is planner/guidance.cpp's law, written in
numpy.

What it prints: its metrics next to the built-in apf's on scenes/paper_fig7.json (collisions,
minimum separation, assembly time, formation error, arrivals, constraint violations), and its
speed in ticks per second.

    PYTHONPATH=build/python /usr/bin/python3 tools/examples/python/guidance_fig7.py [SCENE]
"""
import os
import sys
import time

import numpy as np

import uavsim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))


class VectorGuidance:
    """controller(obs) -> (N, 3) int8 trends for every UAV at once"""

    def __init__(self, scene, slot_gain_per_s=0.6, max_correction_mps=200.0, avoid_margin_m=100.0,
                 closing_margin_s=1.0, avoid_gain=1.5, loiter_gain=2.0, climb_gain_per_s=0.3):
        n = scene.size
        af = [scene.airframe(i) for i in range(n)]
        col = lambda key: np.array([a[key] for a in af])  # noqa: E731
        self.radius = col("collision_radius_m")
        self.v_min, self.v_max = col("speed_min_mps"), col("speed_max_mps")
        self.acc_up, self.acc_down = col("accel_up_mps2"), col("accel_down_mps2")
        self.pitch_rate, self.yaw_rate = col("pitch_rate_max_rps"), col("yaw_rate_max_rps")
        self.pitch_limit = col("pitch_limit_rad")
        # i avoids j when j ranks higher (section 4.2): senior[i, j]
        rank = np.empty(n, dtype=int)
        rank[np.asarray(scene.priority_order)] = np.arange(n)
        self.senior = rank[None, :] < rank[:, None]
        self.k, self.cap = slot_gain_per_s, max_correction_mps
        self.margin, self.closing_s, self.avoid_gain = avoid_margin_m, closing_margin_s, avoid_gain
        self.loiter_gain, self.climb_gain = loiter_gain, climb_gain_per_s
        self.r_pair = self.radius[:, None] + self.radius[None, :] + avoid_margin_m
        self.half_up, self.half_down = 0.5 * self.acc_up, 0.5 * self.acc_down
        self.half_pitch, self.half_yaw = 0.5 * self.pitch_rate, 0.5 * self.yaw_rate
        kinds = uavsim.TARGET_KINDS
        self.SLOT, self.VEL = kinds.index("slot"), kinds.index("velocity")
        self.AREA, self.LOITER = kinds.index("area"), kinds.index("loiter")

    def desired_velocity(self, obs):
        pos, vel, speed = obs["pos_m"], obs["vel_mps"], obs["speed_mps"]
        kind, goal = obs["target_kind"], obs["target_m"]
        err = goal - pos
        # the lead plane flies its commanded velocity; a wingman its slot's velocity plus
        # K * error, the correction capped
        v = obs["target_vel_mps"].copy()
        slot = kind == self.SLOT
        if slot.any():
            corr = self.k * err[slot]
            n = np.sqrt(np.einsum("ij,ij->i", corr, corr))[:, None]
            v[slot] += corr * np.minimum(1.0, self.cap / np.maximum(n, 1e-9))
        # a target area: straight at it, at the desired speed
        area = kind == self.AREA
        if area.any():
            e = err[area]
            d = np.sqrt(np.einsum("ij,ij->i", e, e))[:, None]
            v[area] = obs["target_speed_mps"][area, None] * e / np.maximum(d, 1e-6)
        # an orbit: counter-clockwise tangent plus radial attraction, climb towards its altitude
        orbit = kind == self.LOITER
        if orbit.any():
            e = err[orbit]
            r = -e[:, :2]
            d = np.sqrt(np.einsum("ij,ij->i", r, r))[:, None]
            rh = np.where(d > 1e-6, r / np.maximum(d, 1e-6), [1.0, 0.0])
            th = np.stack([-rh[:, 1], rh[:, 0]], axis=1)
            radius = np.maximum(obs["target_radius_m"][orbit, None], 1e-6)
            h = th + self.loiter_gain * ((radius - d) / radius) * rh
            h /= np.maximum(np.sqrt(np.einsum("ij,ij->i", h, h))[:, None], 1e-9)
            ts = obs["target_speed_mps"][orbit, None]
            vz = np.minimum(np.maximum(self.climb_gain * e[:, 2:3], -0.3 * ts), 0.3 * ts)
            vh = np.sqrt(np.maximum(ts * ts - vz * vz, 0.0))
            v[orbit] = np.concatenate([vh * h, vz], axis=1)
        # reactive avoidance of seniors inside the safety distance now
        rel = pos[:, None, :] - pos[None, :, :]  # i minus j
        dij = np.sqrt(np.einsum("ijk,ijk->ij", rel, rel))
        closing = np.maximum(0.0, -np.einsum("ijk,ijk->ij", rel, vel[:, None, :] - vel[None, :, :])
                             / np.maximum(dij, 1e-9))
        d_safe = self.r_pair + self.closing_s * closing
        near = self.senior & (dij < d_safe)
        if near.any():
            push = np.where(near, (d_safe - dij) / d_safe / np.maximum(dij, 1e-6), 0.0)
            ref = np.maximum(speed, self.v_min)[:, None]
            v += self.avoid_gain * ref * np.einsum("ij,ijk->ik", push, rel)
        return v

    def nearest_trend(self, obs, v_des, dt):
        """each rate to +-1 or 0 by the sign of its error beyond half a rate step (eq. 4-5)"""
        pitch, yaw, speed = obs["pitch_rad"], obs["yaw_rad"], obs["speed_mps"]
        horiz = np.hypot(v_des[:, 0], v_des[:, 1])
        yaw_des = np.where(horiz > 1e-9, np.arctan2(v_des[:, 1], v_des[:, 0]), yaw)
        pitch_des = np.minimum(np.maximum(np.arctan2(v_des[:, 2], np.maximum(horiz, 1e-9)),
                                          -self.pitch_limit), self.pitch_limit)
        speed_des = np.minimum(np.maximum(np.sqrt(np.einsum("ij,ij->i", v_des, v_des)),
                                          self.v_min), self.v_max)
        yaw_err = np.remainder(yaw_des - yaw + np.pi, 2 * np.pi) - np.pi  # wrapped
        f = np.empty((len(speed), 3), dtype=np.int8)
        # (e > half) - (e < -half): +1, -1 or 0
        dv = speed_des - speed
        f[:, 0] = (dv > self.half_up * dt).view(np.int8) - (dv < -self.half_down * dt).view(np.int8)
        e = pitch_des - pitch
        h = self.half_pitch * dt
        f[:, 1] = (e > h).view(np.int8) - (e < -h).view(np.int8)
        h = self.half_yaw * dt
        f[:, 2] = (yaw_err > h).view(np.int8) - (yaw_err < -h).view(np.int8)
        return f

    def __call__(self, obs):
        return self.nearest_trend(obs, self.desired_velocity(obs), obs["dt_s"])


ROWS = [("collisions", "collisions", "{}"), ("min separation (m)", "min_separation_m", "{:.1f}"),
        ("assembly time (s)", "assembly_time_s", "{:.1f}"),
        ("formation error rms (m)", "formation_error_rms_m", "{:.2f}"),
        ("formation error max (m)", "formation_error_max_m", "{:.2f}"),
        ("constraint violations", "constraint_violations", "{}"),
        ("ticks/s", "ticks_per_s", "{:.0f}")]


def fmt(spec, v):
    return "-" if v is None else spec.format(v)


def main(argv):
    path = argv[1] if len(argv) > 1 else os.path.join(REPO, "scenes", "paper_fig7.json")
    scene = uavsim.load_scene(path)
    results = {}
    for name, ctl in (("python guidance", VectorGuidance(scene)), ("built-in apf", None)):
        t0 = time.perf_counter()
        m = uavsim.Simulator(scene, controller=ctl).run()
        m["ticks_per_s"] = m["ticks"] / (time.perf_counter() - t0)
        m["arrivals"] = sum(u["arrival_time_s"] is not None for u in m["per_uav"])
        results[name] = m
    names = list(results)
    print(f"{scene.name}: {scene.size} UAVs, {scene.ticks} ticks of {scene.dt_s} s")
    print(f"{'':26}" + "".join(f"{n:>18}" for n in names))
    for label, key, spec in ROWS:
        print(f"{label:26}" + "".join(f"{fmt(spec, results[n][key]):>18}" for n in names))
    print(f"{'arrivals':26}" + "".join(f"{results[n]['arrivals']:>16}/{scene.size}"
                                       for n in names))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
