// `uavsim check` and `uavsim sweep`: exit codes, rows, order and thread-count independence, the
// JUnit file, and the sweep's random variants (seed derivation, jitter bounds, feasibility).
#include <gtest/gtest.h>

#include <random>

#include "helpers.h"
#include "sim/sim.h"
#include "sim/sweep.h"

namespace uavsim::test {
namespace {

const fs::path kData = kSourceDir / "tests/robustness/data";
const fs::path kFig7 = kSourceDir / "scenes/paper_fig7.json";

// ---- check

TEST(Check, PassingSceneExitsZero) {
  const CmdResult r = run_uavsim("check -q " + quote(kData / "pair_pass.json"), "/dev/null");
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("pair_pass  PASS  min_separation_m 1000 >= 500, collisions 0 <= 0"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("1 passed, 0 failed"), std::string::npos) << r.out;
}

TEST(Check, UnmeetableExpectationExitsOneWithAClearRow) {
  const CmdResult r = run_uavsim("check -q " + quote(kData / "pair_unmeetable.json"), "/dev/null");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("pair_unmeetable  FAIL"), std::string::npos) << r.out;
  // the failure names scene, file, figure, measured vs expected, and where
  EXPECT_NE(r.out.find("pair_unmeetable (" + (kData / "pair_unmeetable.json").string() +
                       "): min_separation_m 1000 (want >= 1e+09), t="),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("west-east"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0 passed, 1 failed"), std::string::npos) << r.out;
}

TEST(Check, SceneWithoutExpectationsFails) {
  const CmdResult r = run_uavsim("check -q " + quote(kData / "pair_no_expect.json"), "/dev/null");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("pair_no_expect  FAIL  no expectations"), std::string::npos) << r.out;
}

// a folder of scenes: *.json directly in it, sorted, sub-folders (scenes/bad/) skipped
void make_suite(const TempDir& tmp) {
  fs::copy_file(kData / "pair_pass.json", tmp / "b_pass.json");
  fs::copy_file(kData / "pair_unmeetable.json", tmp / "a_unmeetable.json");
  fs::copy_file(kData / "pair_pass.json", tmp / "c_pass.json");
  fs::create_directory(tmp / "bad");
  write_text(tmp / "bad/broken.json", "{");
  write_text(tmp / "notes.txt", "not a scene");
}

TEST(Check, DirectoryIsSortedAndSkipsSubfolders) {
  TempDir tmp;
  make_suite(tmp);
  const CmdResult r = run_uavsim("check -q " + quote(tmp.path), "/dev/null");
  EXPECT_EQ(r.rc, 1) << r.out;
  const auto a = r.out.find("pair_unmeetable  FAIL"), b = r.out.find("pair_pass        PASS");
  ASSERT_NE(a, std::string::npos) << r.out;
  ASSERT_NE(b, std::string::npos) << r.out;
  EXPECT_LT(a, b) << "a_unmeetable.json sorts first\n" << r.out;
  EXPECT_NE(r.out.find("2 passed, 1 failed"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("broken"), std::string::npos) << r.out;
}

TEST(Check, JobsDoNotChangeTheOutput) {
  TempDir tmp;
  make_suite(tmp);
  fs::copy_file(kFig7, tmp / "d_fig7.json");
  const CmdResult one = run_uavsim("check -q --jobs 1 " + quote(tmp.path), "/dev/null");
  const CmdResult two = run_uavsim("check -q --jobs 2 " + quote(tmp.path), "/dev/null");
  const CmdResult four = run_uavsim("check -q --jobs 4 " + quote(tmp.path), "/dev/null");
  EXPECT_EQ(one.rc, two.rc);
  EXPECT_EQ(one.out, two.out);
  EXPECT_EQ(one.out, four.out);
  EXPECT_NE(one.out.find("paper_fig7"), std::string::npos) << one.out;
}

// minimal XML well-formedness: balanced tags, quoted attributes, known entities only
std::string xml_problem(const std::string& x) {
  std::vector<std::string> stack;
  std::size_t i = x.find("?>");
  if (x.rfind("<?xml", 0) != 0 || i == std::string::npos) return "no XML declaration";
  for (i += 2; i < x.size();) {
    if (x[i] == '&') {
      const auto semi = x.find(';', i);
      const std::string ent = x.substr(i, semi == std::string::npos ? 0 : semi - i + 1);
      if (ent != "&lt;" && ent != "&gt;" && ent != "&amp;" && ent != "&quot;" && ent != "&apos;")
        return "bad entity at " + std::to_string(i);
      i = semi + 1;
      continue;
    }
    if (x[i] != '<') {
      if (x[i] == '>') return "stray > at " + std::to_string(i);
      ++i;
      continue;
    }
    const auto end = x.find('>', i);
    if (end == std::string::npos) return "unterminated tag";
    std::string tag = x.substr(i + 1, end - i - 1);
    if (std::count(tag.begin(), tag.end(), '"') % 2) return "unbalanced quotes in <" + tag + ">";
    if (tag.find('<') != std::string::npos) return "< inside a tag";
    const bool closing = tag[0] == '/', empty = tag.back() == '/';
    std::string name = tag.substr(closing, tag.find_first_of(" /", closing) - closing);
    if (closing) {
      if (stack.empty() || stack.back() != name) return "mismatched </" + name + ">";
      stack.pop_back();
    } else if (!empty) {
      stack.push_back(name);
    }
    i = end + 1;
  }
  return stack.empty() ? "" : "unclosed <" + stack.back() + ">";
}

TEST(Check, JunitReportIsWellFormed) {
  TempDir tmp;
  make_suite(tmp);
  const fs::path xml = tmp / "report.xml";
  const CmdResult r =
      run_uavsim("check -q --jobs 2 " + quote(tmp.path) + " --junit " + quote(xml), "/dev/null");
  EXPECT_EQ(r.rc, 1) << r.out;
  const std::string x = read_text(xml);
  EXPECT_EQ(xml_problem(x), "") << x;
  EXPECT_NE(x.find("<testsuites name=\"uavsim check\" tests=\"3\" failures=\"1\" errors=\"0\" "
                   "skipped=\"0\" time=\""),
            std::string::npos)
      << x;
  EXPECT_EQ(std::count(x.begin(), x.end(), '\n') > 3, true);
  std::size_t cases = 0;
  for (auto p = x.find("<testcase "); p != std::string::npos; p = x.find("<testcase ", p + 1))
    ++cases;
  EXPECT_EQ(cases, 3u) << x;
  EXPECT_NE(x.find("<failure type=\"expectation\" message=\"min_separation_m 1000 (want &gt;= 1e+09)"),
            std::string::npos)
      << x;
  // the checker itself rejects broken XML
  EXPECT_NE(xml_problem("<?xml?><a><b></a>"), "");
  EXPECT_NE(xml_problem("<?xml?><a x=\"1>2\">&bogus;</a>"), "");
}

// a scene file that does not load is an error, not a failure: the other scenes still run, the
// report names it as an <error>, and the exit code is 2 (bad input)
TEST(Check, ASceneThatDoesNotLoadIsAnErrorAndTheOthersStillRun) {
  TempDir tmp;
  fs::create_directories(tmp / "suite");
  fs::copy(kData / "pair_pass.json", tmp / "suite" / "a_pass.json");
  write_text(tmp / "suite" / "b_broken.json", "{\"uavs\": 3}");
  const fs::path xml = tmp / "report.xml";
  const CmdResult r = run_uavsim("check -q " + quote(tmp / "suite") + " --junit " + quote(xml));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("PASS"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ERROR"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("b_broken.json: uavs: must be an array"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 passed, 0 failed, 1 errors"), std::string::npos) << r.out;
  const std::string x = read_text(xml);
  EXPECT_EQ(xml_problem(x), "") << x;
  EXPECT_NE(x.find("errors=\"1\""), std::string::npos) << x;
  EXPECT_NE(x.find("<error type=\"scene\""), std::string::npos) << x;
}

// ---- sweep: the random variants

TEST(SweepRandom, EnginesAndMixersAreTheSpecifiedOnes) {
  // C++ [rand.predef]: the 10000th output of a default-constructed mt19937_64
  std::mt19937_64 g;
  g.discard(9999);
  EXPECT_EQ(g(), 9981545732273789042ull);
  // splitmix64's first output from state 0 (Vigna's reference implementation)
  EXPECT_EQ(splitmix64(0), 0xe220a8397b1dcdafull);
  EXPECT_NE(variant_seed(7, 0), variant_seed(7, 1));
  EXPECT_NE(variant_seed(7, 0), variant_seed(8, 0));
}

TEST(SweepRandom, UniformMappingCoversMinusOneToOne) {
  std::mt19937_64 g(42);
  double lo = 1, hi = -1, sum = 0, sq = 0;
  constexpr int kN = 200000;
  for (int k = 0; k < kN; ++k) {
    const double u = uniform_pm1(g);
    ASSERT_GE(u, -1.0);
    ASSERT_LT(u, 1.0);
    lo = std::min(lo, u), hi = std::max(hi, u), sum += u, sq += u * u;
  }
  EXPECT_LT(lo, -0.999);
  EXPECT_GT(hi, 0.999);
  // uniform on [-1, 1): mean 0, variance 1/3 (5 sigma bounds)
  EXPECT_NEAR(sum / kN, 0.0, 5 * std::sqrt(1.0 / 3 / kN));
  EXPECT_NEAR(sq / kN, 1.0 / 3, 0.003);
}

TEST(SweepVariant, IsAPureFunctionOfTheSeedAndStaysWithinTheJitter) {
  const Scene base = load_scene(kFig7);
  const SweepSpec& sp = *base.sweep;
  for (std::uint64_t seed : {1ull, 2ull, 12345678901234567ull}) {
    const Scene a = make_variant(base, seed), b = make_variant(base, seed);
    EXPECT_EQ(a.seed, seed);
    bool moved = false;
    for (std::size_t i = 0; i < base.size(); ++i) {
      const KinState &k0 = base.uavs[i].initial, &ka = a.uavs[i].initial;
      EXPECT_EQ(ka.pos_m, b.uavs[i].initial.pos_m);
      EXPECT_EQ(ka.yaw_rad, b.uavs[i].initial.yaw_rad);
      const Eigen::Vector3d d = (ka.pos_m - k0.pos_m).cwiseAbs();
      for (int c = 0; c < 3; ++c) EXPECT_LE(d[c], sp.position_jitter_m[c]);
      EXPECT_LE(std::abs(wrap_angle(ka.yaw_rad - k0.yaw_rad)),
                sp.yaw_jitter_deg * M_PI / 180 + 1e-12);
      EXPECT_GE(ka.speed_mps, base.uavs[i].airframe.speed_min_mps);
      EXPECT_LE(ka.speed_mps, base.uavs[i].airframe.speed_max_mps);
      EXPECT_LE(std::abs(ka.speed_mps - k0.speed_mps), sp.speed_jitter_mps);
      moved = moved || d.maxCoeff() > 0;
    }
    EXPECT_TRUE(moved);
  }
  EXPECT_NE(make_variant(base, 1).uavs[0].initial.pos_m,
            make_variant(base, 2).uavs[0].initial.pos_m);
}

// The four variants of `uavsim sweep scenes/paper_fig7.json --runs 1000` that collided under the
// paper's rule alone, each wing3 boxed in during assembly by wing1 and a faster wing2 (its two
// seniors, both closing): 98.7, 97.8, 91.8 and 99.1 m. With priority escalation (a junior with
// no way out is avoided by its seniors too; sim/stages.h) they pass at 114.7, 109.3, 116.8 and
// 104.1 m.
TEST(SweepVariant, Fig7sBoxedInJuniorsPassWithPriorityEscalation) {
  const Scene base = load_scene(kFig7);
  for (const std::uint64_t seed : {17901914863111889441ull, 16558482316690015883ull,
                                   3183644664172887421ull, 14025556778867703066ull}) {
    Simulator sim(make_variant(base, seed));
    const Metrics m = sim.run();
    EXPECT_EQ(m.collisions, 0) << "variant " << seed;
    EXPECT_GE(m.min_separation_m, 100.0) << "variant " << seed;
  }
}

// two UAVs head-on at 100 m/s each, 1000 m apart: they close at 200 m/s and touch (100 m) at 4.5 s
TEST(SweepFeasibility, MatchesTheStraightLineOracle) {
  Scene s = scene_from_json(pass_pair(0.1, 100, 1000, 0));
  SweepSpec sp;
  sp.min_time_to_conflict_s = 4.4;
  EXPECT_EQ(infeasibility(s, sp), "");
  sp.min_time_to_conflict_s = 4.6;
  EXPECT_NE(infeasibility(s, sp).find("a and b flying straight on come within"), std::string::npos)
      << infeasibility(s, sp);
  sp.min_time_to_conflict_s = 0;
  sp.min_start_separation_m = 1000.5;
  EXPECT_NE(infeasibility(s, sp).find("a and b start 1000.0 m apart"), std::string::npos)
      << infeasibility(s, sp);
  // flying apart never conflicts
  std::swap(s.uavs[0].initial.yaw_rad, s.uavs[1].initial.yaw_rad);
  sp.min_start_separation_m = 0;
  sp.min_time_to_conflict_s = 1e5;
  EXPECT_EQ(infeasibility(s, sp), "");
}

TEST(SweepStats, NearestRankPercentiles) {
  std::vector<double> v;
  for (int k = 1; k <= 100; ++k) v.push_back(k);
  EXPECT_EQ(percentile(v, 0), 1);
  EXPECT_EQ(percentile(v, 5), 5);
  EXPECT_EQ(percentile(v, 50), 50);
  EXPECT_EQ(percentile(v, 95), 95);
  EXPECT_EQ(percentile(v, 100), 100);
  EXPECT_EQ(percentile({3.0}, 95), 3.0);
  EXPECT_TRUE(std::isnan(percentile({}, 50)));
}

TEST(SweepRun, StopKeepsTheRunsThatFinished) {
  Scene s = load_scene(kData / "pair_pass.json");
  std::atomic<bool> stop{false};
  const SweepResult r = run_sweep(s, 10, 3, 1, &stop, [&](int done, int) {
    if (done == 2) stop = true;
  });
  EXPECT_TRUE(r.interrupted);
  ASSERT_EQ(r.runs.size(), 2u);
  EXPECT_EQ(r.runs[0].index, 0);
  EXPECT_EQ(r.runs[1].index, 1);
  const SweepResult full = run_sweep(s, 2, 3, 2);
  EXPECT_FALSE(full.interrupted);
  ASSERT_EQ(full.runs.size(), 2u);
  EXPECT_EQ(full.runs[1].metrics.trajectory_hash, r.runs[1].metrics.trajectory_hash);
}

TEST(SweepRun, InfeasibleVariantsAreSkippedNotRun) {
  Scene s = load_scene(kData / "pair_pass.json");
  s.sweep->min_start_separation_m = 1e6;  // the pair starts ~1 km apart: never feasible
  const SweepResult r = run_sweep(s, 3, 1, 2);
  ASSERT_EQ(r.runs.size(), 3u);
  for (const SweepRun& x : r.runs) {
    EXPECT_FALSE(x.feasible);
    EXPECT_FALSE(x.done);
    EXPECT_FALSE(x.pass);
    EXPECT_EQ(x.metrics.ticks, 0);
    EXPECT_NE(x.skip_reason.find("west and east start"), std::string::npos) << x.skip_reason;
  }
  const auto j = sweep_json(r);
  EXPECT_EQ(j["aggregate"]["feasible"], 0);
  EXPECT_EQ(j["aggregate"]["skipped"], 3);
  EXPECT_TRUE(j["aggregate"]["collision_rate"].is_null());
}

// ---- sweep: the command

TEST(SweepCommand, JobsDoNotChangeTheResults) {
  TempDir tmp;
  const std::string base = "sweep -q " + quote(kFig7) + " --runs 6 --duration 30 --seed 11 --out ";
  const CmdResult one = run_uavsim(base + quote(tmp / "j1") + " --jobs 1", "/dev/null");
  const CmdResult two = run_uavsim(base + quote(tmp / "j2") + " --jobs 2", "/dev/null");
  ASSERT_NE(one.rc, 2) << one.out;
  EXPECT_EQ(one.rc, two.rc);
  const std::string j1 = read_text(tmp / "j1/sweep.json"), j2 = read_text(tmp / "j2/sweep.json");
  EXPECT_FALSE(j1.empty());
  EXPECT_EQ(j1, j2);
  EXPECT_EQ(read_text(tmp / "j1/sweep.csv"), read_text(tmp / "j2/sweep.csv"));
  // stdout differs only in the output folder named
  std::string o2 = two.out;
  for (auto p = o2.find("/j2/"); p != std::string::npos; p = o2.find("/j2/"))
    o2.replace(p, 4, "/j1/");
  EXPECT_EQ(one.out, o2);

  const auto j = nlohmann::json::parse(j1);
  EXPECT_EQ(j["aggregate"]["runs"], 6);
  EXPECT_EQ(j["runs"].size(), 6u);
  EXPECT_EQ(j["sweep_seed"], 11);
  for (const auto& run : j["runs"])
    EXPECT_EQ(run["seed"].get<std::uint64_t>(), variant_seed(11, run["index"].get<int>()));
  // csv: header + one line per run
  const std::string csv = read_text(tmp / "j1/sweep.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);
}

TEST(SweepCommand, ReplayCommandReproducesTheRun) {
  TempDir tmp;
  const CmdResult r = run_uavsim(
      "sweep -q " + quote(kData / "pair_unmeetable.json") + " --runs 2 --out " + quote(tmp / "sw"),
      "/dev/null");
  EXPECT_EQ(r.rc, 1) << r.out;  // every run fails the unmeetable expectation
  const auto j = nlohmann::json::parse(read_text(tmp / "sw/sweep.json"));
  const auto& run1 = j["runs"][1];
  ASSERT_TRUE(run1["feasible"].get<bool>()) << run1;
  const std::string seed = std::to_string(run1["seed"].get<std::uint64_t>());
  // the printed replay command names the variant seed
  const std::string want =
      "replay: uavsim run " + (kData / "pair_unmeetable.json").string() + " --variant " + seed;
  EXPECT_NE(r.out.find(want), std::string::npos) << r.out;
  const CmdResult replay = run_uavsim("run -q " + quote(kData / "pair_unmeetable.json") +
                                          " --variant " + seed + " --out " + quote(tmp / "replay"),
                                      "/dev/null");
  EXPECT_EQ(replay.rc, 0) << replay.out;
  EXPECT_NE(replay.out.find(run1["trajectory_hash"].get<std::string>()), std::string::npos)
      << replay.out;
}

}  // namespace
}  // namespace uavsim::test
