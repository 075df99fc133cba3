// tests/sim/render/render_test.cpp: rendered pixels and the PNG sequence.
// invariants checked: the default camera shows sky above the ground; a UAV is drawn in its own
// palette colour at its projected pixel; a colliding pair turns red; renders are byte-identical;
// frame count and size follow the options; an interrupted render leaves only complete PNGs.
#include "sim/render/render.h"

#include <gtest/gtest.h>
#include <lodepng.h>

#include <atomic>
#include <fstream>
#include <iterator>
#include <string>

#include "sim/palette.h"
#include "sim/render/frame_renderer.h"
#include "tests/sim/fixture_run.h"
#include "tests/test_support.h"

namespace uavsim::render {
namespace {

namespace fs = std::filesystem;
using testing::FixtureOptions;
using testing::write_fixture_run;

// a fixture run written at d (a path in a test's own uavsim::test::TempDir)
fs::path fixture(const fs::path& d, const FixtureOptions& o = {}) {
  write_fixture_run(d, o);
  return d;
}

struct Px {
  int r, g, b;
};
Px at(const Image& img, int x, int y) {
  const auto* p = img.px(x, y);
  return {p[0], p[1], p[2]};
}
int dist(Px a, Rgb8 b) {
  return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}

// mean colour of one image row
Px row_mean(const Image& img, int y) {
  long r = 0, g = 0, b = 0;
  for (int x = 0; x < img.width; ++x) {
    const Px p = at(img, x, y);
    r += p.r, g += p.g, b += p.b;
  }
  return {int(r / img.width), int(g / img.width), int(b / img.width)};
}

// the palette entry nearest to p
std::size_t nearest_palette(Px p) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < kUavPalette.size(); ++i) {
    if (dist(p, kUavPalette[i]) < dist(p, kUavPalette[best])) best = i;
  }
  return best;
}

TEST(FrameRenderer, OverviewShowsSkyAboveGroundBelow) {
  const uavsim::test::TempDir d_tmp;
  const fs::path d = fixture(d_tmp / "sky");
  const RunData run = load_run(d);
  RenderOptions o;
  o.width = 320;
  o.height = 240;
  FrameRenderer r(run, o);
  Image img;
  r.render(10.0, img);
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.height, 240);
  // below the caption, the top rows are sky: blue above red and green
  const Px sky = row_mean(img, 30);
  EXPECT_GT(sky.b, sky.r + 20);
  EXPECT_GT(sky.b, sky.g);
  // the bottom row is grass: green above blue
  const Px ground = row_mean(img, 239);
  EXPECT_GT(ground.g, ground.b + 30);
  EXPECT_GT(ground.g, ground.r);
  // every pixel is opaque
  for (std::size_t k = 3; k < img.rgba.size(); k += 4) ASSERT_EQ(img.rgba[k], 255);
}

TEST(FrameRenderer, TopCameraDrawsEachUavAtItsPixelInItsColour) {
  FixtureOptions fo;
  fo.obstacles = false;
  const uavsim::test::TempDir d_tmp;
  const fs::path d = fixture(d_tmp / "top", fo);
  const RunData run = load_run(d);
  RenderOptions o;
  o.width = 640;
  o.height = 480;
  o.camera = "top";
  o.trail_s = 0;
  FrameRenderer r(run, o);
  Image img;
  const double t = 15.0;
  r.render(t, img);
  for (int k = 0; k < 5; ++k) {
    const auto q = r.project(testing::fixture_position(fo, k, t));
    ASSERT_TRUE(q.has_value());
    const int x = int(q->x()), y = int(q->y());
    ASSERT_TRUE(x >= 0 && x < 640 && y >= 0 && y < 480);
    const Px p = at(img, x, y);
    EXPECT_LT(dist(p, uav_color(std::size_t(k))), 40)
        << "uav " << k << " at " << x << "," << y << ": " << p.r << " " << p.g << " " << p.b;
    EXPECT_EQ(nearest_palette(p), std::size_t(k));
  }
  // and a point of open ground far from every UAV is not any UAV colour
  const auto q = r.project(Eigen::Vector3d(testing::fixture_position(fo, 0, t).x(), -600, 0));
  ASSERT_TRUE(q.has_value());
  ASSERT_TRUE(q->x() >= 0 && q->x() < 640 && q->y() >= 0 && q->y() < 480);
  const Px g = at(img, int(q->x()), int(q->y()));
  EXPECT_GT(dist(g, uav_color(0)), 60);
  EXPECT_GT(g.g, g.b);
}

