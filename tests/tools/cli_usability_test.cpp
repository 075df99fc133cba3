// What a new user trips over (issue 12), through the real binary: where --replay frames go,
// --force, the --seed note, CLI11's errors and the defaults in help, did-you-mean for keys,
// duplicate keys, precise range messages, progress only on a terminal or with --progress.
#include <gtest/gtest.h>

#include <algorithm>

#include "../robustness/helpers.h"

namespace uavsim::test {
namespace {

using nlohmann::json;

const fs::path kPair = kSourceDir / "tests/robustness/data/pair_pass.json";
const fs::path kFig7 = kSourceDir / "scenes/paper_fig7.json";

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::size_t count_frames(const fs::path& dir) {
  std::size_t n = 0;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    n += it->path().filename().string().rfind("frame_", 0) == 0;
  return n;
}

// ---- 1: render --replay RUN --out DIR ----

#ifdef UAVSIM_WITH_RENDER
TEST(Usability1_ReplayOut, FramesGoToOutAndNeverReplaceAnotherRunsSilently) {
  TempDir tmp;
  const fs::path run = tmp / "run", other = tmp / "other", frames = tmp / "frames";
  const std::string small = " --width 32 --height 24 -q";
  ASSERT_EQ(run_uavsim("run " + quote(kPair) + " -q --duration 4 --out " + quote(run)).rc, 0);
  ASSERT_EQ(run_uavsim("run " + quote(kPair) + " -q --duration 2 --out " + quote(other)).rc, 0);
  ASSERT_EQ(run_uavsim("render --replay " + quote(run) + small + " --fps 5").rc, 0);
  const std::size_t own = count_frames(run / "frames");
  ASSERT_EQ(own, 21u);
  // --out names where the frames go; the run's own frames stay as they were
  CmdResult r = run_uavsim("render --replay " + quote(run) + small + " --fps 1 --out " +
                           quote(frames));
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_EQ(count_frames(frames), 5u);
  EXPECT_EQ(count_frames(run / "frames"), own);
  // another run's render into the same folder is refused without --force
  r = run_uavsim("render --replay " + quote(other) + small + " --fps 1 --out " + quote(frames));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_TRUE(has(r.out, "holds the frames of another run")) << r.out;
  EXPECT_TRUE(has(r.out, "--force")) << r.out;
  EXPECT_EQ(count_frames(frames), 5u);
  r = run_uavsim("render --replay " + quote(other) + small + " --fps 1 --force --out " +
                 quote(frames));
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_EQ(count_frames(frames), 3u);
  // a folder of other files is not a frames folder
  fs::create_directories(tmp / "mine");
  write_text(tmp / "mine/notes.txt", "keep");
  r = run_uavsim("render --replay " + quote(run) + small + " --out " + quote(tmp / "mine"));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_TRUE(has(r.out, "notes.txt")) << r.out;
}
#endif

// ---- 2: run into a folder that holds something else ----

TEST(Usability2_Force, ForeignFolderNeedsForceAndAReplacedRunsDerivedFilesAreNamed) {
  TempDir tmp;
  const fs::path out = tmp / "out";
  fs::create_directories(out);
  write_text(out / "thesis.tex", "keep");
  CmdResult r = run_uavsim("run " + quote(kPair) + " -q --out " + quote(out));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_TRUE(has(r.out, "thesis.tex")) << r.out;
  EXPECT_TRUE(has(r.out, "--force")) << r.out;
  EXPECT_FALSE(fs::exists(out / "metrics.json"));
  r = run_uavsim("run " + quote(kPair) + " -q --force --out " + quote(out));
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_EQ(read_text(out / "thesis.tex"), "keep");
  // an earlier run's plots are made from the data a new run replaces: removed, and said so
  fs::create_directories(out / "plots");
  write_text(out / "plots/fig7_plan.png", "old");
  r = run_uavsim("run " + quote(kPair) + " -q --duration 5 --out " + quote(out));
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_FALSE(fs::exists(out / "plots"));
  EXPECT_TRUE(has(r.out, "removed")) << r.out;
  EXPECT_TRUE(has(r.out, "plots/")) << r.out;
}

// ---- 3: --seed on a deterministic scene ----

TEST(Usability3_Seed, ASeedThatChangesNothingIsSaidToAndHelpSaysWhy) {
  TempDir tmp;
  json j = read_scene_json(kPair);
  j.erase("sweep");
  write_text(tmp / "s.json", j.dump());
  const CmdResult r =
      run_uavsim("run " + quote(tmp / "s.json") + " -q --seed 2 --out " + quote(tmp / "out"));
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_TRUE(has(r.out, "warning: --seed has no effect")) << r.out;
  const CmdResult h = run_uavsim("run --help");
  EXPECT_TRUE(has(h.out, "deterministic")) << h.out;
}

// ---- 5: CLI11's errors, defaults in help ----

TEST(Usability5_Cli11, UsageErrorsHaveThePrefixAndExitTwo) {
  TempDir tmp;
  const std::vector<std::string> cases = {"run " + quote(kPair), "run --no-such-flag x", "sweep",
                                          "check --jobs abc", "frobnicate"};
  for (const std::string& args : cases) {
    const CmdResult r = run_uavsim(args, (tmp / "err.txt").string());
    const std::string err = read_text(tmp / "err.txt");
    EXPECT_EQ(r.rc, 2) << args << ": " << err;
    EXPECT_EQ(err.rfind("uavsim: error: ", 0), 0u) << args << ": " << err;
  }
}

TEST(Usability5_Cli11, EveryOptionsHelpShowsItsDefault) {
  for (const char* cmd : {"run", "check", "sweep", "render", "view"}) {
    const CmdResult r = run_uavsim(std::string(cmd) + " --help");
    ASSERT_EQ(r.rc, 0) << r.out;
    // each option line (two spaces, a dash) up to the next option: a default or "required"
    std::istringstream in(r.out);
    std::string line, block, name;
    std::vector<std::pair<std::string, std::string>> opts;
    while (std::getline(in, line)) {
      const auto first = line.find_first_not_of(' ');
      if (first != std::string::npos && first <= 4 && line[first] == '-') {
        if (!name.empty()) opts.emplace_back(name, block);
        name = line.substr(first, line.find(' ', first) - first);
        block = line;
      } else if (!name.empty()) {
        if (first == std::string::npos || first <= 2) {
          opts.emplace_back(name, block);
          name.clear();
        } else {
          block.append(" ").append(line, first, std::string::npos);
        }
      }
    }
    if (!name.empty()) opts.emplace_back(name, block);
    ASSERT_GT(opts.size(), 3u) << cmd << ":\n" << r.out;
    for (const auto& [opt, text] : opts) {
      if (opt == "-h,--help" || opt == "--help" || opt.rfind("-h", 0) == 0) continue;
      const bool ok = has(text, "default") || has(text, "REQUIRED") || has(text, "=") ||
                      has(text, "required");
      EXPECT_TRUE(ok) << cmd << " " << opt << " shows no default: " << text;
    }
  }
}

// ---- 6, 7, 8: scene messages ----

CmdResult run_scene_json(const TempDir& tmp, const std::string& text) {
  write_text(tmp / "s.json", text);
  return run_uavsim("run " + quote(tmp / "s.json") + " -q --out " + quote(tmp / "out"));
}

TEST(Usability6_DidYouMean, ATypoSuggestsTheClosestKey) {
  TempDir tmp;
  json j = read_scene_json(kFig7);
  j["uavs"][1]["yaw_dge"] = j["uavs"][1]["yaw_deg"];
  j["uavs"][1].erase("yaw_deg");
  CmdResult r = run_scene_json(tmp, j.dump());
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_TRUE(has(r.out, "uavs[1].yaw_dge: unknown key; did you mean `yaw_deg`?")) << r.out;
  // nothing close: no suggestion, the list only
  j = read_scene_json(kFig7);
  j["zzzzzzzz"] = 1;
  r = run_scene_json(tmp, j.dump());
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_FALSE(has(r.out, "did you mean")) << r.out;
  EXPECT_TRUE(has(r.out, "valid keys here")) << r.out;
}

TEST(Usability7_DuplicateKeys, AreRejectedWithTheKeyPath) {
  TempDir tmp;
  CmdResult r = run_scene_json(tmp, R"({"name": "a", "dt_s": 0.1, "name": "b", "uavs": []})");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_TRUE(has(r.out, "name: duplicate key")) << r.out;
  json j = read_scene_json(kPair);
  std::string text = j.dump();
  // a duplicate inside the second UAV
  const auto at = text.find("\"id\":\"east\"");
  ASSERT_NE(at, std::string::npos);
  text.insert(at, "\"yaw_deg\":1,\"yaw_deg\":2,");
  r = run_scene_json(tmp, text);
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_TRUE(has(r.out, "uavs[1].yaw_deg: duplicate key")) << r.out;
  EXPECT_FALSE(fs::exists(tmp / "out"));
}

TEST(Usability8_Ranges, OpenBoundsArePrintedExactlyAndTheWingmanIsNamed) {
  TempDir tmp;
  json j = read_scene_json(kFig7);
  j["airframe"]["pitch_limit_rad"] = 1.5707963267948966;
  CmdResult r = run_scene_json(tmp, j.dump());
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_TRUE(has(r.out, "(0, 1.5707963267948966)")) << r.out;
  j = read_scene_json(kFig7);
  // within the lead plane's speed range but too near its top for a wingman to catch its slot:
  // the wingman is named, not the leader, who has no slot
  j["mission"]["cruise_speed_mps"] = 299;
  j["mission"]["loiter_radius_m"] = 5000;
  r = run_scene_json(tmp, j.dump());
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_TRUE(has(r.out, "mission.cruise_speed_mps")) << r.out;
  EXPECT_FALSE(has(r.out, "uavs[0] (")) << "blames the leader: " << r.out;
  EXPECT_TRUE(has(r.out, "wingman uavs[1]")) << r.out;
  // beyond the lead plane's own range: the lead plane is named
  j["mission"]["cruise_speed_mps"] = 576;
  r = run_scene_json(tmp, j.dump());
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_TRUE(has(r.out, "of the lead plane uavs[0]")) << r.out;
}

// ---- 11: progress ----

TEST(Usability11_Progress, OnlyOnATerminalOrWithProgressAndRateLimited) {
  TempDir tmp;
  // stderr is a file here, not a terminal: no progress
  CmdResult r = run_uavsim("run " + quote(kPair) + " --out " + quote(tmp / "a"),
                           (tmp / "err.txt").string());
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_EQ(read_text(tmp / "err.txt"), "");
  // --progress: lines, but only a few for a run this short (the first and the last)
  r = run_uavsim("run " + quote(kPair) + " --progress --out " + quote(tmp / "b"),
                 (tmp / "err.txt").string());
  ASSERT_EQ(r.rc, 0) << r.out;
  const std::string err = read_text(tmp / "err.txt");
  const auto lines = std::count(err.begin(), err.end(), '\n');
  EXPECT_GE(lines, 1) << err;
  EXPECT_LE(lines, 3) << err;
  EXPECT_TRUE(has(err, "100%")) << err;
  EXPECT_TRUE(has(err, "done in")) << err;
  // a sweep's lines carry the running failure count
  r = run_uavsim("sweep " + quote(kPair) + " --runs 2 --progress --out " + quote(tmp / "c"),
                 (tmp / "err.txt").string());
  EXPECT_TRUE(has(read_text(tmp / "err.txt"), "failed")) << read_text(tmp / "err.txt");
}

}  // namespace
}  // namespace uavsim::test
