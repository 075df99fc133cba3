// `uavsim study priority`: the orders (how many, the lead plane first, random ones distinct and
// reproducible), the runs (independent of --jobs and --threads), study.json against study.csv,
// Ctrl-C, and the bad-input catalogue (exit 2 naming the flag or file, nothing written).
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <map>
#include <set>

#include "helpers.h"
#include "sim/runner.h"
#include "sim/study.h"

namespace uavsim::test {
namespace {

const fs::path kFig7 = kSourceDir / "scenes/paper_fig7.json";

// n strangers on a line, far apart, flying east: a scene with no formation
nlohmann::json strangers(int n, double duration_s = 5) {
  using nlohmann::json;
  json uavs = json::array();
  for (int i = 0; i < n; ++i) {
    std::string id = "s";
    id += std::to_string(i);
    uavs.push_back({{"id", id},
                    {"position_m", {0, 1000.0 * i, 1000}},
                    {"yaw_deg", 0},
                    {"target_m", {40000, 1000.0 * i, 1000}}});
  }
  return json{{"name", "strangers"}, {"duration_s", duration_s}, {"uavs", uavs}};
}

bool is_permutation_of_n(const std::vector<int>& o, std::size_t n) {
  std::vector<int> s = o;
  std::sort(s.begin(), s.end());
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s[k] != static_cast<int>(k)) return false;
  return o.size() == n;
}

// ---- the orders

TEST(StudyOrders, EveryOrderOfFig7sFourWingmenWithTheLeadPlaneFirst) {
  const Scene s = load_scene(kFig7);
  ASSERT_EQ(permuted_uavs(s), 4);
  const StudyOrders o = all_orders(s);
  EXPECT_TRUE(o.all);
  EXPECT_EQ(o.fixed, 1);
  ASSERT_EQ(o.orders.size(), 24u);  // 4!
  std::set<std::vector<int>> distinct(o.orders.begin(), o.orders.end());
  EXPECT_EQ(distinct.size(), 24u);
  for (const auto& order : o.orders) {
    EXPECT_TRUE(is_permutation_of_n(order, 5));
    EXPECT_EQ(order.front(), 0) << "the lead plane plans first";
  }
  EXPECT_EQ(o.orders.front(), (std::vector<int>{0, 1, 2, 3, 4})) << "the scene order comes first";
  EXPECT_EQ(o.orders.back(), (std::vector<int>{0, 4, 3, 2, 1}));
}

TEST(StudyOrders, WithoutAFormationEveryUavIsPermuted) {
  const Scene s = scene_from_json(strangers(4));
  EXPECT_EQ(permuted_uavs(s), 4);
  const StudyOrders o = all_orders(s);
  EXPECT_EQ(o.fixed, 0);
  ASSERT_EQ(o.orders.size(), 24u);
  std::set<int> firsts;
  for (const auto& order : o.orders) firsts.insert(order.front());
  EXPECT_EQ(firsts.size(), 4u) << "any UAV may come first";
}

TEST(StudyOrders, AllOrdersAreRefusedBeyondEightPermutedUavs) {
  EXPECT_EQ(all_orders(scene_from_json(strangers(8))).orders.size(), 40320u);  // 8!
  try {
    all_orders(scene_from_json(strangers(9), "nine.json"));
    FAIL() << "9! orders accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("--orders all"), std::string::npos) << m;
    EXPECT_NE(m.find("nine.json"), std::string::npos) << m;
    EXPECT_NE(m.find("9! = 362880"), std::string::npos) << m;
    EXPECT_NE(m.find("--orders N"), std::string::npos) << m;
  }
}

TEST(StudyOrders, RandomOrdersAreDistinctReproducibleAndKeepTheLeadPlaneFirst) {
  const Scene s = load_scene(kFig7);
  const StudyOrders a = random_orders(s, 10, 42), b = random_orders(s, 10, 42);
  const StudyOrders c = random_orders(s, 10, 43);
  EXPECT_FALSE(a.all);
  EXPECT_EQ(a.seed, 42u);
  EXPECT_EQ(a.orders, b.orders) << "a pure function of (scene, count, seed)";
  EXPECT_NE(a.orders, c.orders);
  ASSERT_EQ(a.orders.size(), 10u);
  EXPECT_EQ(std::set<std::vector<int>>(a.orders.begin(), a.orders.end()).size(), 10u);
  for (const auto& order : a.orders) {
    EXPECT_TRUE(is_permutation_of_n(order, 5));
    EXPECT_EQ(order.front(), 0);
  }
  // all 24 as random draws: every order exactly once
  const StudyOrders all = random_orders(s, 24, 7);
  EXPECT_EQ(std::set<std::vector<int>>(all.orders.begin(), all.orders.end()).size(), 24u);
  // a prefix property: the first draws do not depend on how many are asked for
  const StudyOrders five = random_orders(s, 5, 42);
  EXPECT_TRUE(std::equal(five.orders.begin(), five.orders.end(), a.orders.begin()));
}

TEST(StudyOrders, RandomOrderCountIsChecked) {
  const Scene s = load_scene(kFig7);
  for (int bad : {0, -1, 25}) {
    try {
      random_orders(s, bad, 1);
      FAIL() << bad << " orders accepted";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("--orders: must lie in [1, 24]", 0), 0u) << m;
      EXPECT_NE(m.find("paper_fig7.json"), std::string::npos) << m;
    }
  }
  // a swarm: far more orders than anyone flies
  const Scene big = scene_from_json(strangers(30));
  EXPECT_EQ(random_orders(big, 3, 1).orders.size(), 3u);
  EXPECT_THROW(random_orders(big, kMaxRandomOrders + 1, 1), InputError);
}

