"""uavsim.FormationEnv: the PettingZoo Parallel API's shapes, observations checked against
hand-computed body-frame geometry, determinism from the seed, rewards as documented,
termination on collision, truncation, render()."""
import numpy as np
import pytest

from conftest import scene_path

FIG7 = scene_path("paper_fig7.json")


def two_uav_scene(write_scene, a_yaw=90, b_pos=(0, 500, 1100), b_yaw=0, target_a=(300, 0, 1000),
                  name="two.json", duration_s=30):
    """no formation: each UAV flies to its own target area"""
    return write_scene({
        "name": name[:-5], "dt_s": 0.1, "duration_s": duration_s,
        "uavs": [
            {"id": "a", "position_m": [0, 0, 1000], "yaw_deg": a_yaw, "speed_mps": 100,
             "target_m": list(target_a)},
            {"id": "b", "position_m": list(b_pos), "yaw_deg": b_yaw, "speed_mps": 100,
             "target_m": [5000, 5000, 1000]},
        ]}, name=name)


def test_api_shapes(uavsim):
    env = uavsim.FormationEnv(FIG7, k_neighbors=3, max_steps=4)
    assert env.possible_agents == ["lead", "wing1", "wing2", "wing3", "wing4"]
    assert env.agents == []
    obs, infos = env.reset(seed=0)
    assert env.agents == env.possible_agents and env.num_agents == 5
    assert set(obs) == set(infos) == set(env.agents)
    for a in env.agents:
        space = env.observation_space(a)
        assert space.shape == (10 + 6 * 3,) and obs[a].shape == space.shape
        assert obs[a].dtype == np.float32 and space.contains(obs[a])
        act = env.action_space(a)
        assert act.n == 27 == len(uavsim.TRENDS)
        assert act.contains(act.sample()) and not act.contains(27) and not act.contains(-1)
    for step in range(4):
        out = env.step({a: env.action_space(a).sample() for a in env.agents})
        obs, rewards, terms, truncs, infos = out
        for d in out:
            assert set(d) == set(env.possible_agents)
        assert all(isinstance(r, float) for r in rewards.values())
        assert set(infos["wing1"]) >= {"t_s", "tracking_error_m", "min_separation_m", "collision"}
        assert infos["wing1"]["t_s"] == pytest.approx(0.1 * (step + 1))
    assert all(truncs.values()) and not any(terms.values()) and env.agents == []
    with pytest.raises(RuntimeError, match="episode is over"):
        env.step({})
    with pytest.raises(KeyError):
        env.action_space("nobody")


def test_observation_in_the_body_frame(uavsim, write_scene):
    # a heads north (yaw 90), its target area 300 m east: straight off its right wing; b is
    # 500 m ahead and 100 m up, flying east
    env = uavsim.FormationEnv(two_uav_scene(write_scene), k_neighbors=1)
    obs, infos = env.reset()
    o = obs["a"].astype(np.float64)
    assert o.shape == (16,)
    np.testing.assert_allclose(o[0:3], [100, 0, 1000])             # speed, pitch, altitude
    np.testing.assert_allclose(o[3:6], [0, 300, 0], atol=1e-9)     # target: right, 300 m
    np.testing.assert_allclose(o[6:9], [0, 0, 0], atol=1e-9)       # an area does not move
    assert o[9] == 1000                                            # flat ground at z = 0
    np.testing.assert_allclose(o[10:13], [500, 0, 100], atol=1e-4)  # b: ahead and above
    # b's velocity relative to a's: (100, -100, 0) east/north -> back 100, right 100
    np.testing.assert_allclose(o[13:16], [-100, 100, 0], atol=1e-4)
    assert infos["a"]["tracking_error_m"] == pytest.approx(300)
    assert infos["a"]["min_separation_m"] == pytest.approx(np.hypot(500, 100))
    # and for b (heading east): a is 500 m behind and 100 m below, its target up ahead-left
    ob = obs["b"].astype(np.float64)
    np.testing.assert_allclose(ob[10:13], [0, 500, -100], atol=1e-4)  # a lies south: b's right
    np.testing.assert_allclose(ob[3:6], [5000, -4500, -100], atol=1e-3)