TEST(FrameRenderer, AirplaneIsOrientedAlongItsHeading) {
  FixtureOptions fo;
  fo.obstacles = false;
  fo.uavs = 1;
  const uavsim::test::TempDir d_tmp;
  const fs::path d = fixture(d_tmp / "heading", fo);
  const RunData run = load_run(d);
  RenderOptions o;
  o.camera = "top";
  o.trail_s = 0;
  FrameRenderer r(run, o);
  Image img;
  const double t = 10.0;  // the lead flies due east: nose to +x pixels, left wing to -y pixels
  r.render(t, img);
  const auto q = r.project(testing::fixture_position(fo, 0, t));
  ASSERT_TRUE(q.has_value());
  const int cx = int(q->x()), cy = int(q->y());
  auto is_plane = [&](double x, double y) {
    return dist(at(img, int(x), int(y)), uav_color(0)) < 60;
  };
  // wingspan in pixels from the column through the centre
  int top = cy, bottom = cy;
  while (top > 0 && is_plane(cx, top - 1)) --top;
  while (bottom < img.height - 1 && is_plane(cx, bottom + 1)) ++bottom;
  const double span = bottom - top + 1;
  ASSERT_GT(span, 10);
  // body point (x forward, y left) in units of the wingspan -> pixel
  auto body = [&](double bx, double by) { return is_plane(cx + bx * span, cy - by * span); };
  EXPECT_TRUE(body(0.45, 0));      // nose
  EXPECT_TRUE(body(-0.47, 0.15));  // horizontal tail
  EXPECT_TRUE(body(0, 0.42));      // left wing
  EXPECT_FALSE(body(0.3, 0.3));    // ahead of the wing
  EXPECT_FALSE(body(0.47, 0.15));  // beside the nose: a plane flying west would have its tail here
}

TEST(FrameRenderer, OverviewAndOrbitKeepEveryUavInView) {
  FixtureOptions fo;
  fo.duration_s = 30;
  const uavsim::test::TempDir d_tmp;
  const fs::path d = fixture(d_tmp / "inview", fo);
  const RunData run = load_run(d);
  for (const char* cam : {"overview", "orbit"}) {
    RenderOptions o;
    o.width = 64;
    o.height = 48;
    o.camera = cam;
    FrameRenderer r(run, o);
    Image img;
    for (double t = 0; t <= 30; t += 0.5) {
      r.render(t, img);
      for (int k = 0; k < fo.uavs; ++k) {
        const auto q = r.project(testing::fixture_position(fo, k, t));
        ASSERT_TRUE(q.has_value()) << cam << " t=" << t << " uav " << k;
        EXPECT_TRUE(q->x() >= 0 && q->x() <= 64 && q->y() >= 0 && q->y() <= 48)
            << cam << " t=" << t << " uav " << k << " at " << q->x() << "," << q->y();
      }
    }
  }
}

TEST(FrameRenderer, CollidingPairIsRed) {
  FixtureOptions fo;
  fo.collide = true;
  fo.obstacles = false;
  const uavsim::test::TempDir d_tmp;
  const fs::path d = fixture(d_tmp / "collide", fo);
  const RunData run = load_run(d);
  RenderOptions o;
  o.camera = "top";
  o.trail_s = 0;
  FrameRenderer r(run, o);
  Image img;
  const double t = 19.0;
  r.render(t, img);
  ASSERT_EQ(r.colliding_pairs().size(), 1u);
  EXPECT_EQ(r.colliding_pairs()[0], std::make_pair(std::size_t(1), std::size_t(2)));
  for (int k : {1, 2}) {
    const auto q = r.project(testing::fixture_position(fo, k, t));
    ASSERT_TRUE(q.has_value());
    EXPECT_LT(dist(at(img, int(q->x()), int(q->y())), kCollisionRed), 40) << "uav " << k;
  }
  // the others keep their colours
  for (int k : {0, 3}) {
    const auto q = r.project(testing::fixture_position(fo, k, t));
    EXPECT_LT(dist(at(img, int(q->x()), int(q->y())), uav_color(std::size_t(k))), 40)
        << "uav " << k;
  }
}

TEST(FrameRenderer, EveryCameraAndTerrainRenders) {
  FixtureOptions fo;
  fo.heightmap = true;
  const uavsim::test::TempDir d_tmp;
  const fs::path d = fixture(d_tmp / "cams", fo);
  const RunData run = load_run(d);
  for (const char* cam : {"overview", "chase", "top", "orbit"}) {
    RenderOptions o;
    o.width = 96;
    o.height = 64;
    o.camera = cam;
    o.spheres = true;
    FrameRenderer r(run, o);
    Image a, b;
    r.render(5.0, a);
    r.render(12.0, b);
    EXPECT_NE(a.rgba, b.rgba) << cam;  // something moved
    // the lead plane is in view and in front of the camera
    const auto q = r.project(testing::fixture_position(fo, 0, 12.0));
    ASSERT_TRUE(q.has_value()) << cam;
    EXPECT_TRUE(q->x() >= 0 && q->x() < 96 && q->y() >= 0 && q->y() < 64) << cam;
  }
}

std::vector<unsigned char> file_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

std::vector<fs::path> listing(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename() != kFramesMarker) out.push_back(e.path());  // which run they show
  std::sort(out.begin(), out.end());
  return out;
}

