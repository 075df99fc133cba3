// tests/sim/render/render_options_test.cpp: render option checks and frame times.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "sim/render/render.h"
#include "tests/sim/fixture_run.h"
#include "tests/test_support.h"

namespace uavsim::render {
namespace {

namespace fs = std::filesystem;
using testing::FixtureOptions;
using testing::write_fixture_run;
using uavsim::test::expect_input_error;

TEST(RenderOptions, InvalidValuesNameTheFlag) {
  auto with = [](auto edit) {
    RenderOptions o;
    edit(o);
    return [o] { validate_options(o); };
  };
  EXPECT_NO_THROW(validate_options(RenderOptions{}));
  expect_input_error(with([](RenderOptions& o) { o.width = 8; }), {"--width", "16..8192"});
  expect_input_error(with([](RenderOptions& o) { o.height = 9000; }), {"--height", "16..8192"});
  expect_input_error(with([](RenderOptions& o) { o.fps = 0; }), {"--fps"});
  expect_input_error(with([](RenderOptions& o) { o.fps = std::nan(""); }), {"--fps", "finite"});
  expect_input_error(with([](RenderOptions& o) { o.fps = INFINITY; }), {"--fps"});
  expect_input_error(with([](RenderOptions& o) { o.camera = "drone"; }),
                     {"--camera", "overview, chase, top, orbit"});
  expect_input_error(with([](RenderOptions& o) { o.trail_s = -1; }), {"--trail"});
  expect_input_error(with([](RenderOptions& o) { o.from_s = 5, o.to_s = 5; }), {"--from", "--to"});
  expect_input_error(with([](RenderOptions& o) { o.encoder_threads = -1; }), {"--encoders"});
}

TEST(RenderOptions, FrameTimesFollowFpsAndRange) {
  const uavsim::test::TempDir d_tmp;
  const fs::path d = d_tmp / "times";
  FixtureOptions fo;
  fo.duration_s = 20;
  write_fixture_run(d, fo);
  const RunData run = load_run(d);
  RenderOptions o;
  o.fps = 10;
  EXPECT_EQ(frame_times(run, o).size(), 201u);  // D*F + 1
  o.fps = 3;
  const auto ts = frame_times(run, o);
  EXPECT_EQ(ts.size(), 61u);
  EXPECT_DOUBLE_EQ(ts.back(), 20.0);
  o.from_s = 2.5;
  o.to_s = 4.0;
  o.fps = 2;
  const auto sub = frame_times(run, o);
  ASSERT_EQ(sub.size(), 4u);
  EXPECT_DOUBLE_EQ(sub[1], 3.0);
  o.to_s = 25;
  expect_input_error([&] { frame_times(run, o); }, {"--to", "within the run"});
  // a single-tick run gives a single frame
  const uavsim::test::TempDir d1_tmp;
  const fs::path d1 = d1_tmp / "onetick";
  FixtureOptions one;
  one.duration_s = 0;
  write_fixture_run(d1, one);
  const RunData r1 = load_run(d1);
  EXPECT_EQ(r1.tick_count(), 1u);
  EXPECT_EQ(frame_times(r1, RenderOptions{}).size(), 1u);
}

}  // namespace
}  // namespace uavsim::render
