// `uavsim run --stage-times`, through the real binary: a line with every stage's time a tick,
// and the same run as without it.
#include <gtest/gtest.h>

#include <cstdlib>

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
  // every stage with a number after it, and the total (std::regex is avoided: GCC 12 warns
  // inside it at -O1, and the sanitizer build treats warnings as errors)
  auto number_after = [&](const std::string& label, double* out) {
    for (const char* lead : {" ", "("}) {
      const std::string key = lead + label + " ";
      const auto at = stages.find(key);
      if (at == std::string::npos) continue;
      const char* start = stages.c_str() + at + key.size();
      char* end = nullptr;
      *out = std::strtod(start, &end);
      return end != start;
    }
    return false;
  };
  for (const char* name : {"targets", "plan", "prepare", "neighbours", "levels", "decide",
                           "measure", "record", "integrate", "sync", "detect"}) {
    double v = -1;
    ASSERT_TRUE(number_after(name, &v)) << name << " in: " << stages;
    EXPECT_GE(v, 0.0) << name;
  }
  const std::string tail = " in all";
  ASSERT_GT(stages.size(), tail.size());
  ASSERT_EQ(stages.substr(stages.size() - tail.size()), tail) << stages;
  const auto semi = stages.rfind("; ");
  ASSERT_NE(semi, std::string::npos) << stages;
  EXPECT_GT(std::strtod(stages.c_str() + semi + 2, nullptr), 0.0) << stages;
}

}  // namespace
}  // namespace uavsim::test
