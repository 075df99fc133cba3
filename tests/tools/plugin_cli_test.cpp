// Controller plugins through the real binary: listed, flown, and an invalid command is bad input
// (exit 2, the UAV and the tick named, nothing written).
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

namespace {

namespace fs = std::filesystem;
const std::string kBin = UAVSIM_BINARY_DIR;
const std::string kSrc = UAVSIM_SOURCE_DIR;

struct Out {
  int rc;
  std::string text;
};
Out sh(const std::string& cmd) {
  Out o{-1, {}};
  std::FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) o.text.append(buf, n);
  const int st = ::pclose(p);
  o.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return o;
}

fs::path tmp(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("uavsim_plugin_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

TEST(PluginCli, AnExamplePluginIsListedAndFlown) {
  const std::string plugin = kBin + "/libuavsim_pursuit_plugin.so";
  const Out list = sh(kBin + "/uavsim controllers --plugin " + plugin);
  ASSERT_EQ(list.rc, 0) << list.text;
  EXPECT_NE(list.text.find("apf "), std::string::npos);
  EXPECT_NE(list.text.find("pursuit "), std::string::npos) << list.text;
  const fs::path out = tmp("run");
  const Out run = sh(kBin + "/uavsim run " + kSrc + "/scenes/paper_fig7.json -q --duration 20 --plugin " +
                     plugin + " --controller pursuit --out " + out.string());
  ASSERT_EQ(run.rc, 0) << run.text;
  EXPECT_NE(run.text.find("controller pursuit"), std::string::npos) << run.text;
  EXPECT_TRUE(fs::exists(out / "metrics.json"));
  fs::remove_all(out);
}

TEST(PluginCli, AnInvalidCommandIsBadInputNamingUavAndTick) {
  const fs::path out = tmp("bad");
  const Out r = sh(kBin + "/uavsim run " + kSrc + "/scenes/paper_fig7.json -q --plugin " + kBin +
                   "/tests/libuavsim_bad_plugin.so --controller bad --out " + out.string());
  EXPECT_EQ(r.rc, 2) << r.text;
  for (const char* n : {"uavsim: error: controller 'bad' gave UAV 'wing3'", "tick 12", "f_pitch is 2"})
    EXPECT_NE(r.text.find(n), std::string::npos) << n << " in: " << r.text;
  EXPECT_FALSE(fs::exists(out)) << "no partial output";
}

TEST(PluginCli, APluginThatIsNotOneIsRefused) {
  const Out r = sh(kBin + "/uavsim controllers --plugin " + kSrc + "/README.md");
  EXPECT_EQ(r.rc, 2) << r.text;
  EXPECT_NE(r.text.find("--plugin"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("cannot load"), std::string::npos) << r.text;
}

}  // namespace
