"""tools/count: its reading of callgrind_annotate's output, against hand-made profiles whose
per-stage figures are known, its errors, and one real run where valgrind is installed."""
import importlib.machinery
import importlib.util
import os
import shutil
import subprocess

import pytest

from conftest import PYTHON, REPO

COUNT = os.path.join(REPO, "tools", "count")


@pytest.fixture(scope="module")
def count():
    loader = importlib.machinery.SourceFileLoader("uavsim_count", COUNT)
    spec = importlib.util.spec_from_loader("uavsim_count", loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


def fn_line(n, name):
    return f"{n:,} (50.00%)  ???:{name} [/x/uavsim_bench]"


# inclusive counts of a made-up run of 10 decisions, 30 candidate primitives
STEP, PLAN, DECIDE_ONE, DECIDE, TREND, NEIGH, PREP = 1000, 890, 800, 700, 600, 60, 40
SAMPLES, REPULSION = 200, 100


def annotate():
    return "\n".join([
        "Events recorded:  Ir",
        "--------------------------------------------------------------------------------",
        f"{2000:,} (100.0%)  PROGRAM TOTALS",
        "",
        fn_line(STEP, "uavsim::Simulator::step()"),
        fn_line(PLAN, "uavsim::stage_plan(uavsim::Scene const&, uavsim::SimState&)"),
        fn_line(DECIDE_ONE, "uavsim::(anonymous namespace)::decide_one(uavsim::Scene const&, int)"),
        fn_line(DECIDE, "uavsim::ApfPlanner::decide(uavsim::Observation const&)"),
        fn_line(TREND, "uavsim::ApfPlanner::decide_trend(uavsim::Observation const&)"),
        fn_line(SAMPLES + 11, "uavsim::PrimitiveTable::samples(uavsim::KinState const&)"),
        fn_line(NEIGH, "uavsim::ApfPlanner::find_neighbours(uavsim::Observation const&)"),
        fn_line(PREP, "uavsim::(anonymous namespace)::plan_prepare(uavsim::Scene const&)::{lambda(unsigned long)#1}::operator()"),
    ])


def tree():
    return "\n".join([
        f"{TREND:,} (50.00%)  < ???:uavsim::ApfPlanner::decide(uavsim::Observation const&) (10x) [/x]",
        f"{TREND:,} (50.00%)  *  ???:uavsim::ApfPlanner::decide_trend(uavsim::Observation const&) [/x]",
        "",
        f"{SAMPLES:,} (10.00%)  < ???:uavsim::ApfPlanner::decide_trend(uavsim::Observation const&) (30x) [/x]",
        f"{11:,} (1.00%)  < ???:uavsim::ModelStepper::predict(uavsim::KinState const&) (4x) [/x]",
        f"{SAMPLES + 11:,} (11.00%)  *  ???:uavsim::PrimitiveTable::samples(uavsim::KinState const&) [/x]",
        "",
        f"{REPULSION:,} (5.00%)  < ???:uavsim::ApfPlanner::decide_trend(uavsim::Observation const&) (30x) [/x]",
        f"{REPULSION:,} (5.00%)  *  ???:uavsim::ApfPlanner::repulsion(uavsim::Observation const&) [/x]",
    ])


def test_budget_splits_a_uav_tick_by_stage(count):
    b = count.budget(annotate(), tree())
    assert b["program_total"] == 2000
    assert b["decisions"] == 10
    assert b["per_uav_tick"] == pytest.approx(STEP / 10)
    assert b["candidates_per_decision"] == pytest.approx(3.0)
    assert b["per_candidate"] == pytest.approx((SAMPLES + REPULSION) / 30)
    s = b["stages"]
    assert s["attraction pass (decide_trend less its candidates)"] == pytest.approx(
        (TREND - SAMPLES - REPULSION) / 10)
    assert s["find_neighbours"] == pytest.approx(NEIGH / 10)
    assert s["the rest of ApfPlanner::decide"] == pytest.approx((DECIDE - TREND - NEIGH) / 10)
    assert s["observation and commit (decide_one less decide)"] == pytest.approx(
        (DECIDE_ONE - DECIDE) / 10)
    # the neighbour lists and levels, inlined or not, are what stage_plan adds to its decisions
    # and plan_prepare
    assert s["neighbour lists and levels (stage_plan less decisions, plan_prepare)"] == pytest.approx(
        (PLAN - DECIDE_ONE - PREP) / 10)
    assert s["the other stages (step less the above)"] == pytest.approx((STEP - PLAN) / 10)
    # the stages are a partition of the step
    assert sum(s.values()) == pytest.approx(b["per_uav_tick"])
    # one candidate per decision instead of three: two fewer per UAV-tick
    assert b["fixed_per_uav_tick"] == pytest.approx(STEP / 10 - 2 * (SAMPLES + REPULSION) / 30)


def test_only_the_callers_named_count(count):
    # samples' count from predict (11) is not a candidate's
    inc, calls = count.called_from(tree(), r"PrimitiveTable::samples\(", r"ApfPlanner::decide_trend\(")
    assert (inc, calls) == (SAMPLES, 30)
    with pytest.raises(count.CountError, match="never called"):
        count.called_from(tree(), r"ApfPlanner::repulsion\(", r"ModelStepper::predict\(")


def test_a_missing_function_is_named(count):
    text = annotate().replace("find_neighbours", "something_else")
    with pytest.raises(count.CountError, match="find_neighbours"):
        count.budget(text, tree())
    with pytest.raises(count.CountError, match="PROGRAM TOTALS"):
        count.program_total("no totals here")


def test_without_valgrind_it_says_how_to_install_it(tmp_path):
    # a PATH with python but no valgrind
    (tmp_path / "python3").symlink_to(PYTHON)
    r = subprocess.run([PYTHON, COUNT], capture_output=True, text=True,
                       env={"PATH": str(tmp_path)})
    assert r.returncode == 2
    assert "valgrind not found" in r.stderr and "UAVSIM_PROFILE=1" in r.stderr
    assert r.stdout == ""


def test_a_build_without_the_binaries_is_refused(tmp_path):
    if not shutil.which("valgrind"):
        pytest.skip("valgrind not installed (UAVSIM_PROFILE=1 tools/setup-deps)")
    r = subprocess.run([PYTHON, COUNT, str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 2
    assert str(tmp_path) in r.stderr and "uavsim_bench" in r.stderr
    assert r.stdout == ""


def test_a_real_count(tmp_path):
    build = os.environ.get("UAVSIM_BUILD_DIR", os.path.join(REPO, "build"))
    if not shutil.which("valgrind"):
        pytest.skip("valgrind not installed (UAVSIM_PROFILE=1 tools/setup-deps)")
    if not os.access(os.path.join(build, "uavsim_bench"), os.X_OK):
        pytest.skip(f"no uavsim_bench in {build}")
    out = tmp_path / "count.json"
    r = subprocess.run([PYTHON, COUNT, build, "--json", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    import json
    b = json.loads(out.read_text())[build]
    # 1000 UAVs over the benchmark's 102 ticks (two windows of 50, each after an untimed tick 0)
    assert b["decisions"] == 1000 * 102
    assert sum(b["stages"].values()) == pytest.approx(b["per_uav_tick"])
    assert 1 <= b["candidates_per_decision"] <= 27
    assert 0 < b["fixed_per_uav_tick"] <= b["per_uav_tick"]
    assert b["fig7_step"] > 0
    assert 0 < b["mispredicted"] < b["program_total"]
    assert "per UAV-tick at 1000 UAVs" in r.stdout and "mispredicted branches" in r.stdout
