"""tools/plot.py analysis functions, against analytic answers.

Invariants of the randomized nearest-teammate test (each failure prints its seed):
  - nearest_teammate equals the brute-force minimum over all other UAVs, tick by tick, for any
    strip width (so both the strip pass and the whole-tick fallback are exercised);
  - coincident UAVs are at distance 0 from each other, never from themselves.
"""
import math

import numpy as np
import pytest


# ---- time windows


def test_window_slice_is_inclusive_at_both_ends(plot):
    t = np.arange(0, 10.5, 0.5)
    assert plot.window_slice(t, 2.0, 4.0) == (4, 9)  # 2.0 .. 4.0 inclusive: 5 ticks
    assert plot.window_slice(t, 2.1, 2.4) == (5, 5)  # between two ticks: empty


def test_check_window_defaults_and_valid_windows(plot):
    t = np.arange(0, 10.5, 0.5)
    assert plot.check_window(None, None, t, "R") == (0.0, 10.0)
    assert plot.check_window(2.0, None, t, "R") == (2.0, 10.0)
    assert plot.check_window(None, 3.0, t, "R") == (0.0, 3.0)
    assert plot.check_window(-5.0, 50.0, t, "R") == (-5.0, 50.0)  # overlaps the run: fine


@pytest.mark.parametrize("t_from,t_to,match", [
    (4.0, 3.0, r"^--from: 4 s must be less than --to 3 s; the run R covers \[0, 10\] s$"),
    (4.0, 4.0, r"^--from: 4 s must be less than --to"),
    (10.0, None, r"^--from: 10 s is not before the run's end; the run R covers \[0, 10\] s$"),
    (11.0, 12.0, r"^--from: 11 s is after the run's end; the run R covers \[0, 10\] s$"),
    (None, 0.0, r"^--to: 0 s is not after the run's start; the run R covers \[0, 10\] s$"),
    (-3.0, -1.0, r"^--to: -1 s is not after the run's start"),
    (2.1, 2.4, r"^--from: the window \[2.1, 2.4\] s holds no recorded tick; the run R covers"),
])
def test_check_window_errors_name_the_flag_and_the_range(plot, t_from, t_to, match):
    t = np.arange(0, 10.5, 0.5)
    with pytest.raises(plot.InputError, match=match):
        plot.check_window(t_from, t_to, t, "R")


@pytest.mark.parametrize("text", ["nan", "inf", "-inf", "abc", "", "1e999"])
def test_parse_time_rejects_non_finite(plot, text):
    with pytest.raises(plot.InputError, match=r"^--to: .* is not a finite number of seconds$"):
        plot.parse_time("--to", text)


def test_trajectory_window_keeps_the_ticks_inside(plot, mkrun):
    tr = plot.Run(mkrun()).traj.window(2.0, 4.0)
    assert np.array_equal(tr.t_s, [2.0, 2.5, 3.0, 3.5, 4.0])
    assert tr.cols["x_m"].shape == (5, 3) and tr.phase.shape == (5, 3)
    assert tr.cols["x_m"][0, 0] == pytest.approx(320.0)  # the leader at 160 m/s


# ---- assembly window and zoom


def test_assembly_time_prefers_metrics_then_the_event(plot):
    ev = [{"t_s": 1.0, "type": "phase"}, {"t_s": 12.5, "type": "assembled"}]
    assert plot.assembly_time({"assembly_time_s": 10.0}, ev) == (10.0, "metrics.json")
    assert plot.assembly_time({"assembly_time_s": None}, ev) == (12.5, "events.jsonl")
    assert plot.assembly_time({}, ev[:1]) == (None, None)


def test_zoom_window(plot):
    assert plot.zoom_window(0.0, 200.0, 28.6) == pytest.approx((0.0, 28.6 + 0.25 * 28.6))
    assert plot.zoom_window(0.0, 200.0, 12.0) == (0.0, 17.0)  # margin at least 5 s
    assert plot.zoom_window(0.0, 200.0, None) == (0.0, 60.0)  # never assembled: the first 60 s
    assert plot.zoom_window(0.0, 30.0, None) == (0.0, 30.0)  # clipped to the run
    assert plot.zoom_window(10.0, 200.0, 30.0) == (10.0, 35.0)