TEST(StudyOrders, UniformBelowIsInRangeAndUnbiased) {
  std::mt19937_64 g(2024);
  std::map<std::uint64_t, int> hist;
  constexpr int kDraws = 60000;
  for (int k = 0; k < kDraws; ++k) {
    const std::uint64_t v = uniform_below(g, 6);
    ASSERT_LT(v, 6u);
    ++hist[v];
  }
  ASSERT_EQ(hist.size(), 6u);
  // chi-square with 5 degrees of freedom; 20.5 is its 0.999 quantile
  double chi2 = 0;
  for (const auto& [v, c] : hist) chi2 += (c - kDraws / 6.0) * (c - kDraws / 6.0) / (kDraws / 6.0);
  EXPECT_LT(chi2, 20.5);
  EXPECT_EQ(uniform_below(g, 1), 0u);
}

// ---- the runs, in process

TEST(StudyRun, EachOrderIsFlownUnderItsOwnPriority) {
  Scene s = load_scene(kFig7, duration(15.0));
  StudyOrders o = all_orders(s);
  o.orders.resize(3);
  const StudyResult r = run_priority_study(s, o, Avoidance::kPriority, 2, 1);
  ASSERT_FALSE(r.interrupted);
  ASSERT_EQ(r.runs.size(), 3u);
  ASSERT_TRUE(r.mutual && r.none);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(r.runs[k].index, static_cast<int>(k));
    EXPECT_EQ(r.runs[k].order, o.orders[k]);
    // the same run by hand: the scene with its priority order replaced
    Scene v = s;
    v.priority = Priority::from_order(o.orders[k]);
    RunOptions ro;
    ro.threads = 1;
    EXPECT_EQ(r.runs[k].metrics.trajectory_hash, run_headless(v, ro).trajectory_hash) << k;
  }
  EXPECT_EQ(r.mutual->avoidance, Avoidance::kMutual);
  EXPECT_EQ(r.none->avoidance, Avoidance::kNone);
  // the orders do change what is flown (a test that cannot fail is a defect)
  std::set<std::string> hashes;
  for (const auto& x : r.runs) hashes.insert(x.metrics.trajectory_hash);
  hashes.insert(r.mutual->metrics.trajectory_hash);
  hashes.insert(r.none->metrics.trajectory_hash);
  EXPECT_GE(hashes.size(), 3u);
}

