// tests/sim/fixture_run.h: writes a synthetic run directory in the simulator's format
// (trajectory.csv + run_scene.json + metrics.json + events.jsonl) from analytic paths, so the
// renderer can be tested (and benchmarked) without the simulator.
#pragma once

#include <Eigen/Core>
#include <filesystem>

namespace uavsim::testing {

struct FixtureOptions {
  double duration_s = 20;  // last tick time
  double dt_s = 0.1;
  int uavs = 5;  // 1..9: leader + a V of wingmen
  bool collide =
      false;  // wingman 2 flies 60 m from wingman 1 (radii 50 + 50 m): a collision throughout
  bool heightmap = false;  // a 16-bit heightmap PNG with a gaussian hill instead of flat ground
  bool obstacles = true;   // one sphere, one box, one cylinder
};

// leader: straight and level due east at 150 m/s from (0, 0, 1000) m.
// wingman k: the slot (-150 j, +-150 j, 0) m behind the leader (j = (k+1)/2, side alternating),
// approached from start offset d_k as exp(-t / 4 s): p_k(t) = lead(t) + slot_k + d_k exp(-t / 4).
Eigen::Vector3d fixture_position(const FixtureOptions& o, int uav, double t_s);

// writes the run directory (created if needed)
void write_fixture_run(const std::filesystem::path& dir, const FixtureOptions& o = {});

}  // namespace uavsim::testing