def test_choose_zoom_frames_the_positions_until_assembly(plot, mkrun):
    run = plot.Run(mkrun(t_asm=8.0))
    (z0, z1), box, why = plot.choose_zoom(run, run.traj, False)
    assert (z0, z1) == (0.0, 13.0) and why == ""
    zt = run.traj.window(z0, z1)
    x, y = zt.cols["x_m"], zt.cols["y_m"]
    assert box[0] < x.min() and box[1] > x.max() and box[2] < y.min() and box[3] > y.max()
    # ... and only them: the leader is at 20 * 160 = 3200 m at the run's end, far outside
    assert box[1] < 13.0 * 160.0 + 200.0


def test_choose_zoom_declines_when_there_is_nothing_to_zoom_on(plot, mkrun):
    run = plot.Run(mkrun("at_start", t_asm=0.0, metrics={"assembly_time_s": 0.0}))
    assert plot.choose_zoom(run, run.traj, False)[2] == "no assembly zoom: assembled at the start"
    run = plot.Run(mkrun("late"))
    late = run.traj.window(15.0, 20.0)
    assert "outside --from/--to" in plot.choose_zoom(run, late, True)[2]


def test_bbox_pads_and_ignores_nan(plot):
    b = plot.bbox([0, 1000, np.nan], [0, 500, 7], pad_frac=0.1, min_pad=50)
    assert b == (-100.0, 1100.0, -100.0, 600.0)  # pad: 10 % of the larger side (1000 m)
    assert plot.bbox([5], [5], min_pad=50) == (-45.0, 55.0, -45.0, 55.0)


@pytest.mark.parametrize("box,aspect", [((0, 100, 0, 10), 2.0), ((0, 10, 0, 100), 2.0),
                                        ((-5, 5, 3, 4), 0.5)])
def test_fit_aspect_grows_about_the_centre(plot, box, aspect):
    x0, x1, y0, y1 = plot.fit_aspect(box, aspect)
    assert (x1 - x0) / (y1 - y0) == pytest.approx(aspect)
    assert x0 <= box[0] and x1 >= box[1] and y0 <= box[2] and y1 >= box[3]
    assert (x0 + x1) / 2 == pytest.approx((box[0] + box[1]) / 2)
    assert (y0 + y1) / 2 == pytest.approx((box[2] + box[3]) / 2)
    # one side is kept exactly: it grows only as much as needed
    assert (x1 - x0) == pytest.approx(box[1] - box[0]) or (y1 - y0) == pytest.approx(box[3] - box[2])


# ---- the lead plane's frame


def test_leader_frame_heading_north(plot):
    # the README's pin: a slot 200 m to the right of a leader heading north lies 200 m east of it
    lead = np.array([[1000.0, 2000.0, 500.0]])
    pos = np.array([[[1200.0, 2000.0, 500.0], [1000.0, 2100.0, 530.0], [900.0, 1950.0, 500.0]]])
    fwd, right, up = plot.leader_frame(pos, lead, np.array([math.pi / 2]))
    assert np.allclose(fwd, [[0, 100, -50]]) and np.allclose(right, [[200, 0, -100]])
    assert np.allclose(up, [[0, 30, 0]])


def test_leader_frame_heading_east_puts_south_on_the_right(plot):
    fwd, right, _ = plot.leader_frame(np.array([[[-250.0, -200.0, 0.0]]]), np.zeros((1, 3)),
                                      np.array([0.0]))
    assert fwd[0, 0] == pytest.approx(-250.0) and right[0, 0] == pytest.approx(200.0)


