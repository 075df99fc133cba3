// Numerical guard (CONVENTIONS "Errors", MuJoCo mj_warning): a non-finite state is counted once,
// reported with the UAV and time, stops the run that tick, and never reaches trajectory.csv.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "helpers.h"
#include "sim/errors.h"
#include "sim/recorder.h"
#include "sim/scene.h"
#include "sim/sim.h"

namespace uavsim::test {
namespace {

struct Fault {
  const char* name;
  void (*apply)(KinState&);
  friend void PrintTo(const Fault& c, std::ostream* os) { *os << c.name; }
};

class NumericalGuard : public ::testing::TestWithParam<Fault> {};

TEST_P(NumericalGuard, InjectedFaultStopsTheRunAndIsReported) {
  const Scene s = load_scene(kSourceDir / "scenes/paper_fig7.json");
  TempDir tmp;
  const fs::path out = tmp / "out";
  Metrics m;
  constexpr int kTick = 50;
  {
    RunRecorder rec(out);
    Simulator sim(s, &rec);
    for (int k = 0; k < kTick; ++k) ASSERT_TRUE(sim.step());
    ASSERT_EQ(sim.state().tick, kTick);
    KinState bad = sim.state().uav[2];
    GetParam().apply(bad);
    sim.override_state(2, bad);
    m = sim.run();
    EXPECT_EQ(sim.state().tick, kTick) << "the run must stop in the tick the fault appeared";
    rec.commit(s, m);
  }
  EXPECT_EQ(m.numerical_faults, 1);
  EXPECT_FALSE(m.completed);
  EXPECT_EQ(m.ticks, kTick);

  // a warning event naming the UAV and the time
  int warnings = 0;
  std::istringstream ev(read_text(out / "events.jsonl"));
  for (std::string line; std::getline(ev, line);) {
    const auto e = nlohmann::json::parse(line);
    if (e.value("type", "") != "warning") continue;
    ++warnings;
    EXPECT_EQ(e.value("uav", ""), s.uavs[2].id) << line;
    ASSERT_TRUE(e.contains("t_s")) << line;
    EXPECT_GE(e["t_s"].get<double>(), kTick * s.dt_s - 1e-9) << line;
    EXPECT_LE(e["t_s"].get<double>(), (kTick + 1) * s.dt_s + 1e-9) << line;
  }
  EXPECT_EQ(warnings, 1);

  // nothing non-finite in the trajectory; the rows before the fault are all there
  const std::string csv = read_text(out / "trajectory.csv");
  std::istringstream rows(csv);
  std::string line;
  std::getline(rows, line);  // header
  int n = 0;
  while (std::getline(rows, line)) {
    ++n;
    std::istringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) {
      if (c.empty() || std::isalpha(static_cast<unsigned char>(c[0]))) continue;  // phase names
      const double v = std::strtod(c.c_str(), nullptr);
      ASSERT_TRUE(std::isfinite(v)) << "row " << n << ": " << line;
    }
    for (const char* bad : {"nan", "inf"})
      ASSERT_EQ(line.find(bad), std::string::npos) << "row " << n << ": " << line;
  }
  EXPECT_GE(n, kTick * static_cast<int>(s.size()));
}

// A finite state beyond what a scene may give (a position past kWorldExtent_m, a speed outside
// kStartSpeed's (0, 1e7]) is refused by name, under either controller, and leaves the run as
// if it had not been tried: the same hash as an untouched run. (Before, a UAV set near the
// largest double made the neighbour grid ask for an impossible allocation.) The bounds
// themselves are taken.
TEST(OverrideState, BeyondTheWorldIsRefusedAndChangesNothing) {
  for (const char* controller : {"apf", "guidance"}) {
    Scene s = load_scene(kSourceDir / "scenes/paper_fig7.json");
    apply_overrides(s, SceneOverrides{.controller = std::string(controller)});
    s.duration_s = 20;
    Simulator plain(s, nullptr);
    const std::string want = plain.run().trajectory_hash;

    Simulator sim(s, nullptr);
    for (int k = 0; k < 50; ++k) ASSERT_TRUE(sim.step());
    const KinState before = sim.state().uav[2];
    struct Bad {
      void (*apply)(KinState&);
      const char* key;
    };
    for (const Bad& b : {
             Bad{[](KinState& k) { k.pos_m.x() = 0.999 * std::numeric_limits<double>::max(); },
                 "position_m: must lie within 1e8 m of the origin"},
             Bad{[](KinState& k) { k.pos_m.y() = -1e8 - 1; }, "position_m: must lie within"},
             Bad{[](KinState& k) { k.pos_m.z() = 2e8; }, "position_m: must lie within"},
             Bad{[](KinState& k) { k.pos_m = Eigen::Vector3d(std::nan(""), 2e8, 0); },
                 "position_m: must lie within"},
             Bad{[](KinState& k) { k.speed_mps = 1e306; },
                 "speed_mps: is 1e+306; must lie in (0, 1e+07]"},
             Bad{[](KinState& k) { k.speed_mps = -1; }, "speed_mps: is -1; must lie in (0, 1e+07]"},
             Bad{[](KinState& k) { k.speed_mps = 0; }, "speed_mps: is 0; must lie in (0, 1e+07]"},
         }) {
      KinState k = before;
      b.apply(k);
      try {
        sim.override_state(2, k);
        ADD_FAILURE() << controller << ": taken: " << b.key;
      } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("UAV '" + s.uavs[2].id + "' (uavs[2])"), std::string::npos) << what;
        EXPECT_NE(what.find(b.key), std::string::npos) << what;
      }
      ASSERT_EQ(sim.state().uav[2].pos_m, before.pos_m);
      ASSERT_EQ(sim.state().uav[2].speed_mps, before.speed_mps);
    }
    EXPECT_EQ(sim.run().trajectory_hash, want) << controller;

    // the bounds are inside
    Simulator edge(s, nullptr);
    KinState k = edge.state().uav[4];
    k.pos_m = Eigen::Vector3d(1e8, -1e8, k.pos_m.z());
    k.speed_mps = kStartSpeed.hi;
    edge.override_state(4, k);
    for (int t = 0; t < 20; ++t) ASSERT_TRUE(edge.step()) << controller;
    EXPECT_TRUE(edge.state().uav[4].pos_m.allFinite());
    EXPECT_EQ(edge.state().metrics.numerical_faults, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Faults, NumericalGuard,
    ::testing::Values(Fault{"NaNPosition", [](KinState& k) { k.pos_m.x() = std::nan(""); }},
                      Fault{"NaNYaw", [](KinState& k) { k.yaw_rad = std::nan(""); }},
                      Fault{"InfSpeed",
                            [](KinState& k) {
                              k.speed_mps = std::numeric_limits<double>::infinity();
                            }}),
    [](const auto& p) { return std::string(p.param.name); });

}  // namespace
}  // namespace uavsim::test