TEST(StudyRun, TheSceneOrderAndTheBaselinesReproduceThePlainRuns) {
  // the identity order is the scene's own priority: its run is the plain run, hash for hash;
  // mutual and none are the plain run under --avoidance mutual / none
  const Scene s = load_scene(kFig7, duration(30.0));
  StudyOrders o = all_orders(s);
  ASSERT_EQ(o.orders.front(), s.priority.order) << "fig7's scene order is the identity";
  o.orders.resize(2);  // the identity and one other
  const StudyResult r = run_priority_study(s, o, Avoidance::kPriority, 2, 1);
  ASSERT_FALSE(r.interrupted);
  ASSERT_EQ(r.runs.size(), 2u);
  RunOptions ro;
  ro.threads = 1;
  const Metrics plain = run_headless(s, ro);
  EXPECT_EQ(r.runs[0].metrics.trajectory_hash, plain.trajectory_hash);
  nlohmann::json a = r.runs[0].metrics.to_json(s), b = plain.to_json(s);
  a.erase("wall_time_s");
  b.erase("wall_time_s");
  EXPECT_EQ(a.dump(), b.dump()) << "every metric";
  EXPECT_NE(r.runs[1].metrics.trajectory_hash, plain.trajectory_hash) << "the check can fail";
  for (const auto& [avoidance, run] :
       {std::pair{Avoidance::kMutual, &r.mutual}, std::pair{Avoidance::kNone, &r.none}}) {
    Scene v = s;
    v.avoidance = avoidance;
    ASSERT_TRUE(run->has_value());
    EXPECT_EQ((*run)->metrics.trajectory_hash, run_headless(v, ro).trajectory_hash)
        << avoidance_name(avoidance);
  }
}

TEST(StudyRun, AStopMarksTheStudyInterrupted) {
  const Scene s = load_scene(kFig7);
  std::atomic<bool> stop{true};
  const StudyResult r = run_priority_study(s, all_orders(s), Avoidance::kPriority, 2, 1, &stop);
  EXPECT_TRUE(r.interrupted);
  EXPECT_LT(r.runs.size(), 24u);
}

// ---- the command

struct StudyFiles {
  std::string json, csv;
};

StudyFiles study_files(const fs::path& dir) {
  return {read_text(dir / "study.json"), read_text(dir / "study.csv")};
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out(1);
  for (char c : s) {
    if (c == sep)
      out.emplace_back();
    else
      out.back() += c;
  }
  return out;
}

TEST(StudyCommand, JobsAndThreadsDoNotChangeTheResults) {
  TempDir tmp;
  const std::string base =
      "study priority -q --no-plot " + quote(kFig7) + " --orders 4 --seed 5 --duration 25 --out ";
  const CmdResult a = run_uavsim(base + quote(tmp / "a") + " --jobs 1 --threads 1", "/dev/null");
  const CmdResult b = run_uavsim(base + quote(tmp / "b") + " --jobs 2 --threads 2", "/dev/null");
  const CmdResult c = run_uavsim(base + quote(tmp / "c") + " --jobs 3 --threads 1", "/dev/null");
  ASSERT_EQ(a.rc, 0) << a.out;
  ASSERT_EQ(b.rc, 0) << b.out;
  ASSERT_EQ(c.rc, 0) << c.out;
  const StudyFiles fa = study_files(tmp / "a"), fb = study_files(tmp / "b"),
                   fc = study_files(tmp / "c");
  EXPECT_FALSE(fa.json.empty());
  EXPECT_EQ(fa.json, fb.json);
  EXPECT_EQ(fa.json, fc.json);
  EXPECT_EQ(fa.csv, fb.csv);
  EXPECT_EQ(fa.csv, fc.csv);
  // the summary too, apart from the folder's name
  std::string want = a.out;
  for (std::size_t at; (at = want.find((tmp / "a").string())) != std::string::npos;)
    want.replace(at, (tmp / "a").string().size(), (tmp / "b").string());
  EXPECT_EQ(want, b.out);
  EXPECT_FALSE(fs::exists(tmp / "a/study.png")) << "--no-plot";
}

