// `uavsim render` through the real binary: rendering a scene directly and replaying its run
// directory give byte-identical frames; frame count and size follow the flags; bad flags are
// refused with exit 2 before anything is written.
#include <gtest/gtest.h>
#include <lodepng.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "tests/test_support.h"

namespace {

namespace fs = std::filesystem;

const std::string kUavsim = std::string(UAVSIM_BINARY_DIR) + "/uavsim";
const std::string kScene = std::string(UAVSIM_SOURCE_DIR) + "/scenes/paper_fig7.json";

// `uavsim ARGS`'s exit status, its output discarded
int run(const std::string& args) {
  return uavsim::test::run_shell(kUavsim + " " + args + " > /dev/null 2>&1").rc;
}

TEST(RenderCli, DirectAndReplayFramesAreByteIdentical) {
  const uavsim::test::TempDir tmp;
  const fs::path direct = tmp / "direct", headless = tmp / "headless";
  const std::string flags = " --duration 2 --width 160 --height 120 --fps 5 -q";
  ASSERT_EQ(run("render " + kScene + " --out " + direct.string() + flags), 0);
  ASSERT_EQ(run("run " + kScene + " --duration 2 -q --out " + headless.string()), 0);
  ASSERT_EQ(run("render --replay " + headless.string() + " --width 160 --height 120 --fps 5 -q"),
            0);
  // 2 s at 5 fps: 11 frames of 160 x 120
  for (int k = 0; k <= 10; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.png", k);
    const fs::path a = direct / "frames" / name, b = headless / "frames" / name;
    ASSERT_TRUE(fs::exists(a)) << a;
    ASSERT_EQ(uavsim::test::read_text(a), uavsim::test::read_text(b)) << name;
    if (k == 0) {
      std::vector<unsigned char> img;
      unsigned w = 0, h = 0;
      ASSERT_EQ(lodepng::decode(img, w, h, a.string()), 0u);
      EXPECT_EQ(w, 160u);
      EXPECT_EQ(h, 120u);
    }
  }
  EXPECT_FALSE(fs::exists(direct / "frames" / "frame_00011.png"));
  EXPECT_EQ(uavsim::test::read_text(direct / "trajectory.csv"),
            uavsim::test::read_text(headless / "trajectory.csv"));
}

TEST(RenderCli, BadFlagsExitTwoAndWriteNothing) {
  const uavsim::test::TempDir tmp;
  const fs::path out = tmp / "bad";
  EXPECT_EQ(run("render " + kScene + " --out " + out.string() + " --width 8"), 2);
  EXPECT_EQ(run("render " + kScene + " --out " + out.string() + " --camera sideways"), 2);
  EXPECT_EQ(run("render " + kScene + " --out " + out.string() + " --fps 0"), 2);
  EXPECT_EQ(run("render --replay " + out.string()), 2);  // no such run directory
  EXPECT_EQ(run("render " + kScene), 2);                 // --out missing
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
