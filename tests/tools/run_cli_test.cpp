// `uavsim run --stage-times`, through the real binary: a line with every stage's time a tick,
// and the same run as without it.
#include <gtest/gtest.h>

#include <regex>

#include "../robustness/helpers.h"

namespace uavsim::test {
namespace {

const fs::path kFig7 = kSourceDir / "scenes/paper_fig7.json";

std::string line_starting(const std::string& out, const std::string& head) {
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(head, 0) == 0) return line;
  return "";
}

TEST(RunStageTimes, PrintsEveryStageAndChangesNothing) {
  TempDir tmp;
  const std::string base = "run " + quote(kFig7) + " --duration 10 --trajectory none -q --out ";
  const CmdResult timed = run_uavsim(base + quote(tmp / "a") + " --stage-times", "/dev/null");
  const CmdResult plain = run_uavsim(base + quote(tmp / "b"), "/dev/null");
  ASSERT_EQ(timed.rc, 0) << timed.out;
  ASSERT_EQ(plain.rc, 0) << plain.out;
  const std::string hash = line_starting(timed.out, "hash ");
  ASSERT_FALSE(hash.empty()) << timed.out;
  EXPECT_EQ(hash, line_starting(plain.out, "hash "));
  EXPECT_EQ(line_starting(plain.out, "stages "), "") << "only with --stage-times";

  const std::string stages = line_starting(timed.out, "stages ");
  ASSERT_FALSE(stages.empty()) << timed.out;
  // every stage with a number, and the total
  for (const char* name : {"targets", "plan", "prepare", "neighbours", "levels", "decide",
                           "measure", "record", "integrate", "sync", "detect"}) {
    const std::regex num(std::string("[ (]") + name + " ([0-9.e+-]+)");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(stages, m, num)) << name << " in: " << stages;
    EXPECT_GE(std::stod(m[1].str()), 0.0) << name;
  }
  std::smatch all;
  ASSERT_TRUE(std::regex_search(stages, all, std::regex("; ([0-9.e+-]+) in all$"))) << stages;
  EXPECT_GT(std::stod(all[1].str()), 0.0);
}

}  // namespace
}  // namespace uavsim::test
