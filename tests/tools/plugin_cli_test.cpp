// Controller plugins through the real binary: listed, flown, and an invalid command is bad input
// (exit 2, the UAV and the tick named, nothing written).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "planner/controller.h"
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

// A plugin built for another interface is refused before any of its code runs (its entry point
// aborts), naming the file, both versions and the fix; one built before versions likewise.
TEST(PluginCli, APluginForAnotherInterfaceIsRefusedBeforeItRuns) {
  const std::string future = kBin + "/tests/libuavsim_abi_future_plugin.so";
  const CmdResult f = run_merged(kBin + "/uavsim controllers --plugin " + future);
  EXPECT_EQ(f.rc, 2) << f.out;
  EXPECT_NE(
      f.out.find("--plugin " + future + ": built for plugin interface 999, this uavsim has " +
                 std::to_string(uavsim::kPluginAbi) + ": rebuild it against this uavsim's headers"),
      std::string::npos)
      << f.out;
  const std::string none = kBin + "/tests/libuavsim_abi_none_plugin.so";
  const CmdResult n = run_merged(kBin + "/uavsim controllers --plugin " + none);
  EXPECT_EQ(n.rc, 2) << n.out;
  EXPECT_NE(n.out.find("built for plugin interface 0 (before versions)"), std::string::npos)
      << n.out;
  // and one built with this header states this build's interface
  EXPECT_EQ(uavsim_plugin_abi(), uavsim::kPluginAbi);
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
