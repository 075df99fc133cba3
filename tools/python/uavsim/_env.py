"""FormationEnv: a scene as a multi-agent environment with the PettingZoo Parallel API.

It does not need pettingzoo (or gymnasium; their space classes are used when installed). One
env.step() is one simulator tick: each agent's action picks one of the paper's 27 trend matrices
(an index into uavsim.TRENDS), the UAVs that are not agents fly the scene's own controller (the
APF by default), and the tick loop is the C++ one, so the same seed and the same actions give the
same observations, bit for bit.
"""
import numpy as np

from . import _uavsim
from ._spaces import Box, Discrete

TRENDS = _uavsim.TRENDS


def body_axes(pitch_rad, yaw_rad):
    """(..., 3, 3): rows are the body axes forward, right, up in the inertial frame (the frame of
    planner/formation.h's body_to_world: forward along the eq. (6) heading, right horizontal to
    its right, up completing it). R @ v_world gives v in the body frame."""
    cp, sp = np.cos(pitch_rad), np.sin(pitch_rad)
    cy, sy = np.cos(yaw_rad), np.sin(yaw_rad)
    zero = np.zeros_like(cp)
    fwd = np.stack([cp * cy, cp * sy, sp], axis=-1)
    right = np.stack([sy, -cy, zero], axis=-1)
    up = np.stack([-cy * sp, -sy * sp, cp], axis=-1)
    return np.stack([fwd, right, up], axis=-2)