TEST(StudyCommand, JsonAndCsvAgreeAndTheLeadPlaneIsAlwaysFirst) {
  TempDir tmp;
  const CmdResult r = run_uavsim("study priority -q --no-plot " + quote(kFig7) +
                                     " --orders 5 --duration 40 --out " + quote(tmp / "s"),
                                 "/dev/null");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(read_text(tmp / "s/study.json"));
  EXPECT_EQ(j["study"], "priority");
  EXPECT_EQ(j["scene"], "paper_fig7");
  EXPECT_EQ(j["avoidance"], "priority");
  EXPECT_EQ(j["orders"]["mode"], "random");
  EXPECT_EQ(j["orders"]["count"], 5);
  EXPECT_EQ(j["orders"]["possible"], 24);
  EXPECT_EQ(j["orders"]["fixed"], nlohmann::json::array({"lead"}));
  ASSERT_EQ(j["runs"].size(), 5u);
  for (const auto& run : j["runs"]) EXPECT_EQ(run["order"][0], "lead") << run.dump();
  EXPECT_EQ(j["baselines"]["mutual"]["avoidance"], "mutual");
  EXPECT_EQ(j["baselines"]["none"]["avoidance"], "none");

  // every csv row is the json's run (or baseline), value for value
  const std::vector<std::string> lines = split(read_text(tmp / "s/study.csv"), '\n');
  ASSERT_EQ(lines.size(), 5u + 2 + 1 + 1);  // header, 5 orders, mutual, none, final newline
  EXPECT_TRUE(lines.back().empty());
  const std::vector<std::string> head = split(lines[0], ',');
  std::vector<nlohmann::json> want(j["runs"].begin(), j["runs"].end());
  want.push_back(j["baselines"]["mutual"]);
  want.push_back(j["baselines"]["none"]);
  for (std::size_t row = 0; row < want.size(); ++row) {
    const std::vector<std::string> cells = split(lines[row + 1], ',');
    ASSERT_EQ(cells.size(), head.size()) << lines[row + 1];
    const nlohmann::json& w = want[row];
    for (std::size_t c = 0; c < head.size(); ++c) {
      const std::string& col = head[c];
      const std::string& cell = cells[c];
      SCOPED_TRACE(col + " of row " + std::to_string(row));
      if (col == "order") {
        std::string ids;
        for (const auto& id : w["order"]) {
          if (!ids.empty()) ids += '>';
          ids += id.get<std::string>();
        }
        EXPECT_EQ(cell, ids);
      } else if (col == "index") {
        EXPECT_EQ(cell, w.contains("index") ? std::to_string(w["index"].get<int>()) : "");
      } else if (col == "completed" || col == "pass") {
        EXPECT_EQ(cell, w[col].get<bool>() ? "1" : "0");
      } else if (w[col].is_string()) {
        EXPECT_EQ(cell, w[col].get<std::string>());
      } else if (w[col].is_null()) {
        EXPECT_EQ(cell, "");
      } else {
        ASSERT_FALSE(cell.empty());
        EXPECT_EQ(std::stod(cell), w[col].get<double>()) << "exact both ways";
      }
    }
  }
  // the aggregates are drawn from the runs
  for (const auto& f : j["figures"]) {
    const auto& a = j["aggregate"][f["name"].get<std::string>()];
    if (a["best"].is_null() || a["best"]["value"].is_null()) continue;
    const double best = a["best"]["value"], worst = a["worst"]["value"];
    const bool higher = f["better"] == "higher";
    for (const auto& run : j["runs"]) {
      const auto& v = run[f["name"].get<std::string>()];
      if (v.is_null()) continue;
      EXPECT_TRUE(higher ? v.get<double>() <= best : v.get<double>() >= best) << f["name"];
      EXPECT_TRUE(higher ? v.get<double>() >= worst : v.get<double>() <= worst) << f["name"];
    }
    EXPECT_EQ(a["mutual"]["orders_better"].get<int>() + a["mutual"]["orders_same"].get<int>() +
                  a["mutual"]["orders_worse"].get<int>(),
              5);
  }
}

TEST(StudyCommand, ASwarmIsFlownUnderPriorityAll) {
  TempDir tmp;
  const fs::path scene = tmp / "strangers.json";
  write_text(scene, strangers(5, 3).dump());
  const CmdResult r = run_uavsim("study priority -q --no-plot " + quote(scene) +
                                     " --orders all --out " + quote(tmp / "s"),
                                 "/dev/null");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(read_text(tmp / "s/study.json"));
  EXPECT_EQ(j["avoidance"], "priority_all");
  EXPECT_EQ(j["runs"].size(), 120u);  // 5!
  EXPECT_TRUE(j["orders"]["fixed"].empty());
  EXPECT_TRUE(j["aggregate"]["assembly_time_s"]["best"]["value"].is_null()) << "no formation";
}

