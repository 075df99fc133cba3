"""The uavsim Python package against the simulator it binds: the same run hashes and writes the
same bytes as `uavsim run`; a Python controller's commands are what is flown and recorded;
invalid commands are refused naming the UAV and the tick, with nothing written; agents= mixes a
Python callable with the scene's own controller."""
import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

from conftest import PYTHON, REPO, read_trajectory, scene_path

FIG7 = scene_path("paper_fig7.json")


def cli_run(uavsim_bin, scene, out, *flags):
    res = subprocess.run([uavsim_bin, "run", scene, "--out", str(out), "-q", *flags],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    hashes = [ln.split()[1] for ln in res.stdout.splitlines() if ln.startswith("hash")]
    assert len(hashes) == 1, res.stdout
    return hashes[0]


def wobble(n, tick):
    """every trend, cycling differently per UAV (as tests/sim/controller_seam_test.cpp)"""
    from uavsim import TRENDS
    return TRENDS[(tick * 7 + np.arange(n) * 5) % 27]


# ---- scenes ----

def test_load_scene_properties_and_overrides(uavsim):
    s = uavsim.load_scene(FIG7)
    assert s.uav_ids == ["lead", "wing1", "wing2", "wing3", "wing4"]
    assert (s.size, s.dt_s, s.duration_s, s.model, s.name, s.controller) == \
        (5, 0.1, 200.0, "paper", "paper_fig7", "apf")
    assert s.file == FIG7 and s.ticks == 2000
    o = uavsim.load_scene(FIG7, dt_s=0.05, duration_s=10, model="pointmass",
                          controller="guidance", avoidance="mutual", seed=3)
    assert (o.dt_s, o.duration_s, o.model, o.controller, o.avoidance, o.seed, o.ticks) == \
        (0.05, 10.0, "pointmass", "guidance", "mutual", 3, 200)


def test_bad_scene_files_and_overrides_raise_value_error(uavsim, write_scene):
    with pytest.raises(ValueError, match="nope.json: no such scene file"):
        uavsim.load_scene("nope.json")
    bad = write_scene({"uavs": [{"id": "a", "position_m": [0, 0, 1000], "target_m": [1, 1, 1],
                                 "yaw_dgr": 3}]}, name="typo.json")
    with pytest.raises(ValueError) as e:
        uavsim.load_scene(bad)
    msg = str(e.value)
    assert "typo.json" in msg and "yaw_dgr" in msg and "\n" not in msg
    with pytest.raises(ValueError, match=r"^dt_s: must lie in \(0, 1\]"):
        uavsim.load_scene(FIG7, dt_s=-1)
    with pytest.raises(ValueError, match="model"):
        uavsim.load_scene(FIG7, model="jet")
    with pytest.raises(ValueError, match="seed"):
        uavsim.load_scene(FIG7, seed=-1)
    with pytest.raises(TypeError, match="unknown scene override 'dt'"):
        uavsim.load_scene(FIG7, dt=0.1)
    with pytest.raises(TypeError, match="duration_s: must be a number"):
        uavsim.load_scene(FIG7, duration_s="10")


def test_controllers_match_the_cli(uavsim, uavsim_bin):
    res = subprocess.run([uavsim_bin, "controllers"], capture_output=True, text=True, check=True)
    cli = [ln.split(None, 1) for ln in res.stdout.splitlines()]
    assert [(n, d.strip()) for n, d in cli] == uavsim.controllers()
    assert uavsim.controllers()[0][0] == "apf"


def test_trend_table(uavsim):
    t = uavsim.TRENDS
    assert t.shape == (27, 3) and t.dtype == np.int8
    assert set(np.unique(t)) == {-1, 0, 1}
    assert len({tuple(r) for r in t}) == 27
    assert tuple(t[0]) == (0, 0, 0)  # the tie-break rule's first
    assert not t.flags.writeable
    assert uavsim.trend_index((1, -1, 0)) == next(k for k in range(27)
                                                  if tuple(t[k]) == (1, -1, 0))
    assert uavsim.PHASES == ("assemble", "formation", "disperse", "loiter", "lost", "removed")
    assert uavsim.TARGET_KINDS == ("velocity", "slot", "area", "loiter")


# ---- a run from Python is the CLI's run ----

def test_hash_equals_the_cli(uavsim, uavsim_bin, tmp_path):
    cli_hash = cli_run(uavsim_bin, FIG7, tmp_path / "cli")
    sim = uavsim.Simulator(uavsim.load_scene(FIG7))
    m = sim.run()
    assert m["trajectory_hash"] == cli_hash == sim.trajectory_hash()
    assert m["completed"] and m["ticks"] == 2000
    with open(tmp_path / "cli" / "metrics.json") as f:
        cli_m = json.load(f)
    cli_m.pop("wall_time_s"), m.pop("wall_time_s")
    assert m == cli_m


def test_threads_trajectory_and_record_every(uavsim, uavsim_bin, tmp_path):
    swarm = os.path.join(REPO, "scenes", "swarm_100.json")
    hashes = set()
    for threads in (1, 2, 3):
        sim = uavsim.Simulator(uavsim.load_scene(swarm, duration_s=5), threads=threads)
        hashes.add(sim.run()["trajectory_hash"])
    assert len(hashes) == 1  # byte-identical for any thread count
    cli_run(uavsim_bin, FIG7, tmp_path / "cli", "--duration", "10", "--trajectory", "hdf5",
            "--record-every", "5")
    scene = uavsim.load_scene(FIG7, duration_s=10)
    uavsim.Simulator(scene, out_dir=tmp_path / "py", trajectory="hdf5", record_every=5).run()
    assert sorted(os.listdir(tmp_path / "py")) == sorted(os.listdir(tmp_path / "cli"))
    assert "trajectory.h5" in os.listdir(tmp_path / "py")
    for bad in (dict(threads=-1), dict(out_dir=tmp_path / "x", trajectory="parquet"),
                dict(out_dir=tmp_path / "y", record_every=0), dict(trajectory="hdf5")):
        with pytest.raises(ValueError):
            uavsim.Simulator(scene, **bad)
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


def test_stage_times_cover_every_stage_and_change_nothing(uavsim):
    scene = uavsim.load_scene(FIG7, duration_s=10)
    timed = uavsim.Simulator(scene, time_stages=True, threads=2)
    t0 = time.perf_counter()
    m = timed.run()
    wall = time.perf_counter() - t0
    assert m["trajectory_hash"] == uavsim.Simulator(scene, threads=1).run()["trajectory_hash"]
    t = timed.stage_times()
    assert list(t) == ["targets", "plan.prepare", "plan.neighbours", "plan.levels", "plan.decide",
                       "measure", "record", "integrate", "sync", "detect"]
    ticks = m["ticks"]
    for name, v in t.items():
        # the last tick stops after record
        assert v["runs"] == ticks + (0 if name in ("integrate", "sync", "detect") else 1), name
        assert v["seconds"] >= 0
    assert t["plan.decide"]["seconds"] > 0
    assert sum(v["seconds"] for v in t.values()) <= wall
    with pytest.raises(RuntimeError, match="time_stages=True"):
        uavsim.Simulator(scene).stage_times()


def test_out_dir_holds_exactly_what_uavsim_run_writes(uavsim, uavsim_bin, tmp_path):
    cli_run(uavsim_bin, FIG7, tmp_path / "cli", "--duration", "30")
    scene = uavsim.load_scene(FIG7, duration_s=30)
    m = uavsim.Simulator(scene, out_dir=tmp_path / "py").run()
    assert sorted(os.listdir(tmp_path / "py")) == sorted(os.listdir(tmp_path / "cli"))
    for name in ("trajectory.csv", "events.jsonl", "run_scene.json"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    with open(tmp_path / "py" / "metrics.json") as f:
        assert json.load(f) == m


def test_step_state_and_metrics_agree_with_the_files(uavsim, tmp_path):
    scene = uavsim.load_scene(FIG7, duration_s=20)
    sim = uavsim.Simulator(scene, out_dir=tmp_path / "run")
    n = scene.size
    seen = {}
    steps = 0
    while True:
        st = sim.state()
        seen[st["tick"]] = st
        assert st["t_s"] == pytest.approx(st["tick"] * scene.dt_s, abs=1e-12)
        mid = sim.metrics()
        assert mid["ticks"] == sim.tick and not mid["completed"]
        if not sim.step():
            break
        steps += 1
    assert steps == scene.ticks and sim.finished and not sim.step()
    with open(tmp_path / "run" / "metrics.json") as f:
        on_disk = json.load(f)
    assert sim.metrics() == on_disk
    assert on_disk["completed"] and on_disk["wall_time_s"] > 0
    assert on_disk["trajectory_hash"] == sim.trajectory_hash()
    tr = read_trajectory(tmp_path / "run")
    ticks = len(tr["t_s"]) // n
    assert ticks == scene.ticks + 1
    for k in (0, 1, 57, ticks - 1):
        st = seen[k]
        rows = slice(k * n, (k + 1) * n)
        pos = np.stack([tr["x_m"][rows], tr["y_m"][rows], tr["z_m"][rows]], axis=1)
        np.testing.assert_array_equal(st["pos_m"], pos)
        np.testing.assert_array_equal(st["yaw_rad"], tr["yaw_rad"][rows])
        np.testing.assert_array_equal(st["speed_mps"], tr["speed_mps"][rows])
        # the targets state() gives are the ones the tick at t_s records
        tgt = np.stack([tr["target_x_m"][rows], tr["target_y_m"][rows], tr["target_z_m"][rows]],
                       axis=1)
        np.testing.assert_array_equal(st["target_m"], tgt)
        assert [uavsim.PHASES[p] for p in st["phase"]] == list(tr["phase"][rows])
        if k > 0:  # the command applied over the tick that led to t_s
            prev = slice((k - 1) * n, k * n)
            cmd = np.stack([tr["f_l"][prev], tr["f_pitch"][prev], tr["f_yaw"][prev]], axis=1)
            np.testing.assert_array_equal(st["cmd"], cmd)
            np.testing.assert_array_equal(st["yaw_rate_rps"], tr["yaw_rate_rps"][prev])


def test_events_are_the_runs(uavsim, tmp_path):
    sim = uavsim.Simulator(uavsim.load_scene(FIG7, duration_s=40), out_dir=tmp_path / "r")
    sim.run()
    with open(tmp_path / "r" / "events.jsonl") as f:
        on_disk = [json.loads(ln) for ln in f]
    assert sim.events() == on_disk and any(e["type"] == "assembled" for e in on_disk)
    assert sim.events(3) == on_disk[3:]


# ---- a Python controller ----

def test_python_commands_are_flown_and_recorded_exactly(uavsim, tmp_path):
    scene = uavsim.load_scene(FIG7, duration_s=3)
    n = scene.size
    seen = []

    def ctl(obs):
        seen.append(obs)
        return wobble(n, obs["tick"])

    sim = uavsim.Simulator(scene, controller=ctl, out_dir=tmp_path / "run")
    m = sim.run()
    assert m["completed"] and sim.controller_name == "python"
    tr = read_trajectory(tmp_path / "run")
    ticks = len(tr["t_s"]) // n
    assert ticks == 31 and len(seen) == 31
    f = np.stack([tr["f_l"], tr["f_pitch"], tr["f_yaw"]], axis=1).reshape(ticks, n, 3)
    for k in range(ticks):
        np.testing.assert_array_equal(f[k], wobble(n, k), err_msg=f"tick {k}")
    # each observation is the state the CSV records at its tick
    for k in (0, 9, 30):
        obs = seen[k]
        assert obs["tick"] == k and obs["t_s"] == tr["t_s"][k * n]
        rows = slice(k * n, (k + 1) * n)
        np.testing.assert_array_equal(obs["pos_m"][:, 0], tr["x_m"][rows])
        np.testing.assert_array_equal(obs["pitch_rad"], tr["pitch_rad"][rows])
        np.testing.assert_array_equal(obs["target_m"][:, 1], tr["target_y_m"][rows])
        assert obs["ids"] == tuple(scene.uav_ids)
    # with the model's own speed along the heading
    o = seen[9]
    h = np.stack([np.cos(o["pitch_rad"]) * np.cos(o["yaw_rad"]),
                  np.cos(o["pitch_rad"]) * np.sin(o["yaw_rad"]), np.sin(o["pitch_rad"])], axis=1)
    np.testing.assert_allclose(o["vel_mps"], o["speed_mps"][:, None] * h, rtol=1e-12)


def test_obs_arrays(uavsim):
    scene = uavsim.load_scene(FIG7, duration_s=1)
    n = scene.size
    got = {}

    def ctl(obs):
        got.update(obs)
        return np.zeros((n, 3), np.int8)

    uavsim.Simulator(scene, controller=ctl).step()
    for key in ("pos_m", "vel_mps", "target_m", "target_vel_mps"):
        assert got[key].shape == (n, 3) and got[key].dtype == np.float64, key
    for key in ("pitch_rad", "yaw_rad", "speed_mps", "pitch_rate_rps", "yaw_rate_rps",
                "target_speed_mps", "target_radius_m"):
        assert got[key].shape == (n,) and got[key].dtype == np.float64, key
    for key in ("phase", "target_kind"):
        assert got[key].shape == (n,) and got[key].dtype.kind == "i", key
    kinds = [uavsim.TARGET_KINDS[k] for k in got["target_kind"]]
    assert kinds == ["velocity"] + ["slot"] * (n - 1)  # the leader flies the frame
    assert list(got["agents"]) == list(range(n))
    assert got["tick"] == 0 and got["t_s"] == 0.0 and got["dt_s"] == 0.1
    np.testing.assert_array_equal(got["pos_m"][0], [0, 0, 1000])


def test_point_mass_velocities_are_flown(uavsim, tmp_path):
    scene = uavsim.load_scene(scene_path("paper_fig5_a.json"), model="pointmass", duration_s=2)
    n = scene.size
    v = np.zeros((n, 3))
    v[:, 0] = 150.0  # east at 150 m/s

    sim = uavsim.Simulator(scene, controller=lambda obs: v, out_dir=tmp_path / "pm")
    start = sim.state()["pos_m"].copy()
    sim.step()
    st = sim.state()
    np.testing.assert_allclose(st["pos_m"] - start, [[15.0, 0, 0]] * n, atol=1e-9)
    np.testing.assert_array_equal(st["cmd_vel_mps"], v)
    sim.run()
    tr = read_trajectory(tmp_path / "pm")
    assert (tr["f_l"] == 0).all() and (tr["f_yaw"] == 0).all()  # no trends in this model


def _set(c, ij, v, dtype=None):
    c = c.astype(dtype) if dtype else c.copy()
    c[ij] = v
    return c


# (name, the bad commands made from valid int8 zeros, the UAV named, what the message says)
BAD_PAPER = [
    ("two", lambda c: _set(c, (3, 1), 2), "wing3", "f_pitch is 2;"),
    ("minus_five", lambda c: _set(c, (3, 2), -5), "wing3", "f_yaw is -5;"),
    ("beyond_int8", lambda c: _set(c, (3, 0), 300, np.int64), "wing3", "f_l is 300;"),
    ("huge_unsigned", lambda c: _set(c, (3, 0), 2 ** 64 - 1, np.uint64), "wing3",
     "f_l is 18446744073709551615;"),
    ("float", lambda c: c.astype(np.float64), "lead", "dtype float64"),
    ("bool", lambda c: c.astype(bool), "lead", "dtype bool"),
    ("str", lambda c: c.astype(str), "lead", "dtype <U"),
    ("columns", lambda c: c[:, :2], "lead", "shape (5, 2)"),
    ("rows", lambda c: c[:4], "wing4", "shape (4, 3)"),
    ("flat", lambda c: c.reshape(-1), "lead", "shape (15,)"),
    ("none", lambda c: None, "lead", "returned None"),
]


@pytest.mark.parametrize("name,make,uav,what", BAD_PAPER, ids=[b[0] for b in BAD_PAPER])
def test_invalid_paper_commands_raise_naming_uav_and_tick(uavsim, tmp_path, name, make, uav,
                                                          what):
    scene = uavsim.load_scene(FIG7, duration_s=5)
    bad_tick = 5

    def ctl(obs):
        c = np.zeros((5, 3), dtype=np.int8)
        return c if obs["tick"] < bad_tick else make(c)

    out = tmp_path / "run"
    sim = uavsim.Simulator(scene, controller=ctl, out_dir=out)
    with pytest.raises(ValueError) as e:
        sim.run()
    msg = str(e.value)
    idx = scene.uav_ids.index(uav)
    assert msg.startswith(f"controller 'python' gave UAV '{uav}' (uavs[{idx}]) at tick 5 "
                          f"(t = 0.5 s) an invalid command: "), msg
    assert what in msg, msg
    assert not out.exists(), "a run that raised left its output folder behind"
    assert sim.finished and not sim.step()
    assert sim.metrics()["completed"] is False


@pytest.mark.parametrize("name,value,what", [
    ("nan", np.nan, r"vel_mps\[2\] \(z\) is not finite"),
    ("inf", np.inf, r"vel_mps\[2\] \(z\) is not finite"),
    ("complex", None, "dtype complex128"),
])
def test_invalid_point_mass_commands(uavsim, tmp_path, name, value, what):
    scene = uavsim.load_scene(FIG7, model="pointmass", duration_s=5)

    def ctl(obs):
        v = obs["vel_mps"].copy()
        if obs["tick"] == 7:
            if value is None:
                return v.astype(np.complex128)
            v[2, 2] = value
        return v

    out = tmp_path / "run"
    with pytest.raises(ValueError, match=r"^controller 'python' gave UAV '(wing2|lead)' "
                                         r"\(uavs\[(2|0)\]\) at tick 7 \(t = 0\.7 s\) an invalid "
                                         r"command: .*" + what):
        uavsim.Simulator(scene, controller=ctl, out_dir=out).run()
    assert not out.exists()


def test_a_failed_run_leaves_the_previous_outputs(uavsim, tmp_path):
    scene = uavsim.load_scene(FIG7, duration_s=2)
    out = tmp_path / "run"
    uavsim.Simulator(scene, out_dir=out).run()
    before = {f: (out / f).read_bytes() for f in os.listdir(out)}

    def ctl(obs):
        c = np.zeros((5, 3), np.int8)
        c[1, 0] = 2 if obs["tick"] == 3 else 0
        return c

    with pytest.raises(ValueError, match="wing1"):
        uavsim.Simulator(scene, controller=ctl, out_dir=out).run()
    assert {f: (out / f).read_bytes() for f in os.listdir(out)} == before


def test_cpp_controller_input_error_is_value_error(uavsim, tmp_path):
    plugin = os.path.join(REPO, "build", "tests", "libuavsim_bad_plugin.so")
    if not os.path.exists(plugin):
        pytest.skip(f"{plugin} not built (BUILD_TESTING)")
    uavsim.load_plugin(plugin)
    scene = uavsim.load_scene(FIG7, controller="bad", duration_s=5)
    out = tmp_path / "run"
    with pytest.raises(ValueError, match=r"^controller 'bad' gave UAV 'wing3' \(uavs\[3\]\) at "
                                         r"tick 12 \(t = 1\.2 s\) an invalid command: f_pitch "
                                         r"is 2"):
        uavsim.Simulator(scene, out_dir=out).run()
    assert not out.exists()
    # the same through the mixed controller: the built-in half is named
    with pytest.raises(ValueError, match=r"^controller 'python\+bad' gave UAV 'wing3'"):
        uavsim.Simulator(scene, controller=lambda o: np.zeros((1, 3), np.int8),
                         agents=["wing1"]).run()
    with pytest.raises(ValueError, match="load_plugin: nope.so: no such file"):
        uavsim.load_plugin("nope.so")
    # built for another plugin interface: refused before any of it runs (its entry aborts)
    future = os.path.join(REPO, "build", "tests", "libuavsim_abi_future_plugin.so")
    with pytest.raises(ValueError, match=r"built for plugin interface 999, this uavsim has \d+: "
                                         r"rebuild it"):
        uavsim.load_plugin(future)


def test_callable_exception_propagates_unchanged(uavsim, tmp_path):
    class Oops(Exception):
        pass

    raised = Oops("at tick 7")

    def ctl(obs):
        if obs["tick"] == 7:
            raise raised
        return np.zeros((5, 3), np.int8)

    out = tmp_path / "run"
    sim = uavsim.Simulator(uavsim.load_scene(FIG7, duration_s=5), controller=ctl, out_dir=out)
    with pytest.raises(Oops) as e:
        sim.run()
    assert e.value is raised
    assert not out.exists()
    assert sim.metrics()["stop_reason"] == "controller raised Oops"
    assert sim.tick == 7 and not sim.step()
    # and through step()
    sim = uavsim.Simulator(uavsim.load_scene(FIG7, duration_s=5), controller=ctl, out_dir=out)
    for _ in range(7):
        assert sim.step()
    with pytest.raises(Oops):
        sim.step()
    assert not out.exists()


def test_controller_argument_errors(uavsim):
    scene = uavsim.load_scene(FIG7, duration_s=1)
    with pytest.raises(TypeError, match="controller: must be a callable"):
        uavsim.Simulator(scene, controller=3)
    with pytest.raises(ValueError, match="agents: needs a controller callable"):
        uavsim.Simulator(scene, agents=["wing1"])
    with pytest.raises(ValueError, match="agents: no UAV 'wing9'"):
        uavsim.Simulator(scene, controller=lambda o: None, agents=["wing9"])
    with pytest.raises(ValueError, match="named twice"):
        uavsim.Simulator(scene, controller=lambda o: None, agents=["wing1", 1])
    with pytest.raises(ValueError, match="out"):
        f = os.path.join(REPO, "scenes", "paper_fig7.json")
        uavsim.Simulator(scene, out_dir=f)  # a file, not a folder


# ---- agents=: a Python callable for some, the scene's controller for the rest ----

def _rows(tr, n, uavs, until_t):
    keep = (tr["t_s"] < until_t) & np.isin(tr["uav"], uavs)
    cols = [c for c in tr if c not in ("phase", "uav")]
    return np.stack([tr[c][keep] for c in cols], axis=1), tr["phase"][keep]


def test_agents_mix_python_and_built_in(uavsim, tmp_path):
    scene = uavsim.load_scene(FIG7, duration_s=60)
    n = scene.size
    pure = uavsim.Simulator(scene, out_dir=tmp_path / "pure")
    assembly = pure.run()["assembly_time_s"]
    assert assembly is not None
    # wing4 ranks last, so under priority avoidance nobody avoids it: until the formation could
    # have assembled without it, the others fly exactly as in the pure run
    mixed = uavsim.Simulator(scene, controller=lambda obs: np.zeros((1, 3), np.int8),
                             agents=["wing4"], out_dir=tmp_path / "mixed")
    m = mixed.run()
    assert mixed.controller_name == "python+apf"
    assert m["assembly_time_s"] is None  # wing4 flies straight on and never joins
    tp, tm = read_trajectory(tmp_path / "pure"), read_trajectory(tmp_path / "mixed")
    others = ["lead", "wing1", "wing2", "wing3"]
    a, pa = _rows(tp, n, others, assembly)
    b, pb = _rows(tm, n, others, assembly)
    assert len(a) == 4 * round(assembly / scene.dt_s)
    np.testing.assert_array_equal(a, b)
    assert (pa == pb).all()
    w4 = tm["uav"] == "wing4"
    assert (tm["f_l"][w4] == 0).all() and (tm["f_yaw"][w4] == 0).all()
    assert (tp["f_yaw"][tp["uav"] == "wing4"] != 0).any()  # the built-in would have turned it

    # (N, 3) answers: only the agents' rows are used
    def full(obs):
        c = np.ones((n, 3), np.int8)
        c[4] = 0
        return c

    again = uavsim.Simulator(scene, controller=full, agents=["wing4"])
    assert again.run()["trajectory_hash"] == m["trajectory_hash"]


def test_agents_flags_no_way_out_escalates_and_avoiding_is_kept(uavsim, tmp_path):
    # Figure 4's swap: wing2 (the junior) flown straight on by Python, across the side wing1 (its
    # senior, the APF) swaps to. Under the paper's rule wing1 ignores it; an answer with
    # no_way_out escalates it (sim/stages.h: its seniors avoid it for a horizon), and wing1 then
    # steers clear of it
    scene = uavsim.load_scene(scene_path("paper_fig4_swap.json"), duration_s=60)
    straight = np.zeros((1, 3), np.int8)

    def run(name, answer, agent="wing2", sc=scene):
        sim = uavsim.Simulator(sc, controller=lambda obs: answer, agents=[agent],
                               out_dir=tmp_path / name)
        m = sim.run()
        tr = read_trajectory(tmp_path / name)
        keep = tr["uav"] == "wing1"
        return m, np.stack([tr[c][keep] for c in ("x_m", "y_m", "z_m")], axis=1)

    m_plain, w1_plain = run("plain", straight)
    m_false, w1_false = run("false", {"commands": straight, "no_way_out": np.zeros(1, bool),
                                      "avoiding": np.zeros(scene.size, bool)})
    assert m_false["trajectory_hash"] == m_plain["trajectory_hash"]  # all false: as an array
    _, w1_true = run("true", {"commands": straight, "no_way_out": np.ones(1, bool)})
    assert w1_true.shape == w1_plain.shape
    assert np.abs(w1_true - w1_plain).max() > 0.5  # its senior now steers clear of it
    # avoiding: a climbing wing4 of Figure 7 leaves the altitude it held, which the altitude
    # discipline metric counts, unless it says it is steering clear of something
    fig7 = uavsim.load_scene(FIG7, duration_s=60)
    climb = np.array([[0, 1, 0]], np.int8)
    m_climb, _ = run("climb", climb, "wing4", fig7)
    m_av, _ = run("avoiding", {"commands": climb, "avoiding": np.ones(1, bool)}, "wing4", fig7)
    assert m_av["trajectory_hash"] == m_climb["trajectory_hash"]  # the same flight
    w4 = [u["id"] for u in m_climb["per_uav"]].index("wing4")
    assert m_climb["per_uav"][w4]["max_altitude_error_m"] > 50
    assert m_av["per_uav"][w4]["max_altitude_error_m"] == 0


def test_agents_flags_bad_answers_name_the_key_and_what_is_valid(uavsim):
    scene = uavsim.load_scene(FIG7, duration_s=1)
    straight = np.zeros((2, 3), np.int8)
    cases = [
        ({"commands": straight, "no_way_out": np.zeros(3, bool)},
         r"its no_way_out has shape \(3,\); want a bool array of shape \(2,\) in agents order "
         r"or \(5,\) in scene order"),
        ({"commands": straight, "avoiding": np.zeros(2, np.int8)},
         r"its avoiding is of dtype int8; want a bool array"),
        ({"commands": straight, "no_way_out": np.zeros(2, bool), "panic": 1},
         r"its answer has the key 'panic'; valid: commands, no_way_out, avoiding"),
        ({"no_way_out": np.zeros(2, bool)}, r"its answer \(a dict\) has no 'commands'"),
    ]
    for answer, message in cases:
        # mixed mode: the built-in flies the others, and the message names both deciders
        with pytest.raises(ValueError,
                           match=r"^controller 'python\+apf' gave UAV 'wing4' .*" + message):
            uavsim.Simulator(scene, controller=lambda obs, a=answer: a,
                             agents=["wing4", "wing2"]).run()


def test_agents_rows_follow_agents_order(uavsim, tmp_path):
    scene = uavsim.load_scene(FIG7, duration_s=1)
    sim = uavsim.Simulator(scene, controller=lambda obs: np.array([[0, 0, 1], [0, 0, -1]]),
                           agents=["wing4", "wing2"], out_dir=tmp_path / "r")
    sim.run()
    tr = read_trajectory(tmp_path / "r")
    assert (tr["f_yaw"][tr["uav"] == "wing4"] == 1).all()
    assert (tr["f_yaw"][tr["uav"] == "wing2"] == -1).all()
    seen = {}

    def ctl(obs):
        seen["agents"] = obs["agents"]
        return np.zeros((2, 3), np.int8)

    uavsim.Simulator(scene, controller=ctl, agents=["wing4", "wing2"]).step()
    assert list(seen["agents"]) == [4, 2]


# ---- the GIL and Ctrl-C ----

def test_run_releases_the_gil(uavsim):
    scene = uavsim.load_scene(FIG7)
    done = threading.Event()
    count = 0

    def work():
        uavsim.Simulator(scene).run()
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        count += 1
    t.join()
    # holding the GIL for the whole run would let this loop run only at the switch interval
    assert count > 1000


def test_ctrl_c_stops_run_and_writes_nothing(tmp_path):
    out = tmp_path / "run"
    # Python's own Ctrl-C handler, installed here: a child started from a background job of a
    # non-interactive shell inherits SIGINT ignored, and Python then installs none
    code = f"""
import signal, sys, uavsim
signal.signal(signal.SIGINT, signal.default_int_handler)
sim = uavsim.Simulator(uavsim.load_scene({scene_path('soak_1h.json')!r}, dt_s=0.01),
                       out_dir={str(out)!r})
print("started", flush=True)
try:
    sim.run()
    print("finished")
except KeyboardInterrupt:
    m = sim.metrics()
    print("interrupted", m["stop_reason"], m["ticks"] < 360000)
"""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([os.path.join(REPO, "build", "python"),
                                         env.get("PYTHONPATH", "")])
    p = subprocess.Popen([PYTHON, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=env)
    assert p.stdout.readline().strip() == "started"
    time.sleep(0.5)
    p.send_signal(2)  # SIGINT
    out_text, err = p.communicate(timeout=120)
    assert out_text.strip() == "interrupted interrupted True", err
    assert not out.exists()


def test_a_controller_cannot_step_its_own_simulator(uavsim):
    holder = {}

    def ctl(obs):
        holder["sim"].step()  # re-entering the tick loop from inside a tick

    holder["sim"] = uavsim.Simulator(uavsim.load_scene(FIG7, duration_s=1), controller=ctl)
    with pytest.raises(RuntimeError, match="already running"):
        holder["sim"].step()
