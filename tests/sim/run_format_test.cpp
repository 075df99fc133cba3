// tests/sim/run_format_test.cpp: the run-directory reader (sim/run_format.h) on synthetic runs.
#include "sim/run_format.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "tests/sim/fixture_run.h"
#include "tests/test_support.h"

namespace uavsim {
namespace {

namespace fs = std::filesystem;
using test::expect_input_error;
using testing::FixtureOptions;
using testing::write_fixture_run;

// s with the first `from` replaced by `to` (from must occur)
std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(RunData, LoadsFixtureShape) {
  const uavsim::test::TempDir d_tmp;
  const fs::path d = d_tmp / "load";
  FixtureOptions o;
  o.duration_s = 10;
  write_fixture_run(d, o);
  const RunData run = load_run(d);
  EXPECT_EQ(run.uav_count(), 5u);
  EXPECT_EQ(run.tick_count(), 101u);
  EXPECT_DOUBLE_EQ(run.t_end_s(), 10.0);
  EXPECT_TRUE(run.uavs[0].leader);
  EXPECT_FALSE(run.uavs[1].leader);
  EXPECT_EQ(run.uavs[1].rgb[0], 255);  // palette orange #ff7f0e
  EXPECT_EQ(run.uavs[1].rgb[1], 127);
  EXPECT_EQ(run.obstacles.size(), 3u);
  ASSERT_TRUE(run.disperse_point_m.has_value());
  // tick 10 is t = 1 s; the csv holds the analytic position to round-trip precision
  EXPECT_NEAR((run.at(10, 3).pos_m - testing::fixture_position(o, 3, 1.0)).norm(), 0, 1e-9);
  EXPECT_EQ(run.at(0, 0).phase, Phase::kAssemble);
  EXPECT_EQ(run.at(100, 0).phase, Phase::kDisperse);
}

TEST(RunData, SampleAtInterpolatesBetweenTicks) {
  const uavsim::test::TempDir d_tmp;
  const fs::path d = d_tmp / "interp";
  FixtureOptions o;
  o.duration_s = 2;
  write_fixture_run(d, o);
  const RunData run = load_run(d);
  std::vector<TrajectorySample> s;
  sample_at(run, 0.55, s);
  const Eigen::Vector3d mid = (run.at(5, 2).pos_m + run.at(6, 2).pos_m) / 2;
  EXPECT_NEAR((s[2].pos_m - mid).norm(), 0, 1e-9);
  // clamped outside the run
  sample_at(run, -5, s);
  EXPECT_EQ(s[0].pos_m, run.at(0, 0).pos_m);
  sample_at(run, 99, s);
  EXPECT_EQ(s[0].pos_m, run.at(20, 0).pos_m);
}

TEST(RunData, HeightmapIsDecodedNorthUp) {
  const uavsim::test::TempDir d_tmp;
  const fs::path d = d_tmp / "hmap";
  FixtureOptions o;
  o.heightmap = true;
  write_fixture_run(d, o);
  const RunData run = load_run(d);
  ASSERT_TRUE(run.terrain.heightmap);
  const Heightmap& hm = *run.terrain.heightmap;
  EXPECT_EQ(hm.nx, 65);
  EXPECT_EQ(hm.ny, 33);
  // the hill's peak pixel (32, 16) is 65535 -> height_max_m
  EXPECT_NEAR(hm.z_m[16 * 65 + 32], 700.0, 1e-9);
  EXPECT_LT(hm.z_m[0], 1.0);
}

TEST(RunData, MissingFilesNameTheFile) {
  const uavsim::test::TempDir d_tmp;
  const fs::path d = d_tmp / "missing";
  write_fixture_run(d);
  fs::remove(d / "trajectory.csv");
  expect_input_error([&] { load_run(d); }, {"trajectory.csv", "not found"});
  fs::remove(d / "run_scene.json");
  expect_input_error([&] { load_run(d); }, {"run_scene.json", "not found"});
}

TEST(RunData, BadCsvNamesTheLine) {
  const uavsim::test::TempDir d_tmp;
  const fs::path d = d_tmp / "badcsv";
  write_fixture_run(d);
  const std::string good = test::read_text(d / "trajectory.csv");
  // wrong header
  test::write_text(d / "trajectory.csv", "t,uav\n" + good.substr(good.find('\n') + 1));
  expect_input_error([&] { load_run(d); }, {"trajectory.csv", "line 1", "header"});
  // a non-number on line 3 (second data row): its x_m
  std::string bad = good;
  std::size_t p = bad.find('\n', bad.find('\n') + 1) + 1;  // start of line 3
  p = bad.find(',', bad.find(',', p) + 1) + 1;             // after t_s,uav,
  bad.insert(p, "x");
  test::write_text(d / "trajectory.csv", bad);
  expect_input_error([&] { load_run(d); }, {"trajectory.csv", "line 3", "x_m"});
  // a row out of order
  std::string swapped = good;
  const std::size_t l2 = swapped.find('\n') + 1, l3 = swapped.find('\n', l2) + 1,
                    l4 = swapped.find('\n', l3) + 1;
  const std::string row2 = swapped.substr(l2, l3 - l2), row3 = swapped.substr(l3, l4 - l3);
  swapped.replace(l2, l4 - l2, row3 + row2);
  test::write_text(d / "trajectory.csv", swapped);
  expect_input_error([&] { load_run(d); }, {"line 2", "uav is \"w1\", expected \"lead\""});
  // an unknown phase
  std::string ph = good;
  ph.replace(ph.find("assemble"), 8, "cruise!!");
  test::write_text(d / "trajectory.csv", ph);
  expect_input_error([&] { load_run(d); }, {"line 2", "phase", "cruise"});
}

// runs written before the uav column held ids have the scene index there: they still load
TEST(RunData, RunsWrittenBeforeIdsStillLoad) {
  const uavsim::test::TempDir d_tmp;
  const fs::path d = d_tmp / "oldids";
  FixtureOptions o;
  o.duration_s = 1;
  write_fixture_run(d, o);
  const RunData with_ids = load_run(d);
  std::string csv = test::read_text(d / "trajectory.csv");
  for (const std::string id : {"lead", "w1", "w2", "w3", "w4"}) {
    std::string idx = id.substr(1);
    if (id == "lead") idx = "0";
    for (std::size_t p = csv.find("," + id + ","); p != std::string::npos;
         p = csv.find("," + id + ",", p + 1))
      csv.replace(p + 1, id.size(), idx);
  }
  test::write_text(d / "trajectory.csv", csv);
  const RunData with_index = load_run(d);
  ASSERT_EQ(with_index.samples.size(), with_ids.samples.size());
  EXPECT_EQ(with_index.samples.back().pos_m, with_ids.samples.back().pos_m);
  EXPECT_EQ(trajectory_hash(with_index), trajectory_hash(with_ids));
}

TEST(RunData, BadSceneNamesTheKey) {
  const uavsim::test::TempDir d_tmp;
  const fs::path d = d_tmp / "badjson";
  write_fixture_run(d);
  const std::string good = test::read_text(d / "run_scene.json");
  std::string s = good;
  s.replace(s.find("#ff7f0e"), 7, "orange!");
  test::write_text(d / "run_scene.json", s);
  expect_input_error([&] { load_run(d); }, {"run_scene.json", "uavs[1].color", "#rrggbb"});
  s = replaced(good, "\"dt_s\":0.1", "\"dt_s\":-1");
  test::write_text(d / "run_scene.json", s);
  expect_input_error([&] { load_run(d); }, {"run_scene.json", "dt_s", "> 0"});
  s = replaced(good, "\"kind\":\"flat\"", "\"kind\":\"lava\"");
  test::write_text(d / "run_scene.json", s);
  expect_input_error([&] { load_run(d); }, {"terrain.kind", "lava"});
  test::write_text(d / "run_scene.json", "{\"scene\":");
  expect_input_error([&] { load_run(d); }, {"run_scene.json", "invalid JSON"});
}

}  // namespace
}  // namespace uavsim
