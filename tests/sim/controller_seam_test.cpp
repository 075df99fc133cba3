// The controller seam (planner/controller.h) seen from the tick loop: whatever a controller
// returns is what the model flies and what trajectory.csv records; juniors see their seniors'
// committed paths; an invalid command stops the run naming the UAV and the tick, with nothing
// written.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "planner/apf_planner.h"
#include "planner/guidance.h"
#include "sim/runner.h"
#include "sim/sim.h"
#include "sim/world.h"
#include "test_util.h"

namespace uavsim {
namespace {

// decides from a fixed script: UAV i at tick k flies script(i, k)
class Scripted : public Controller {
 public:
  std::function<Trend(int, std::int64_t)> script;
  std::function<void(const Observation&)> seen;  // called with every observation
  std::function<bool(int, std::int64_t)> no_way_out;  // Decision::no_way_out, if set
  std::int64_t tick = 0;
  double ahead_s = FrameAhead::kHorizonS;  // what frame_ahead_s() declares
  const char* name() const override { return "scripted"; }
  double frame_ahead_s() const override { return ahead_s; }
  void reset(const ControllerSetup&) override { tick = -1; }
  double interaction_radius_m(const KinState&, const Airframe&) const override { return 5000; }
  void begin_tick(const TickView& v) override { tick = v.tick; }
  Decision decide(const Observation& obs) override {
    if (seen) seen(obs);
    Decision d;
    d.command.f = script(obs.uav, tick);
    d.no_way_out = no_way_out && no_way_out(obs.uav, tick);
    return d;
  }
};

Scene fig7(double duration_s) {
  Scene s = load_scene(std::filesystem::path(test::source_dir()) / "scenes" / "paper_fig7.json");
  apply_overrides(s, SceneOverrides{.duration_s = duration_s});
  return s;
}

Trend wobble(int i, std::int64_t k) {
  // every trend, cycling differently per UAV
  return all_trends()[static_cast<std::size_t>((k * 7 + i * 5) % 27)];
}

// A wingman decided after its leader tracks the slot of the leader's next state as the model
// will fly it, on the leader's own airframe. After UAV 0 (the first leader) is lost, its
// successor flies another airframe: each such target is eq. (7) on the state the successor
// then reaches, bit for bit.
TEST(ControllerSeam, WingmenTrackTheSlotOfTheNextStateOfALeaderOfAnotherAirframe) {
  Scene s = fig7(6.0);
  for (std::size_t i = 1; i < s.size(); ++i) {
    s.uavs[i].airframe.accel_up_mps2 *= 1.5;
    s.uavs[i].airframe.yaw_rate_max_rps *= 0.8;
  }
  MissionEvent lose;
  lose.at_time_s = 1.0;
  lose.action = MissionEvent::Action::kLose;
  lose.uav = 0;
  s.mission.events.insert(s.mission.events.begin(), lose);  // events fire in order
  struct Seen {
    int leader;
    FormationFrame frame;
    Eigen::Vector3d slot, target;
  };
  std::vector<Seen> seen;
  const Simulator* simp = nullptr;
  auto c = std::make_shared<Scripted>();
  c->script = [](int, std::int64_t k) { return Trend{1, 0, static_cast<std::int8_t>(k % 2)}; };
  c->seen = [&](const Observation& obs) {
    const MissionState& ms = simp->state().mission;
    if (obs.target.kind != Target::Kind::kSlot || obs.target_time_s == obs.t_s) return;
    seen.push_back({ms.leader, ms.frame,
                    ms.slots_body_m[static_cast<std::size_t>(ms.slot_of[static_cast<std::size_t>(obs.uav)])],
                    obs.target.pos_m});
  };
  Simulator sim(std::make_shared<const Scene>(s), SimOptions{c, {}});
  simp = &sim;
  int checked = 0;
  while (true) {
    seen.clear();
    if (!sim.step()) break;
    for (const Seen& x : seen) {
      if (x.leader == 0) continue;
      const KinState& lead = sim.state().uav[static_cast<std::size_t>(x.leader)];
      const Target want = slot_target(x.frame, lead.pos_m, lead.speed_mps, x.slot, s.dt_s);
      ASSERT_EQ(x.target, want.pos_m) << "leader " << x.leader;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);  // the successor led for most of the run
}

// A decision's teammates are every other UAV whose centre lies within the controller's
// interaction radius (plus 1 cm) of its own, in index order, on every tick: the simulator keeps
// candidate lists and filters them (sim/stages.cpp, list_near), which must never miss a UAV
// coming into range between its rebuilds. Here the radius also jumps up and down with the tick
// and the speed, UAVs are lost mid-run (one leaves the world: nobody sees it after) and one is
// teleported (override_state).
TEST(ControllerSeam, TeammatesAreExactlyTheUavsWithinTheInteractionRadius) {
  Scene s = load_scene(test::source_dir() + "/scenes/swarm_100.json");
  apply_overrides(s, SceneOverrides{.duration_s = 40.0});
  for (int u : {3, 40}) {
    MissionEvent lose;
    lose.at_time_s = 10.0 + u / 4.0;
    lose.action = MissionEvent::Action::kLose;
    lose.uav = u;
    lose.remove = u == 40;  // one leaves the world, one flies on
    s.mission.events.push_back(lose);
  }
  class Ranged : public Scripted {
   public:
    double interaction_radius_m(const KinState& k, const Airframe&) const override {
      return 500.0 + 12.0 * k.speed_mps + 300.0 * static_cast<double>((tick / 9) % 3);
    }
  };
  auto c = std::make_shared<Ranged>();
  c->script = wobble;
  const Simulator* simp = nullptr;
  long checked = 0, changes = 0, removed_seen = 0;
  std::vector<std::vector<int>> last(s.size());
  c->seen = [&](const Observation& obs) {
    const SimState& st = simp->state();
    const auto ui = static_cast<std::size_t>(obs.uav);
    const double r = c->interaction_radius_m(*obs.state, *obs.airframe) + 0.01;
    std::vector<int> want;
    for (std::size_t j = 0; j < st.uav.size(); ++j) {
      if (j == ui) continue;
      if (st.mission.removed[j]) {
        ++removed_seen;
        continue;
      }
      if ((st.uav[j].pos_m - obs.state->pos_m).squaredNorm() <= r * r) want.push_back(static_cast<int>(j));
    }
    std::vector<int> got;
    for (const Teammate& t : obs.teammates) got.push_back(t.index);
    ASSERT_EQ(got, want) << "UAV " << obs.uav << " tick " << c->tick;
    changes += got != last[ui];
    last[ui] = got;
    ++checked;
  };
  Simulator sim(std::make_shared<const Scene>(s), SimOptions{c, {}});
  simp = &sim;
  while (sim.step()) {
    if (sim.state().tick == 200) {  // far across the swarm
      KinState k = sim.state().uav[5];
      k.pos_m = sim.state().uav[80].pos_m + Eigen::Vector3d(150, 0, 0);
      sim.override_state(5, k);
    }
  }
  EXPECT_GT(checked, 30000);
  EXPECT_GT(changes, 3000);  // lists changed often: UAVs came into and out of range
  EXPECT_GT(removed_seen, 0);
}

// The pairs the separation check measures each tick are exactly the grid's (every pair whose
// swept bounds come within separation_watch_m per axis, BulletWorld::pairs_within), less those
// with a UAV that left the world: the detect stage keeps candidate lists too. With UAVs
// manoeuvring hard, one leaving the world, and one teleported (override_state) mid-run.
TEST(ControllerSeam, WatchedPairsAreExactlyThoseWithinTheWatchDistance) {
  Scene s = load_scene(test::source_dir() + "/scenes/swarm_100.json");
  apply_overrides(s, SceneOverrides{.duration_s = 40.0});
  s.separation_watch_m = 300.0;
  MissionEvent lose;
  lose.at_time_s = 12.0;
  lose.action = MissionEvent::Action::kLose;
  lose.uav = 17;
  lose.remove = true;
  s.mission.events.push_back(lose);
  auto c = std::make_shared<Scripted>();
  c->script = wobble;
  Simulator sim(std::make_shared<const Scene>(s), SimOptions{c, {}});
  long checked = 0, changes = 0;
  std::vector<std::pair<int, int>> last;
  while (sim.step()) {
    std::vector<std::pair<int, int>> want;
    sim.world().pairs_within(s.separation_watch_m, want);
    const auto& removed = sim.state().mission.removed;
    std::erase_if(want, [&](const std::pair<int, int>& p) {
      return removed[static_cast<std::size_t>(p.first)] || removed[static_cast<std::size_t>(p.second)];
    });
    ASSERT_EQ(sim.watched_pairs(), want) << "tick " << sim.state().tick;
    changes += sim.watched_pairs() != last;
    last = sim.watched_pairs();
    checked += static_cast<long>(want.size());
    if (sim.state().tick == 200) {  // far across the swarm, for the next tick
      KinState k = sim.state().uav[5];
      k.pos_m = sim.state().uav[80].pos_m + Eigen::Vector3d(150, 0, 0);
      sim.override_state(5, k);
    }
  }
  EXPECT_GT(checked, 10000);
  EXPECT_GT(changes, 200);
}

TEST(ControllerSeam, CommandsAreFlownAndRecordedExactly) {
  const Scene s = fig7(3.0);
  auto c = std::make_shared<Scripted>();
  c->script = wobble;
  const test::TempDir dir;
  RunOptions o;
  o.controller = c;
  const RunDirResult r = run_to_dir(s, dir / "run", o);
  ASSERT_TRUE(r.metrics.completed);
  // the CSV's f columns are the script, row by row
  std::ifstream in(dir / "run" / "trajectory.csv");
  std::string line;
  std::getline(in, line);
  std::size_t row = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    ASSERT_EQ(f.size(), 17u);
    const int i = static_cast<int>(row % s.size());
    const std::int64_t k = static_cast<std::int64_t>(row / s.size());
    const Trend want = wobble(i, k);
    EXPECT_EQ(std::stoi(f[10]), want.f_l) << "row " << row;
    EXPECT_EQ(std::stoi(f[11]), want.f_pitch) << "row " << row;
    EXPECT_EQ(std::stoi(f[12]), want.f_yaw) << "row " << row;
    ++row;
  }
  EXPECT_EQ(row, s.size() * 31);
  // and the state advanced by exactly those commands (eq. 6 from the start)
  Simulator sim(std::make_shared<const Scene>(s), SimOptions{c, {}});
  KinState k = s.uavs[2].initial;
  for (std::int64_t t = 0; t < 30; ++t) {
    sim.step();
    k = step(s.uavs[2].airframe, k, wobble(2, t), s.dt_s);
    ASSERT_EQ(sim.state().uav[2].pos_m, k.pos_m) << "tick " << t;
  }
}

TEST(ControllerSeam, JuniorsSeeTheirSeniorsCommittedPathsAndSeniorsDoNot) {
  const Scene s = fig7(0.2);
  auto c = std::make_shared<Scripted>();
  c->script = [](int, std::int64_t) { return Trend{0, 0, 1}; };
  int checked = 0;
  c->seen = [&](const Observation& obs) {
    for (const Teammate& t : obs.teammates) {
      // priority order is scene order here: a lower index decided earlier this tick
      EXPECT_EQ(t.committed, t.index < obs.uav);
      EXPECT_EQ(t.avoid, t.index < obs.uav) << "the paper's rule: avoid only seniors";
      if (t.committed) {
        ASSERT_TRUE(t.path);
        EXPECT_EQ(t.path.n, obs.grid.samples);  // every sample of the grid, no more
        // a committed path is the model's prediction of what it chose, from where it is
        EXPECT_EQ(t.path.pos_m[0], t.state->pos_m);
        ++checked;
      }
    }
  };
  Simulator sim(std::make_shared<const Scene>(s), SimOptions{c, {}});
  sim.run();
  EXPECT_GT(checked, 10);
}

// A controller's own path, on the longest grid a controller may ask for, reaches its juniors
// sample for sample: the simulator stores each UAV's n + 1 samples back to back, whatever n
TEST(ControllerSeam, JuniorsSeeTheExactPathsTheirSeniorsReturnedOnTheLongestGrid) {
  class OwnPath : public Scripted {
   public:
    PredictionGrid grid() const override {
      PredictionGrid g;
      g.samples = PredictionGrid::kMaxSamples;
      g.sample_dt_s = 0.25;
      return g;
    }
    static Eigen::Vector3d sample(const Eigen::Vector3d& from, int uav, int k) {
      return from + Eigen::Vector3d(k, (2.0 + uav) * k, 0.5 * k);  // each UAV its own
    }
    Decision decide(const Observation& obs) override {
      Decision d = Scripted::decide(obs);
      d.has_path = true;
      d.path.n = obs.grid.samples;
      for (int k = 0; k <= d.path.n; ++k)
        d.path.pos_m[static_cast<std::size_t>(k)] = sample(obs.state->pos_m, obs.uav, k);
      return d;
    }
  };
  const Scene s = fig7(0.5);
  auto c = std::make_shared<OwnPath>();
  c->script = [](int, std::int64_t) { return Trend{0, 0, 0}; };
  int checked = 0;
  c->seen = [&](const Observation& obs) {
    EXPECT_EQ(obs.grid.samples, PredictionGrid::kMaxSamples);
    for (const Teammate& t : obs.teammates) {
      if (!t.committed) continue;
      ASSERT_TRUE(t.path);
      ASSERT_EQ(t.path.n, PredictionGrid::kMaxSamples);
      for (int k = 0; k <= t.path.n; ++k)
        ASSERT_EQ(t.path.pos_m[k], OwnPath::sample(t.state->pos_m, t.index, k))
            << "u" << obs.uav << " sees u" << t.index << "'s sample " << k;
      ++checked;
    }
  };
  Simulator sim(std::make_shared<const Scene>(s), SimOptions{c, {}});
  sim.run();
  EXPECT_GT(checked, 10);
}

// Priority escalation: wing3 (index 3) says it has no way out at tick 5 alone. From the next
// tick, for one prediction horizon (the grid's 3 s: ticks 6 to 36), its seniors avoid it too,
// seen through its last command held; before and after, the paper's rule (seniors ignore it).
// Nothing else changes: the other juniors stay ignored, wing4 sees wing3 as a senior throughout.
TEST(ControllerSeam, AJuniorWithNoWayOutIsAvoidedByItsSeniorsForAHorizon) {
  const Scene s = fig7(5.0);
  auto c = std::make_shared<Scripted>();
  c->script = [](int, std::int64_t) { return Trend{0, 0, 1}; };
  c->no_way_out = [](int i, std::int64_t k) { return i == 3 && k == 5; };
  const double horizon = c->grid().horizon_s();
  ASSERT_DOUBLE_EQ(horizon, 3.0);
  int escalated = 0, plain = 0;
  c->seen = [&](const Observation& obs) {
    const std::int64_t k = c->tick;
    for (const Teammate& t : obs.teammates) {
      const bool senior_of_junior = obs.uav < t.index;
      const bool want = senior_of_junior && t.index == 3 && k >= 6 && k <= 36;
      EXPECT_EQ(t.avoid, !senior_of_junior || want)
          << "u" << obs.uav << " of u" << t.index << " at tick " << k;
      if (want) {
        ASSERT_TRUE(t.path);
        EXPECT_FALSE(t.committed);  // not decided yet: its held path
        EXPECT_EQ(t.path.n, obs.grid.samples);
        EXPECT_EQ(t.path.pos_m[0], t.state->pos_m);
        ++escalated;
      } else if (senior_of_junior && t.index == 3) {
        ++plain;
      }
    }
  };
  Simulator sim(std::make_shared<const Scene>(s), SimOptions{c, {}});
  sim.run();
  EXPECT_EQ(escalated, 3 * 31) << "u0, u1 and u2 over ticks 6-36";
  EXPECT_GT(plain, 3 * 10);
}

TEST(ControllerSeam, AnInvalidCommandStopsTheRunNamingUavAndTickAndWritesNothing) {
  const Scene s = fig7(5.0);
  struct Case {
    Trend f;
    const char* needle;
  };
  for (const Case& bad : {Case{Trend{0, 2, 0}, "f_pitch is 2"}, Case{Trend{-3, 0, 0}, "f_l is -3"}}) {
    auto c = std::make_shared<Scripted>();
    c->script = [&](int i, std::int64_t k) { return (i == 3 && k == 12) ? bad.f : Trend{}; };
    const test::TempDir dir;
    RunOptions o;
    o.controller = c;
    try {
      run_to_dir(s, dir / "run", o);
      ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
      const std::string m = e.what();
      for (const char* n : {"'wing3'", "uavs[3]", "tick 12", "t = 1.2 s", bad.needle, "scripted"})
        EXPECT_NE(m.find(n), std::string::npos) << n << " in: " << m;
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "run")) << "no partial output";
  }
}

// The formation frame is predicted as far as the controller reads it (frame_ahead_s), with the
// sample after that time for FrameAhead::at to interpolate to, and those samples are exactly the
// ones the full 20 s prediction has
TEST(ControllerSeam, TheFramePredictionReachesAsFarAsTheControllerReadsIt) {
  const Scene s = fig7(2.0);
  std::vector<std::vector<FrameAhead::Sample>> seen[2];
  const double asked[2] = {FrameAhead::kHorizonS, 3.2};
  for (int run = 0; run < 2; ++run) {
    auto c = std::make_shared<Scripted>();
    c->ahead_s = asked[run];
    c->script = wobble;
    c->seen = [&, run](const Observation& obs) {
      if (obs.uav != 1) return;
      ASSERT_NE(obs.frame_ahead, nullptr);
      const FrameAhead& fa = *obs.frame_ahead;
      EXPECT_DOUBLE_EQ(fa.dt_s, 0.5);
      // 0 .. 20 s: 41 samples; 3.2 s: the first sample at or past it (3.5 s) and one more,
      // 0 .. 4 s: 9 samples
      EXPECT_EQ(fa.n, run == 0 ? FrameAhead::kSamples : 9);
      seen[run].emplace_back(fa.sample.begin(), fa.sample.begin() + fa.n);
    };
    Simulator sim(std::make_shared<const Scene>(s), SimOptions{c, {}});
    sim.run();
  }
  ASSERT_EQ(seen[0].size(), seen[1].size());
  ASSERT_GT(seen[0].size(), 10u);
  for (std::size_t t = 0; t < seen[0].size(); ++t) {
    for (std::size_t k = 0; k < seen[1][t].size(); ++k) {
      EXPECT_EQ(seen[1][t][k].pos_m, seen[0][t][k].pos_m) << "tick " << t << " sample " << k;
      EXPECT_EQ(seen[1][t][k].pitch_rad, seen[0][t][k].pitch_rad);
      EXPECT_EQ(seen[1][t][k].yaw_rad, seen[0][t][k].yaw_rad);
    }
  }
  // the APF reads it only for its terrain look-ahead: 3 s of primitive and 5 s beyond
  EXPECT_DOUBLE_EQ(ApfPlanner().frame_ahead_s(), 8.0);
  ApfParams no_lookahead;
  no_lookahead.terrain_lookahead_s = 0;
  EXPECT_DOUBLE_EQ(ApfPlanner(no_lookahead).frame_ahead_s(), 0.0);
}

TEST(ControllerSeam, AnInvalidFrameAheadTimeIsRefusedNamingTheController) {
  const Scene s = fig7(1.0);
  for (double bad : {-1.0, std::nan("")}) {
    auto c = std::make_shared<Scripted>();
    c->ahead_s = bad;
    c->script = wobble;
    try {
      Simulator sim(std::make_shared<const Scene>(s), SimOptions{c, {}});
      ADD_FAILURE() << "no InputError for " << bad;
    } catch (const InputError& e) {
      const std::string m = e.what();
      for (const char* n : {"'scripted'", "frame_ahead_s()", ">= 0"})
        EXPECT_NE(m.find(n), std::string::npos) << n << " in: " << m;
    }
  }
}

TEST(ControllerSeam, TheGuidanceLawFliesFig7DifferentlyFromTheApf) {
  Scene s = fig7(60.0);
  const Metrics apf = run_headless(s);
  apply_overrides(s, SceneOverrides{.controller = "guidance"});
  EXPECT_EQ(s.controller.type, "guidance");
  const Metrics g = run_headless(s);
  EXPECT_NE(apf.trajectory_hash, g.trajectory_hash);
  EXPECT_EQ(g.constraint_violations, 0);  // it still flies only trends
  ASSERT_TRUE(g.assembly_time_s.has_value()) << "a usable baseline assembles the V";
}

TEST(ControllerSeam, SceneControllerBlockAndLegacyPlannerBlock) {
  const std::string base = R"({"uavs": [{"id": "a", "position_m": [0, 0, 1000], "target_m": [9000, 0, 1000]}],
    "mission": {"cruise_speed_mps": 150}, )";
  const Scene a = test::scene_from(base + R"("planner": {"horizon_s": 2}})");
  EXPECT_EQ(a.controller.type, "apf");
  const Scene b = test::scene_from(base + R"("controller": {"type": "apf", "horizon_s": 2}})");
  EXPECT_EQ(a.controller.values, b.controller.values);
  EXPECT_EQ(a.controller.values[0], 2.0);  // horizon_s is the table's first row
  const Scene g = test::scene_from(base + R"("controller": {"type": "guidance", "avoid_gain": 0.5}})");
  EXPECT_EQ(g.controller.type, "guidance");
  auto refused = [&](const std::string& tail, const char* needle) {
    try {
      test::scene_from(base + tail);
      ADD_FAILURE() << tail;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  refused(R"("controller": {"type": "mpc"}})", "controller.type: unknown controller 'mpc'");
  refused(R"("controller": {"type": "guidance", "horizon_s": 2}})", "controller.horizon_s: unknown key");
  refused(R"("controller": {"type": "guidance"}, "planner": {"horizon_s": 2}})",
          "planner: holds parameters of the apf controller");
  refused(R"("controller": {"horizon_s": 2}, "planner": {"horizon_s": 3}})",
          "controller.horizon_s: is also given in the planner block");
  refused(R"("controller": {"type": "apf", "horizon_s": 0.1, "sample_dt_s": 0.5}})",
          "horizon_s: must be >= sample_dt_s");
}

}  // namespace
}  // namespace uavsim