def test_zero_padding_and_k0(uavsim, write_scene):
    env = uavsim.FormationEnv(two_uav_scene(write_scene), k_neighbors=3)
    obs, _ = env.reset()
    o = obs["a"]
    assert o.shape == (28,)
    assert np.any(o[10:13] != 0) and np.all(o[13:19] == 0)          # one teammate, two pads
    assert np.any(o[19:22] != 0) and np.all(o[22:28] == 0)
    env0 = uavsim.FormationEnv(two_uav_scene(write_scene), k_neighbors=0)
    assert env0.reset()[0]["a"].shape == (10,)


def test_same_seed_same_actions_same_observations(uavsim):
    def episode(seed, action_seed, steps=60):
        env = uavsim.FormationEnv(FIG7, agents=["wing1", "wing3"], randomize=True,
                                  render_mode=None)
        obs, info = env.reset(seed=seed)
        rng = np.random.default_rng(action_seed)
        trace = [np.stack([obs[a] for a in env.possible_agents])]
        rewards = []
        for _ in range(steps):
            obs, r, *_ = env.step({a: int(rng.integers(27)) for a in env.agents})
            trace.append(np.stack([obs[a] for a in env.possible_agents]))
            rewards.append([r[a] for a in env.possible_agents])
        return np.array(trace), np.array(rewards), info["wing1"]["variant"], env

    t1, r1, v1, e1 = episode(5, 1)
    t2, r2, v2, _ = episode(5, 1)
    assert v1 == v2 and v1 is not None
    np.testing.assert_array_equal(t1, t2)
    np.testing.assert_array_equal(r1, r2)
    t3, _, v3, _ = episode(6, 1)
    assert v3 != v1 and not np.array_equal(t3[0], t1[0])  # another variant: other starts
    t4, _, _, _ = episode(5, 2)
    np.testing.assert_array_equal(t4[0], t1[0])  # same variant ...
    assert not np.array_equal(t4[-1], t1[-1])  # ... other actions
    # the variant is the sweep's: `uavsim run --variant` flies the same starts
    base = uavsim.load_scene(FIG7)
    var = base.variant(v1)
    assert var.infeasibility() == ""
    np.testing.assert_array_equal(e1.scene.to_dict()["uavs"][1]["start_m"],
                                  var.to_dict()["uavs"][1]["start_m"])
    assert var.to_dict()["uavs"][1]["start_m"] != base.to_dict()["uavs"][1]["start_m"]
    # options={"variant": S} picks that one
    env = uavsim.FormationEnv(FIG7, agents=["wing1", "wing3"], render_mode=None)
    obs, info = env.reset(options={"variant": v1})
    np.testing.assert_array_equal(np.stack([obs[a] for a in env.possible_agents]), t1[0])


def test_collision_terminates_with_penalty(uavsim, write_scene):
    # head-on at one altitude, 2 km apart, 200 m/s closing: contact (100 m) after ~9.5 s
    path = two_uav_scene(write_scene, a_yaw=0, b_pos=(2000, 0, 1000), b_yaw=180,
                         target_a=(9000, 0, 1000), name="headon.json")
    env = uavsim.FormationEnv(path, collision_penalty=100.0, separation_weight=1.0)
    env.reset(seed=0)
    straight = uavsim.trend_index((0, 0, 0))
    steps, seen_sep = 0, False
    while env.agents:
        obs, rewards, terms, truncs, infos = env.step({a: straight for a in env.agents})
        steps += 1
        d = infos["a"]["min_separation_m"]
        if not terms["a"]:
            if 100 < d < 200:  # inside twice the contact distance: the separation penalty
                seen_sep = True
                want = -infos["a"]["tracking_error_m"] / 100 - (200 - d) / 100
                assert rewards["a"] == pytest.approx(want, rel=1e-9)
            elif d >= 200:
                assert rewards["a"] == pytest.approx(-infos["a"]["tracking_error_m"] / 100)
    assert seen_sep
    assert all(terms.values()) and not any(truncs.values())
    assert infos["a"]["collision"] and infos["b"]["collision"]
    assert rewards["a"] < -100 and rewards["b"] < -100
    assert 90 <= steps <= 97, steps
    assert env.agents == []
    assert env.sim.metrics()["collisions"] == 1


