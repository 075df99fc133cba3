"""uavsim.check() against `uavsim check`: the same rows for a passing, a failing and a broken
scene, the same JUnit report, and a Python controller checked like a built-in."""
import json
import os
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conftest import scene_path

FIG4 = scene_path("paper_fig4_swap.json")


@pytest.fixture
def three_scenes(tmp_path):
    """(passing, failing, broken) scene files: fig4 as shipped, fig4 wanting the impossible,
    and a file that does not parse"""
    with open(FIG4) as f:
        text = f.read()
    # the shipped file has comments: strip them the simple way (whole-line // comments)
    data = json.loads("\n".join(ln for ln in text.splitlines() if not ln.lstrip().startswith("//")))
    data["name"] = "fig4_wants_too_much"
    data["expect"]["min_separation_m"] = 1000
    data["expect"]["max_assembly_time_s"] = 5
    failing = tmp_path / "failing.json"
    failing.write_text(json.dumps(data))
    broken = tmp_path / "broken.json"
    broken.write_text('{"uavs": [}')
    return FIG4, str(failing), str(broken)


def parse_cli_rows(stdout):
    """{scene: (status, [(figure, measured, expected with op)])} from `uavsim check` output"""
    rows = {}
    for ln in stdout.splitlines():
        parts = ln.split(None, 2)
        if len(parts) < 2 or parts[1] not in ("PASS", "FAIL", "ERROR"):
            continue
        figures = []
        if parts[1] != "ERROR":
            for item in parts[2].split(", "):
                fig, measured, op, expected = item.split(" ")
                figures.append((fig, measured, f"{op} {expected}"))
        rows[parts[0]] = (parts[1], figures)
    return rows


def with_op(expected):
    return expected if expected[:1] in "<>=" else "== " + expected


def junit_cases(path):
    root = ET.parse(path).getroot()
    suite = root.find("testsuite")
    cases = {}
    for c in suite.findall("testcase"):
        props = {p.get("name"): p.get("value") for p in c.iter("property")}
        kinds = {child.tag: child.get("message") for child in c
                 if child.tag in ("failure", "error", "skipped")}
        cases[c.get("name")] = (c.get("file"), props, kinds)
    counts = {k: suite.get(k) for k in ("tests", "failures", "errors", "skipped")}
    return counts, cases


def test_check_rows_and_junit_match_the_cli(uavsim, uavsim_bin, three_scenes, tmp_path):
    files = list(three_scenes)
    cli_junit = tmp_path / "cli.xml"
    res = subprocess.run([uavsim_bin, "check", *files, "--junit", str(cli_junit), "-q"],
                         capture_output=True, text=True)
    assert res.returncode == 2, res.stdout + res.stderr  # a scene did not load: an error
    cli = parse_cli_rows(res.stdout)

    py_junit = tmp_path / "py.xml"
    rows = uavsim.check(files, junit=py_junit)
    assert [r["file"] for r in rows] == files
    ok, bad, broken = rows
    assert ok["pass"] and ok["loaded"] and ok["ran"] and ok["error"] is None
    assert not bad["pass"] and bad["loaded"] and bad["ran"]
    assert not broken["loaded"] and not broken["pass"] and broken["scene"] == "broken"
    assert "broken.json" in broken["error"] and broken["trajectory_hash"] is None
    assert sorted(r["figure"] for r in bad["rows"] if not r["pass"]) == \
        ["assembly_time_s", "min_separation_m"]

    for r in rows:
        status, figures = cli[r["scene"]]
        if not r["loaded"]:
            assert status == "ERROR"
            assert r["error"] in res.stdout
            continue
        assert status == ("PASS" if r["pass"] else "FAIL")
        assert [(x["figure"], x["measured"], with_op(x["expected"])) for x in r["rows"]] == figures
        assert r["trajectory_hash"].startswith("state64:")

    # the same report, but for the times and the host
    assert py_junit.exists()
    assert junit_cases(py_junit) == junit_cases(cli_junit)
    counts, _ = junit_cases(py_junit)
    assert counts == {"tests": "3", "failures": "1", "errors": "1", "skipped": "0"}


def test_check_hash_is_the_runs(uavsim, uavsim_bin, tmp_path):
    out = tmp_path / "run"
    res = subprocess.run([uavsim_bin, "run", FIG4, "--out", str(out), "-q"], capture_output=True,
                         text=True, check=True)
    cli_hash = [ln.split()[1] for ln in res.stdout.splitlines() if ln.startswith("hash")][0]
    (row,) = uavsim.check(FIG4)
    assert row["trajectory_hash"] == cli_hash
    assert row["metrics"]["trajectory_hash"] == cli_hash
    assert row["replay"] == "uavsim check " + FIG4


def test_check_with_a_python_controller(uavsim):
    straight = lambda obs: np.zeros((len(obs["ids"]), 3), np.int8)  # noqa: E731
    (row,) = uavsim.check([FIG4], controller=straight)
    assert row["loaded"] and row["ran"] and not row["pass"]  # flying straight never swaps sides
    failed = {r["figure"] for r in row["rows"] if not r["pass"]}
    assert "assembly_time_s" in failed
    sim_hash = uavsim.Simulator(uavsim.load_scene(FIG4), controller=straight).run()[
        "trajectory_hash"]
    assert row["trajectory_hash"] == sim_hash
    # agents=: the callable flies wing2 only; the scene's apf the rest
    (mixed,) = uavsim.check([FIG4], controller=straight, agents=["wing2"])
    ref = uavsim.Simulator(uavsim.load_scene(FIG4), controller=straight, agents=["wing2"]).run()
    assert mixed["trajectory_hash"] == ref["trajectory_hash"] != row["trajectory_hash"]


def test_check_overrides_jobs_and_errors(uavsim, three_scenes, tmp_path):
    ok = three_scenes[0]
    (guided,) = uavsim.check(ok, controller="guidance")  # a built-in by name, like --controller
    (short,) = uavsim.check(ok, duration_s=5)
    assert short["metrics"]["ticks"] == 50
    assert guided["trajectory_hash"] != short["trajectory_hash"]
    one = uavsim.check(list(three_scenes))
    two = uavsim.check(list(three_scenes), jobs=2)
    strip = [{k: v for k, v in r.items() if k != "wall_s"} for r in one]
    assert strip == [{k: v for k, v in r.items() if k != "wall_s"} for r in two]
    with pytest.raises(ValueError, match="jobs"):
        uavsim.check(ok, controller=lambda o: None, jobs=2)
    with pytest.raises(ValueError, match="does not exist"):
        uavsim.check(ok, junit=tmp_path / "no" / "such" / "dir.xml")

    class Stop(Exception):
        pass

    def boom(obs):
        raise Stop()

    with pytest.raises(Stop):
        uavsim.check(ok, controller=boom, junit=tmp_path / "never.xml")
    assert not (tmp_path / "never.xml").exists()
    bad = lambda obs: np.full((len(obs["ids"]), 3), 2, np.int8)  # noqa: E731
    with pytest.raises(ValueError, match=r"UAV 'lead' \(uavs\[0\]\) at tick 0"):
        uavsim.check(ok, controller=bad)


def test_check_a_directory_like_the_cli(uavsim, tmp_path, three_scenes):
    d = tmp_path / "dir"
    d.mkdir()
    for f in three_scenes:
        with open(f) as src:
            (d / os.path.basename(f)).write_text(src.read())
    rows = uavsim.check(d)
    assert [os.path.basename(r["file"]) for r in rows] == \
        sorted(os.path.basename(f) for f in three_scenes)