TEST(RenderRun, FrameCountSizeAndNamesFollowOptions) {
  FixtureOptions fo;
  fo.duration_s = 4;
  const uavsim::test::TempDir d_tmp;
  const fs::path d = fixture(d_tmp / "count", fo);
  RenderOptions o;
  o.width = 160;
  o.height = 90;
  o.fps = 2.5;
  std::size_t calls = 0, last_done = 0, last_total = 0;
  const RenderStats st = render_run(d, o, [&](std::size_t done, std::size_t total) {
    ++calls;
    EXPECT_GE(done, last_done);
    last_done = done;
    last_total = total;
  });
  EXPECT_EQ(st.frames, 11u);  // 4 s * 2.5 + 1
  EXPECT_EQ(st.frames_total, 11u);
  EXPECT_FALSE(st.interrupted);
  EXPECT_GE(calls, 11u);
  EXPECT_EQ(last_done, 11u);
  EXPECT_EQ(last_total, 11u);
  const auto files = listing(d / "frames");
  ASSERT_EQ(files.size(), 11u);  // no temp files left over
  EXPECT_EQ(files.front().filename(), "frame_00000.png");
  EXPECT_EQ(files.back().filename(), "frame_00010.png");
  for (const auto& f : files) {
    std::vector<unsigned char> px;
    unsigned w = 0, h = 0;
    ASSERT_EQ(lodepng::decode(px, w, h, f.string()), 0u) << f;
    EXPECT_EQ(w, 160u);
    EXPECT_EQ(h, 90u);
  }
  // a shorter render into the same place leaves no stale frames behind
  o.from_s = 1;
  o.to_s = 2;
  o.fps = 2;
  EXPECT_EQ(render_run(d, o).frames, 3u);
  EXPECT_EQ(listing(d / "frames").size(), 3u);
}

TEST(RenderRun, TwoRendersAreByteIdentical) {
  FixtureOptions fo;
  fo.duration_s = 3;
  fo.collide = true;
  const uavsim::test::TempDir d_tmp;
  const fs::path d = fixture(d_tmp / "determinism", fo);
  RenderOptions o;
  o.width = 200;
  o.height = 150;
  o.fps = 2;
  o.spheres = true;
  o.out_dir = d / "a";
  render_run(d, o);
  o.out_dir = d / "b";
  o.encoder_threads = 1;  // the thread count must not matter
  render_run(d, o);
  const auto a = listing(d / "a"), b = listing(d / "b");
  ASSERT_EQ(a.size(), 7u);
  ASSERT_EQ(b.size(), 7u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].filename(), b[i].filename());
    EXPECT_EQ(file_bytes(a[i]), file_bytes(b[i])) << a[i];
  }
  EXPECT_NE(file_bytes(a[0]), file_bytes(a[6]));
}

TEST(RenderRun, StopFlagLeavesOnlyCompletePngs) {
  FixtureOptions fo;
  fo.duration_s = 10;
  const uavsim::test::TempDir d_tmp;
  const fs::path d = fixture(d_tmp / "stop", fo);
  std::atomic<bool> stop{false};
  RenderOptions o;
  o.width = 64;
  o.height = 48;
  o.fps = 10;
  o.stop = &stop;
  std::size_t submitted = 0;
  const RenderStats st = render_run(d, o, [&](std::size_t, std::size_t) {
    if (++submitted == 5) stop = true;
  });
  EXPECT_TRUE(st.interrupted);
  EXPECT_LT(st.frames, 101u);
  EXPECT_GE(st.frames, 4u);
  const auto files = listing(d / "frames");
  EXPECT_EQ(files.size(), st.frames);
  for (const auto& f : files) {
    EXPECT_EQ(f.extension(), ".png") << f;
    std::vector<unsigned char> px;
    unsigned w = 0, h = 0;
    EXPECT_EQ(lodepng::decode(px, w, h, f.string()), 0u) << f;
  }
}

TEST(RenderRun, BadInputsThrowNamingFileOrFlag) {
  const uavsim::test::TempDir d_tmp;
  const fs::path d = fixture(d_tmp / "badrun");
  RenderOptions o;
  o.camera = "fisheye";
  try {
    render_run(d, o);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--camera"), std::string::npos);
  }
  o = RenderOptions{};
  o.font_path = d / "no_such_font.ttf";
  try {
    render_run(d, o);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_font.ttf"), std::string::npos);
  }
  fs::remove(d / "trajectory.csv");
  try {
    render_run(d, RenderOptions{});
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trajectory.csv"), std::string::npos);
  }
}

TEST(EncodePng, RoundTripsThroughLodepng) {
  Image img;
  img.width = 37;
  img.height = 21;
  img.rgba.resize(37 * 21 * 4);
  for (std::size_t k = 0; k < img.rgba.size(); ++k)
    img.rgba[k] = static_cast<unsigned char>(k * 7 % 251);
  const auto png = encode_png(img, 1);
  std::vector<unsigned char> px;
  unsigned w = 0, h = 0;
  ASSERT_EQ(lodepng::decode(px, w, h, png.data(), png.size()), 0u);
  EXPECT_EQ(w, 37u);
  EXPECT_EQ(h, 21u);
  EXPECT_EQ(px, img.rgba);
}

}  // namespace
}  // namespace uavsim::render