class FormationEnv:
    """FormationEnv(scene_path, agents=None, k_neighbors=2, max_steps=None, randomize=False, ...)

    A PettingZoo Parallel environment over a scene file (paper model only: actions are trends).

    agents        UAV ids the policy flies (default: every UAV); the others fly the scene's own
                  controller. possible_agents is this list, in this order.
    k_neighbors   K, the number of nearest teammates in each observation (default 2)
    max_steps     truncate after this many steps (default: the scene's duration)
    randomize     reset(seed) flies a feasible variant of the scene drawn from its "sweep" block
                  (the jitter `uavsim sweep` applies); options={"variant": S} picks variant S
    render_mode   "rgb_array" (default): render() returns an (height, width, 3) uint8 frame of
                  the run so far, drawn by the OSMesa renderer; None: no recording, no render()
    width, height, camera   render()'s frame size and camera (overview | chase | top | orbit)
    tracking_scale_m, separation_weight, collision_penalty   reward terms (below)
    terrain_cap_m clearance reported where there is no terrain below (default 10 000 m)
    **overrides   dt_s, duration_s, avoidance, controller (for the non-agents), seed, as for
                  load_scene

    Actions: agent -> int in 0..26, an index into uavsim.TRENDS (f_l, f_pitch, f_yaw), held for
    one tick (dt_s). action_space(agent) is Discrete(27).

    Observations: agent -> float32 vector of length 10 + 6 K (observation_space(agent).shape).
    Directions are in the agent's body frame (forward, right, up; see body_axes):
        [0]            speed_mps        own speed (m/s)
        [1]            pitch_rad        own pitch, positive nose-up (rad)
        [2]            altitude_m       own z above the datum (m)
        [3:6]          target_error_m   target_m - pos_m in the body frame (m): the slot for a
                                        wingman in formation, the next waypoint for the lead
                                        plane, the target area or orbit centre after dispersal
        [6:9]          target_vel_mps   the target's velocity (a slot's; the lead plane's
                                        commanded velocity) in the body frame (m/s); zero for
                                        areas and orbits
        [9]            clearance_m      height above the terrain straight below (m), capped at
                                        terrain_cap_m (also where there is no terrain)
        [10:10+3K]     neighbour_pos_m  the K nearest teammates' positions relative to the agent
                                        in the body frame (m), nearest first, zero-padded
        [10+3K:10+6K]  neighbour_vel_mps their velocities relative to the agent's, body frame
                                        (m/s), same order, zero-padded
    Targets and phases are the formation manager's at the observation's time.

    Rewards, per agent and step:
        - tracking_error_m / tracking_scale_m (100 m): the distance to the slot, waypoint or area
          (for an orbit: to its circle; for the lead plane flying the formation frame:
          |commanded velocity - velocity| x 1 s)
        - separation_weight x sum over teammates j closer than 2 c_ij of (2 c_ij - d_ij) / c_ij,
          with c_ij = r_i + r_j the contact distance (1 at contact, 0 at twice it)
        - collision_penalty (100) when the agent is in a collision (a teammate, terrain, an
          obstacle) during the step
    Terminations: every agent, on any collision in the swarm (the episode ends). Truncations:
    every agent when the scene's duration or max_steps is reached. infos[agent] holds t_s,
    tracking_error_m, min_separation_m (to any teammate, at the step's end), collision (bool)
    and, after reset, variant (the sweep seed flown, or None).
    """

    metadata = {"name": "uavsim_formation_v0", "render_modes": ["rgb_array"],
                "is_parallelizable": True}

    def __init__(self, scene_path, agents=None, k_neighbors=2, max_steps=None, randomize=False,
                 render_mode="rgb_array", width=640, height=480, camera="overview",
                 tracking_scale_m=100.0, separation_weight=1.0, collision_penalty=100.0,
                 terrain_cap_m=10000.0, **overrides):
        self._base = _uavsim._load_scene(scene_path, overrides)
        if self._base.model != "paper":
            raise ValueError(f"FormationEnv: {scene_path}: actions are trend matrices, so the "
                             f"model must be 'paper', not '{self._base.model}'")
        ids = list(self._base.uav_ids)
        agents = ids if agents is None else list(agents)
        if not agents:
            raise ValueError("FormationEnv: agents is empty")
        for a in agents:
            if a not in ids:
                raise ValueError(f"FormationEnv: agents: no UAV '{a}' in {scene_path}; its UAVs "
                                 f"are {', '.join(ids)}")
        if len(set(agents)) != len(agents):
            raise ValueError("FormationEnv: agents: an id is named twice")
        if int(k_neighbors) < 0:
            raise ValueError(f"FormationEnv: k_neighbors must be >= 0, got {k_neighbors}")
        if max_steps is not None and int(max_steps) < 1:
            raise ValueError(f"FormationEnv: max_steps must be >= 1, got {max_steps}")
        if randomize and self._base.sweep is None:
            raise ValueError(f"FormationEnv: randomize=True needs a \"sweep\" block in "
                             f"{scene_path}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"FormationEnv: render_mode must be 'rgb_array' or None, got "
                             f"{render_mode!r}")
        self.possible_agents = list(agents)
        self.agents = []
        self.render_mode = render_mode
        self.k_neighbors = int(k_neighbors)
        self.max_steps = None if max_steps is None else int(max_steps)
        self.randomize = bool(randomize)
        self.render_options = {"width": int(width), "height": int(height), "camera": camera}
        self.tracking_scale_m = float(tracking_scale_m)
        self.separation_weight = float(separation_weight)
        self.collision_penalty = float(collision_penalty)
        self.terrain_cap_m = float(terrain_cap_m)
        self._ids = ids
        self._agent_idx = np.array([ids.index(a) for a in agents], dtype=np.intp)
        self._radius = self._base.collision_radius_m
        dim = 10 + 6 * self.k_neighbors
        self._obs_space = Box(-np.inf, np.inf, shape=(dim,), dtype=np.float32)
        self._act_space = {a: Discrete(len(TRENDS)) for a in agents}
        self._rng = np.random.default_rng()
        self._sim = None
        self._scene = self._base
        self._pending = np.zeros((len(agents), 3), dtype=np.int8)
        self._steps = 0
        self._events_seen = 0
        self._variant = None

    # ---- PettingZoo Parallel API ----

    def observation_space(self, agent):
        self._check_agent(agent)
        return self._obs_space

    def action_space(self, agent):
        self._check_agent(agent)
        return self._act_space[agent]

    @property
    def observation_spaces(self):
        return {a: self._obs_space for a in self.possible_agents}

    @property
    def action_spaces(self):
        return dict(self._act_space)

    @property
    def num_agents(self):
        return len(self.agents)

    @property
    def max_num_agents(self):
        return len(self.possible_agents)

    def reset(self, seed=None, options=None):
        """Starts an episode: the scene (or, with randomize, a feasible sweep variant drawn from
        the seed's stream) at t = 0. Returns (observations, infos)."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            for k, a in enumerate(self.possible_agents):
                self._act_space[a].seed(int(seed) + k)
        options = options or {}
        self._scene, self._variant = self._base, None
        if "variant" in options:
            self._variant = int(options["variant"])
            self._scene = self._base.variant(self._variant)
            self._scene.validate()
        elif self.randomize:
            self._scene, self._variant = self._draw_variant()
        self._sim = _uavsim.Simulator(self._scene, controller=self._controller,
                                      agents=self.possible_agents,
                                      record=self.render_mode is not None)
        self._pending[:] = 0
        self._steps = 0
        self._events_seen = 0
        self.agents = list(self.possible_agents)
        st = self._sim.state()
        obs, dist = self._observe(st)
        track = self._tracking_error(st)
        infos = {a: {"t_s": st["t_s"], "tracking_error_m": float(track[k]),
                     "min_separation_m": float(dist[k].min()) if dist.shape[1] else np.inf,
                     "collision": False, "variant": self._variant}
                 for k, a in enumerate(self.agents)}
        return obs, infos

    def step(self, actions):
        """actions: {agent: int in 0..26} for every live agent. One tick. Returns (observations,
        rewards, terminations, truncations, infos)."""
        if self._sim is None:
            raise RuntimeError("FormationEnv.step: call reset() first")
        if not self.agents:
            raise RuntimeError("FormationEnv.step: the episode is over; call reset()")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"FormationEnv.step: no action for {', '.join(missing)}")
        extra = [a for a in actions if a not in self.agents]
        if extra:
            raise ValueError(f"FormationEnv.step: {', '.join(map(str, extra))} is not a live agent")
        for k, a in enumerate(self.agents):
            act = actions[a]
            if not self._act_space[a].contains(act):
                raise ValueError(f"FormationEnv.step: action for {a} must be an int in 0..26 "
                                 f"(an index into uavsim.TRENDS), got {act!r}")
            self._pending[k] = TRENDS[int(act)]
        self._sim.step()
        self._steps += 1
        st = self._sim.state()
        obs, dist = self._observe(st)

        # collisions during the step, from the run's events
        collided = np.zeros(len(self.agents), dtype=bool)
        any_collision = False
        events = self._sim.events(self._events_seen)
        self._events_seen += len(events)
        for e in events:
            if e["type"] != "collision":
                continue
            any_collision = True
            who = e.get("uavs") or [e.get("uav")]
            for k, a in enumerate(self.agents):
                if a in who:
                    collided[k] = True

        track = self._tracking_error(st)
        reward = -track / self.tracking_scale_m
        if dist.shape[1]:
            c = self._radius[self._agent_idx][:, None] + self._radius[self._neighbour_idx]
            reward -= self.separation_weight * np.clip((2 * c - dist) / c, 0, None).sum(axis=1)
        reward -= self.collision_penalty * collided

        done_time = self._sim.tick >= self._scene.ticks
        terminated = any_collision
        truncated = not terminated and (done_time or (self.max_steps is not None
                                                      and self._steps >= self.max_steps))
        if done_time and not self._sim.finished:
            self._sim.step()  # records the final tick: the run is complete
        rewards = {a: float(reward[k]) for k, a in enumerate(self.agents)}
        terminations = {a: bool(terminated) for a in self.agents}
        truncations = {a: bool(truncated) for a in self.agents}
        infos = {a: {"t_s": st["t_s"], "tracking_error_m": float(track[k]),
                     "min_separation_m": float(dist[k].min()) if dist.shape[1] else np.inf,
                     "collision": bool(collided[k])}
                 for k, a in enumerate(self.agents)}
        if terminated or truncated:
            self.agents = []
        return obs, rewards, terminations, truncations, infos

    def render(self):
        """The run so far at its last recorded tick: an (height, width, 3) uint8 RGB frame drawn
        by the OSMesa renderer (None when render_mode is None)."""
        if self.render_mode is None:
            return None
        if self._sim is None:
            raise RuntimeError("FormationEnv.render: call reset() first")
        if self._sim.tick == 0:
            return self._render_start()  # nothing is recorded before the first tick
        return self._sim.render(**self.render_options)

    def close(self):
        self._sim = None
        self.agents = []

    # ---- beyond the API ----

    @property
    def unwrapped(self):
        return self

    @property
    def sim(self):
        """the episode's uavsim.Simulator (None before reset)"""
        return self._sim

    @property
    def scene(self):
        """the scene flown this episode (a sweep variant with randomize)"""
        return self._scene

    def state(self):
        """the whole swarm now (Simulator.state())"""
        return self._sim.state()

    # ---- internals ----

    def _check_agent(self, agent):
        if agent not in self._act_space:
            raise KeyError(f"FormationEnv: no agent {agent!r}; possible_agents are "
                           f"{self.possible_agents}")

    def _controller(self, obs):
        return self._pending

    def _draw_variant(self):
        for _ in range(1000):
            seed = int(self._rng.integers(0, 2 ** 63 - 1))
            v = self._base.variant(seed)
            if v.infeasibility():
                continue
            try:
                v.validate()
            except ValueError:
                continue
            return v, seed
        raise RuntimeError("FormationEnv: no feasible sweep variant in 1000 draws; widen the "
                           "scene's sweep ranges or relax its feasibility rules")

    def _render_start(self):
        # the start, recorded by a one-tick run of the same scene (its first row is the state at
        # t = 0, whatever is commanded)
        probe = _uavsim.Simulator(self._scene, controller=lambda o: np.zeros((len(o["ids"]), 3),
                                                                            np.int8),
                                  record=True)
        probe.step()
        return probe.render(**self.render_options)

    def _observe(self, st):
        """(observations dict, distances (A, k) to the k nearest teammates)"""
        a = self._agent_idx
        pos, vel = st["pos_m"], st["vel_mps"]
        R = body_axes(st["pitch_rad"][a], st["yaw_rad"][a])  # (A, 3, 3)
        K = self.k_neighbors
        out = np.zeros((len(a), 10 + 6 * K), dtype=np.float64)
        out[:, 0] = st["speed_mps"][a]
        out[:, 1] = st["pitch_rad"][a]
        out[:, 2] = pos[a, 2]
        out[:, 3:6] = np.einsum("aij,aj->ai", R, st["target_m"][a] - pos[a])
        out[:, 6:9] = np.einsum("aij,aj->ai", R, st["target_vel_mps"][a])
        out[:, 9] = np.minimum(st["terrain_clearance_m"][a], self.terrain_cap_m)
        n = len(pos)
        d = np.linalg.norm(pos[None, :, :] - pos[a][:, None, :], axis=2)  # (A, N)
        d[np.arange(len(a)), a] = np.inf
        # every teammate, nearest first (ties by scene index): separation uses all of them
        order = np.argsort(d, axis=1, kind="stable")[:, :n - 1]
        self._neighbour_idx = order
        dist = np.take_along_axis(d, order, axis=1)
        k = min(K, n - 1)
        if k > 0:
            near = order[:, :k]
            rel_p = np.einsum("aij,akj->aki", R, pos[near] - pos[a][:, None, :])
            rel_v = np.einsum("aij,akj->aki", R, vel[near] - vel[a][:, None, :])
            out[:, 10:10 + 3 * k] = rel_p.reshape(len(a), 3 * k)
            out[:, 10 + 3 * K:10 + 3 * K + 3 * k] = rel_v.reshape(len(a), 3 * k)
        obs32 = out.astype(np.float32)
        return {ag: obs32[j] for j, ag in enumerate(self.possible_agents)}, dist

    def _tracking_error(self, st):
        a = self._agent_idx
        kinds = _uavsim.TARGET_KINDS
        kind = st["target_kind"][a]
        err = np.linalg.norm(st["target_m"][a] - st["pos_m"][a], axis=1)
        vel_err = np.linalg.norm(st["target_vel_mps"][a] - st["vel_mps"][a], axis=1) * 1.0
        err = np.where(kind == kinds.index("velocity"), vel_err, err)
        d = st["target_m"][a] - st["pos_m"][a]
        rho = np.hypot(d[:, 0], d[:, 1])
        orbit = np.hypot(rho - st["target_radius_m"][a], d[:, 2])
        return np.where(kind == kinds.index("loiter"), orbit, err)