TEST(StudyCommand, CtrlCStopsWithCode130AndWritesNothing) {
  TempDir tmp;
  // long runs, so the interrupt lands while they fly
  const std::string cmd = "sh -c '" + kUavsim + " study priority -q --no-plot " + kFig7.string() +
                          " --orders 2 --duration 100000 --jobs 2 --out " +
                          (tmp / "s").string() +
                          " >/dev/null 2>&1 & p=$!; sleep 1.5; kill -INT $p; wait $p; echo rc=$?'";
  EXPECT_EQ(run_shell(cmd).out, "rc=130\n");
  EXPECT_FALSE(fs::exists(tmp / "s")) << "nothing partial: the study removes the folder it made";
}

// every bad input exits 2 before any run, names what is wrong, and writes nothing
TEST(StudyCommand, BadInputCatalogue) {
  TempDir tmp;
  const fs::path nine = tmp / "nine.json";
  write_text(nine, strangers(9).dump());
  write_text(tmp / "a_file", "x");
  fs::create_directories(tmp / "taken/study.json");  // an output name held by a directory
  const std::string fig7 = quote(kFig7), out = " --out " + quote(tmp / "o");
  struct Case {
    std::string args, says, env;
  };
  const std::vector<Case> cases = {
      {"study", "subcommand", ""},
      {"study nonsense " + fig7 + out, "subcommand", ""},
      {"study priority" + out, "scene", ""},
      {"study priority " + fig7, "--out", ""},
      {"study priority " + quote(tmp / "missing.json") + out, "missing.json", ""},
      {"study priority " + fig7 + out + " --orders 0", "--orders: must lie in [1, 24]", ""},
      {"study priority " + fig7 + out + " --orders 25", "--orders: must lie in [1, 24]", ""},
      {"study priority " + fig7 + out + " --orders -3", "--orders", ""},
      {"study priority " + fig7 + out + " --orders many", "--orders: must be \"all\"", ""},
      {"study priority " + fig7 + out + " --orders 3x", "--orders: must be \"all\"", ""},
      {"study priority " + quote(nine) + out, "--orders all: " + nine.string(), ""},
      {"study priority " + quote(nine) + out + " --orders all", "9! = 362880", ""},
      {"study priority " + fig7 + out + " --jobs 0", "--jobs", ""},
      {"study priority " + fig7 + out + " --jobs 2000", "--jobs", ""},
      {"study priority " + fig7 + out + " --threads -1", "--threads", ""},
      {"study priority " + fig7 + out + " --avoidance mutual", "--avoidance", ""},
      {"study priority " + fig7 + out + " --avoidance sideways", "--avoidance", ""},
      {"study priority " + fig7 + out + " --duration -5", "--duration", ""},
      {"study priority " + fig7 + out + " --bogus", "--bogus", ""},
      {"study priority " + fig7 + " --out " + quote(tmp / "a_file"), "a_file", ""},
      {"study priority " + fig7 + " --out " + quote(tmp / "a_file/sub"), "a_file/sub", ""},
      {"study priority " + fig7 + " --out " + quote(tmp / "taken"), "study.json: is a directory",
       ""},
      {"study priority " + fig7 + out, "study.png", "UAVSIM_PLOT_STUDY=/nonexistent/plot.py "},
      {"study priority " + fig7 + out, "study.png", "UAVSIM_PYTHON=/bin/false "},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    // through sh, for the environment variables
    const CmdResult r = run_shell(c.env + kUavsim + " " + c.args + " 2>&1");
    const std::string& text = r.out;
    EXPECT_EQ(r.rc, 2) << text;
    EXPECT_NE(text.find(c.says), std::string::npos) << text;
    EXPECT_EQ(text.find("study priority paper_fig7:"), std::string::npos) << "no run: " << text;
    EXPECT_FALSE(fs::exists(tmp / "o/study.json"));
    EXPECT_FALSE(fs::exists(tmp / "taken/study.csv"));
  }
}

}  // namespace
}  // namespace uavsim::test