def test_a_non_agent_collision_ends_the_episode_without_penalty(uavsim, write_scene):
    path = write_scene({
        "name": "three", "dt_s": 0.1, "duration_s": 30,
        "uavs": [
            {"id": "a", "position_m": [0, 5000, 1000], "yaw_deg": 0, "speed_mps": 100,
             "target_m": [9000, 5000, 1000]},
            {"id": "b", "position_m": [0, 0, 1000], "yaw_deg": 0, "speed_mps": 100,
             "target_m": [9000, 0, 1000]},
            {"id": "c", "position_m": [2000, 0, 1000], "yaw_deg": 180, "speed_mps": 100,
             "target_m": [-9000, 0, 1000]},
        ]}, name="three.json")
    # b and c fly the guidance law with no teammate avoidance: they meet head-on
    env = uavsim.FormationEnv(path, agents=["a"], avoidance="none", controller="guidance")
    env.reset()
    while env.agents:
        obs, rewards, terms, truncs, infos = env.step({"a": 0})
    assert terms["a"] and not infos["a"]["collision"] and rewards["a"] > -100


def test_truncation_at_the_scene_duration(uavsim, tmp_path):
    env = uavsim.FormationEnv(FIG7, duration_s=1, agents=["wing2"])
    env.reset()
    assert env.sim.controller_name == "python+apf"
    n = 0
    while env.agents:
        _, _, terms, truncs, _ = env.step({"wing2": 0})
        n += 1
    assert n == 10 and truncs["wing2"] and not terms["wing2"]
    assert env.sim.finished and env.sim.metrics()["completed"]


def test_action_errors(uavsim):
    env = uavsim.FormationEnv(FIG7, agents=["wing1", "wing2"])
    with pytest.raises(RuntimeError, match="reset"):
        env.step({"wing1": 0, "wing2": 0})
    env.reset()
    with pytest.raises(ValueError, match="no action for wing2"):
        env.step({"wing1": 0})
    with pytest.raises(ValueError, match="0..26"):
        env.step({"wing1": 27, "wing2": 0})
    with pytest.raises(ValueError, match="0..26"):
        env.step({"wing1": 1.5, "wing2": 0})
    with pytest.raises(ValueError, match="not a live agent"):
        env.step({"wing1": 0, "wing2": 0, "lead": 0})
    env.step({"wing1": np.int64(3), "wing2": 26})
    assert tuple(env.state()["cmd"][1]) == tuple(uavsim.TRENDS[3])
    assert tuple(env.state()["cmd"][2]) == tuple(uavsim.TRENDS[26])


def test_constructor_errors(uavsim, write_scene):
    with pytest.raises(ValueError, match="model must be 'paper'"):
        uavsim.FormationEnv(FIG7, model="pointmass")
    with pytest.raises(ValueError, match="no UAV 'wing9'"):
        uavsim.FormationEnv(FIG7, agents=["wing9"])
    with pytest.raises(ValueError, match="sweep"):
        uavsim.FormationEnv(two_uav_scene(write_scene), randomize=True)
    with pytest.raises(ValueError, match="no such scene file"):
        uavsim.FormationEnv("nope.json")


def test_render_returns_the_frame(uavsim):
    if not uavsim.HAS_RENDER:
        pytest.skip("built with -DUAVSIM_RENDER=OFF")
    env = uavsim.FormationEnv(FIG7, agents=["wing1"], width=160, height=120)
    env.reset(seed=0)
    first = env.render()
    assert first.shape == (120, 160, 3) and first.dtype == np.uint8
    for _ in range(50):
        env.step({"wing1": 0})
    img = env.render()
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    assert img.std() > 5 and len(np.unique(img.reshape(-1, 3), axis=0)) > 20
    assert not np.array_equal(img, first)  # the clock and the planes moved
    assert uavsim.FormationEnv(FIG7, render_mode=None).render() is None
