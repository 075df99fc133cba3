// Translation invariance: the physics and the planner have no preferred origin. paper_fig7 moved
// by (50 km, -30 km, 0) (starts, targets, waypoints) must give the same collision and arrival
// ticks and the same trajectories relative to the shift, within 1 mm.
#include <gtest/gtest.h>

#include <algorithm>

#include "helpers.h"
#include "sim/sim.h"

namespace uavsim::test {
namespace {

struct Recorder : TickObserver {
  std::vector<std::vector<Eigen::Vector3d>> pos;  // per tick, per UAV
  std::vector<std::pair<double, std::string>> events;
  void on_tick(const Scene&, const SimState& s) override {
    std::vector<Eigen::Vector3d> row;
    for (const auto& k : s.uav) row.push_back(k.pos_m);
    pos.push_back(std::move(row));
  }
  void on_event(const Event& e) override {
    events.emplace_back(e.t_s, e.type + " " + e.data.dump());
  }
};

nlohmann::json shifted(nlohmann::json j, const Eigen::Vector3d& d) {
  auto move = [&](nlohmann::json& v) {
    for (int k = 0; k < 3; ++k) v[k] = v[k].get<double>() + d[k];
  };
  for (auto& u : j["uavs"]) {
    move(u["position_m"]);
    if (u.contains("target_m")) move(u["target_m"]);
  }
  for (auto& w : j["mission"]["waypoints_m"]) move(w);
  return j;
}

TEST(TranslationInvariance, Fig7ShiftedBy50kmMinus30km) {
  const fs::path file = kSourceDir / "scenes/paper_fig7.json";
  const nlohmann::json j = read_scene_json(file);
  ASSERT_FALSE(j.contains("obstacles")) << "shift the obstacles too";
  ASSERT_FALSE(j.contains("terrain")) << "flat ground only: a heightmap would need moving";
  const Eigen::Vector3d d(50000, -30000, 0);
  const Scene a = parse_scene(j.dump(), file);
  const Scene b = parse_scene(shifted(j, d).dump(), file);
  Recorder ra, rb;
  Simulator sa(a, &ra), sb(b, &rb);
  const Metrics ma = sa.run(), mb = sb.run();
  ASSERT_TRUE(ma.completed);
  ASSERT_TRUE(mb.completed);
  ASSERT_EQ(ra.pos.size(), rb.pos.size());

  // same events at the same times: collisions, arrivals, phases, waypoints
  EXPECT_EQ(ma.collisions, mb.collisions);
  EXPECT_EQ(ra.events.size(), rb.events.size());
  // the first event that differs (collision events carry a separation value: compared by time)
  for (std::size_t k = 0; k < std::min(ra.events.size(), rb.events.size()); ++k) {
    const bool collision = ra.events[k].second.rfind("collision", 0) == 0;
    if (ra.events[k].first != rb.events[k].first ||
        (!collision && ra.events[k].second != rb.events[k].second)) {
      ADD_FAILURE() << "event " << k << " differs: t=" << ra.events[k].first << " "
                    << ra.events[k].second << " vs shifted t=" << rb.events[k].first << " "
                    << rb.events[k].second;
      break;
    }
  }
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_EQ(ma.per_uav[i].arrival_time_s, mb.per_uav[i].arrival_time_s) << a.uavs[i].id;
  EXPECT_EQ(ma.assembly_time_s, mb.assembly_time_s);

  // relative trajectories within 1 mm
  double worst = 0;
  std::size_t worst_tick = 0, worst_uav = 0;
  long first_um = -1, first_mm = -1;  // first ticks deviating by more than 1 um and 1 mm
  for (std::size_t t = 0; t < ra.pos.size(); ++t)
    for (std::size_t i = 0; i < a.size(); ++i) {
      const double e = (rb.pos[t][i] - d - ra.pos[t][i]).norm();
      if (e > 1e-6 && first_um < 0) first_um = static_cast<long>(t);
      if (e > 1e-3 && first_mm < 0) first_mm = static_cast<long>(t);
      if (e > worst) {
        worst = e;
        worst_tick = t;
        worst_uav = i;
      }
    }
  EXPECT_LT(worst, 1e-3) << "largest deviation " << worst << " m at tick " << worst_tick << " ("
                         << a.uavs[worst_uav].id << "); first beyond 1 um at tick " << first_um
                         << ", beyond 1 mm at tick " << first_mm;
}

}  // namespace
}  // namespace uavsim::test
