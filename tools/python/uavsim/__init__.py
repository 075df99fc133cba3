"""uavsim: fixed-wing UAV formation flight (the C++ simulator, from Python).

    import uavsim
    scene = uavsim.load_scene("scenes/paper_fig7.json", duration_s=60)
    metrics = uavsim.Simulator(scene).run()             # the scene's own controller (apf)
    sim = uavsim.Simulator(scene, controller=my_policy)  # my_policy(obs) -> commands, every tick
    env = uavsim.FormationEnv("scenes/paper_fig7.json", agents=["wing2"])  # PettingZoo Parallel

Everything runs in the C++ tick loop (same scene, same bytes, same trajectory hash as
`uavsim run`); Python sees numpy arrays with the C++ names, units and frames: metres, seconds,
radians, m/s; the inertial frame is x east, y north, z up; yaw from +x towards +y.

The observation a controller callable receives each tick (`obs`, a dict; N = scene.size, arrays
in scene order, built fresh every tick so a controller may keep them):

    t_s               float     time of this tick (s)
    tick              int       tick index (t_s = tick * dt_s)
    dt_s              float     tick length (s)
    ids               tuple     the UAV ids (the same object every tick)
    agents            (K,) int  scene indices of the UAVs the callable flies (read-only)
    pos_m             (N, 3)    positions at t_s (m)
    pitch_rad         (N,)      pitch, positive nose-up (rad)
    yaw_rad           (N,)      yaw in (-pi, pi], from +x (east) towards +y (north) (rad)
    speed_mps         (N,)      speed along the heading (m/s)
    vel_mps           (N, 3)    velocity: speed_mps along the heading (m/s)
    pitch_rate_rps    (N,)      pitch rate of the last tick (rad/s)
    yaw_rate_rps      (N,)      yaw rate of the last tick (rad/s)
    target_m          (N, 3)    the formation manager's target: a wingman's slot, the leader's
                                next waypoint, a target area or an orbit's centre (m)
    target_vel_mps    (N, 3)    the target's velocity (a slot's) or the velocity to fly (the
                                leader's formation frame) (m/s); zero for areas and orbits
    target_speed_mps  (N,)      desired speed towards an area or around an orbit (m/s)
    target_radius_m   (N,)      orbit radius (m), 0 otherwise
    target_kind       (N,) int  index into TARGET_KINDS (velocity, slot, area, loiter)
    phase             (N,) int  index into PHASES (assemble, formation, disperse, loiter)

It returns the commands: an (N, 3) integer array of trends (f_l, f_pitch, f_yaw), each -1, 0 or
1, for the paper model (eq. 5; TRENDS lists all 27), or an (N, 3) float array of velocities (m/s,
inertial frame) for the point-mass model. Or a dict of them and what a C++ controller's Decision
says besides (each a bool array, a row per UAV as the commands', all False when left out):

    {"commands": ..., "no_way_out": ..., "avoiding": ...}

no_way_out: no command it weighed keeps the UAV out of contact, so its seniors avoid it too for a
prediction horizon (priority escalation); avoiding: the command steers clear of something, and
the altitude-discipline metric does not count the tick.
"""
from . import _uavsim
from ._uavsim import (HAS_RENDER, MODELS, PHASES, TARGET_KINDS, TRAJECTORY_COLUMNS, TRENDS,
                      Scene, Simulator, __version__, controllers, load_plugin)

__all__ = ["load_scene", "Scene", "Simulator", "controllers", "load_plugin", "check",
           "FormationEnv", "TRENDS", "PHASES", "TARGET_KINDS", "MODELS", "TRAJECTORY_COLUMNS",
           "HAS_RENDER", "trend_index", "__version__"]

_OVERRIDES = ("dt_s", "duration_s", "model", "avoidance", "controller", "seed")


def load_scene(path, **overrides):
    """Loads and validates a scene file (JSON with comments; scenes/README.md has the format).

    overrides are the command line's scene flags: dt_s, duration_s, model ("paper" |
    "pointmass"), avoidance ("priority" | "mutual" | "none"), controller (a name from
    controllers()), seed. A bad file or value raises ValueError with the simulator's one-line
    message (the file, the key path and what is valid)."""
    return _uavsim._load_scene(path, overrides)


def trend_index(f):
    """The index into TRENDS of the trend f = (f_l, f_pitch, f_yaw)."""
    import numpy as np
    hit = np.flatnonzero((TRENDS == np.asarray(f, dtype=np.int8)).all(axis=1))
    if hit.size != 1:
        raise ValueError(f"trend_index: {tuple(f)} is not a trend (each entry -1, 0 or 1)")
    return int(hit[0])


from ._check import check  # noqa: E402
from ._env import FormationEnv  # noqa: E402
