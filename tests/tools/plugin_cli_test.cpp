// Controller plugins through the real binary: listed, flown, and an invalid command is bad input
// (exit 2, the UAV and the tick named, nothing written).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/test_support.h"

namespace {

namespace fs = std::filesystem;
using uavsim::test::CmdResult;
using uavsim::test::run_merged;
using uavsim::test::TempDir;
const std::string kBin = UAVSIM_BINARY_DIR;
const std::string kSrc = UAVSIM_SOURCE_DIR;

TEST(PluginCli, AnExamplePluginIsListedAndFlown) {
  const std::string plugin = kBin + "/libuavsim_pursuit_plugin.so";
  const CmdResult list = run_merged(kBin + "/uavsim controllers --plugin " + plugin);
  ASSERT_EQ(list.rc, 0) << list.out;
  EXPECT_NE(list.out.find("apf "), std::string::npos);
  EXPECT_NE(list.out.find("pursuit "), std::string::npos) << list.out;
  const TempDir dir;
  const fs::path out = dir / "run";
  const CmdResult run = run_merged(kBin + "/uavsim run " + kSrc +
                                   "/scenes/paper_fig7.json -q --duration 20 --plugin " + plugin +
                                   " --controller pursuit --out " + out.string());
  ASSERT_EQ(run.rc, 0) << run.out;
  EXPECT_NE(run.out.find("controller pursuit"), std::string::npos) << run.out;
  EXPECT_TRUE(fs::exists(out / "metrics.json"));
}

TEST(PluginCli, AnInvalidCommandIsBadInputNamingUavAndTick) {
  const TempDir dir;
  const fs::path out = dir / "bad";
  const CmdResult r =
      run_merged(kBin + "/uavsim run " + kSrc + "/scenes/paper_fig7.json -q --plugin " + kBin +
                 "/tests/libuavsim_bad_plugin.so --controller bad --out " + out.string());
  EXPECT_EQ(r.rc, 2) << r.out;
  for (const char* n : {"uavsim: error: controller 'bad' gave UAV 'wing3'", "tick 12", "f_pitch is 2"})
    EXPECT_NE(r.out.find(n), std::string::npos) << n << " in: " << r.out;
  EXPECT_FALSE(fs::exists(out)) << "no partial output";
}

TEST(PluginCli, APluginThatIsNotOneIsRefused) {
  const CmdResult r = run_merged(kBin + "/uavsim controllers --plugin " + kSrc + "/README.md");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("--plugin"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cannot load"), std::string::npos) << r.out;
}

}  // namespace
