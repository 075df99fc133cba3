"""`uavsim check --junit` read back with Debian's python3-junitparser, the way a CI dashboard
(Jenkins, GitLab) reads Ant's JUnit schema: wall time per scene and per suite, timestamp,
hostname, error and skip counts, a scene that fails to load as an `error` (exit 2, the others
still run), `failure type`, the measured metrics as properties, the replay command in
system-out."""
import datetime
import json
import subprocess

import pytest

from conftest import scene_path

junitparser = pytest.importorskip("junitparser")

FIG4 = scene_path("paper_fig4_swap.json")


def strip_comments(text):
    return "\n".join(ln for ln in text.splitlines() if not ln.lstrip().startswith("//"))


@pytest.fixture
def scenes(tmp_path):
    """(passing, failing, broken): fig4 as shipped, fig4 wanting the impossible, a bad file"""
    with open(FIG4) as f:
        data = json.loads(strip_comments(f.read()))
    data["name"] = "fig4_wants_too_much"
    data["expect"]["min_separation_m"] = 1000
    failing = tmp_path / "failing.json"
    failing.write_text(json.dumps(data))
    broken = tmp_path / "broken.json"
    broken.write_text('{"uavs": [}')
    return FIG4, str(failing), str(broken)


def test_junit_report_reads_back_with_junitparser(uavsim_bin, scenes, tmp_path):
    report = tmp_path / "report.xml"
    res = subprocess.run([uavsim_bin, "check", *scenes, "--junit", str(report), "-q"],
                         capture_output=True, text=True)
    # a scene that does not load is an error: the others ran, the report is written, exit 2
    assert res.returncode == 2, res.stdout + res.stderr
    xml = junitparser.JUnitXml.fromfile(str(report))
    suites = list(xml) if isinstance(xml, junitparser.JUnitXml) else [xml]
    assert len(suites) == 1
    suite = suites[0]
    assert suite.tests == 3
    assert suite.failures == 1
    assert suite.errors == 1
    assert suite.skipped == 0
    assert suite.time > 0
    assert suite.hostname
    datetime.datetime.strptime(suite.timestamp, "%Y-%m-%dT%H:%M:%S")

    cases = {c.name: c for c in suite}
    assert set(cases) == {"paper_fig4_swap", "fig4_wants_too_much", "broken"}
    passing, failing, broken = (cases["paper_fig4_swap"], cases["fig4_wants_too_much"],
                                cases["broken"])
    # wall time per scene: the two that ran took time, and the suite's is their sum
    assert passing.time > 0 and failing.time > 0
    assert suite.time == pytest.approx(sum(c.time for c in suite), abs=0.01)

    assert passing.is_passed
    kinds = [type(r).__name__ for r in failing.result]
    assert kinds == ["Failure"], kinds
    assert failing.result[0].type == "expectation"
    assert "min_separation_m" in failing.result[0].message
    assert [type(r).__name__ for r in broken.result] == ["Error"]
    assert broken.result[0].type == "scene"
    assert "broken.json" in broken.result[0].message

    # what each scene that ran measured, as properties a dashboard can chart
    for case in (passing, failing):
        props = {p.name: p.value for group in case.iterchildren(junitparser.Properties)
                 for p in group}
        assert "min_separation_m" in props, sorted(props)
        float(props["min_separation_m"])
        assert "collisions" in props
    # the replay command in system-out
    assert "uavsim check" in passing.system_out and FIG4 in passing.system_out