def test_leader_frame_is_a_rotation_per_tick(plot):
    rng = np.random.default_rng(5)
    pos = rng.normal(size=(20, 4, 3)) * 1000
    lead = rng.normal(size=(20, 3)) * 1000
    yaw = rng.uniform(-4, 4, size=20)
    fwd, right, up = plot.leader_frame(pos, lead, yaw)
    d = pos - lead[:, None]
    assert np.allclose(fwd ** 2 + right ** 2, d[..., 0] ** 2 + d[..., 1] ** 2)
    assert np.allclose(up, d[..., 2])
    # the inverse rotation gives the world offsets back
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    assert np.allclose(fwd * c + right * s, d[..., 0])
    assert np.allclose(fwd * s - right * c, d[..., 1])


# ---- nearest teammate


def brute_nearest(pos):
    n = pos.shape[1]
    d = np.linalg.norm(pos[:, :, None] - pos[:, None], axis=3)
    d[:, np.arange(n), np.arange(n)] = np.inf
    return d.min(axis=2)


@pytest.mark.parametrize("seed", range(12))
def test_nearest_teammate_matches_brute_force(plot, seed):
    rng = np.random.default_rng(seed)
    T, n = int(rng.integers(1, 7)), int(rng.integers(2, 60))
    pos = rng.normal(size=(T, n, 3)) * rng.uniform(1, 3000, size=3)
    if seed % 3 == 0:
        pos = np.round(pos / 500) * 500  # ties along the sweep axis, and coincident UAVs
    want = brute_nearest(pos)
    for strip in (None, 1e-6, 10.0, 300.0, 1e9, np.inf):
        got = plot.nearest_teammate(pos, strip)
        assert np.allclose(got, want), f"seed {seed}, strip_m {strip}"


def test_nearest_teammate_small_cases(plot):
    pos = np.array([[[0, 0, 0], [3, 4, 0], [100, 0, 0]],
                    [[0, 0, 0], [0, 0, 0], [0, 0, 7]]], dtype=float)
    assert np.allclose(plot.nearest_teammate(pos), [[5, 5, 97.082439], [0, 0, 7]])
    assert np.isinf(plot.nearest_teammate(np.zeros((3, 1, 3)))).all()


def test_nearest_teammate_on_a_large_grid(plot):
    # 30 x 30 UAVs 600 m apart in a plane, the grid drifting: every nearest distance is 600 m
    g = np.stack(np.meshgrid(np.arange(30) * 600.0, np.arange(30) * 600.0), axis=2).reshape(-1, 2)
    pos = np.zeros((5, 900, 3))
    for k in range(5):
        pos[k, :, :2] = g + k * 37.0
        pos[k, :, 2] = 1000.0
    assert np.allclose(plot.nearest_teammate(pos), 600.0)


# ---- thinning


def test_block_min_keeps_every_block_minimum(plot):
    t = np.arange(1000) * 0.1
    v = np.full(1000, 500.0)
    v[437] = 120.0  # one close approach
    v[998] = 110.0  # and one in the last, partial block
    tt, vv = plot.block_min(t, v, 7)
    assert len(tt) == -(-1000 // 7)
    assert 120.0 in vv and tt[list(vv).index(120.0)] == pytest.approx(43.7)
    assert vv.min() == 110.0 and tt[-1] == pytest.approx(99.8)


def test_block_extreme_keeps_the_largest_magnitude_with_its_sign(plot):
    v = np.zeros((10, 2))
    v[3, 0] = -31.4
    v[7, 1] = 0.5
    b = plot.block_extreme(v, 4)
    assert b.shape == (3, 2)
    assert b[0, 0] == -31.4 and b[1, 1] == 0.5 and b[2, 0] == 0.0


def test_thin_index_ends_on_the_last_sample(plot):
    assert list(plot.thin_index(10, 4)) == [0, 4, 8, 9]
    assert list(plot.thin_index(9, 4)) == [0, 4, 8]
    assert plot.stride_for(40000, budget=20000) == 2 and plot.stride_for(5, 3, budget=20000) == 1
