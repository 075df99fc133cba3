// Bad input catalogue, through the real binary: every case must exit 2 with a message naming
// what is wrong (file, key path, what is valid), and write nothing.
#include <gtest/gtest.h>
#include <lodepng.h>
#include <unistd.h>

#include <algorithm>
#include <functional>

#include "helpers.h"

namespace uavsim::test {
namespace {

using nlohmann::json;

const fs::path kFig7 = kSourceDir / "scenes/paper_fig7.json";

// paper_fig7 as JSON (comments dropped), edited by a case
json fig7() { return read_scene_json(kFig7); }

struct Ctx {
  const TempDir& tmp;
  fs::path scene() const { return tmp / "scene.json"; }
  fs::path out() const { return tmp / "out"; }
  // the usual command: run the case's scene into a fresh directory
  std::string run_args() const { return "run " + quote(scene()) + " -q --out " + quote(out()); }
  void write_json(const json& j) const { write_text(scene(), j.dump(1)); }
  void write_raw(const std::string& s) const { write_text(scene(), s); }
};

struct BadCase {
  const char* name;
  std::function<std::string(const Ctx&)> setup;  // writes files, returns the uavsim arguments
  const char* fragment;                          // must appear in the output
  friend void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }
};

// a scene edited by f, run as usual
BadCase edit(const char* name, std::function<void(json&)> f, const char* fragment) {
  return {name,
          [f](const Ctx& c) {
            json j = fig7();
            f(j);
            c.write_json(j);
            return c.run_args();
          },
          fragment};
}

// a scene given as text, run as usual
BadCase text(const char* name, std::function<std::string()> f, const char* fragment) {
  return {name,
          [f](const Ctx& c) {
            c.write_raw(f());
            return c.run_args();
          },
          fragment};
}

std::string fig7_text() { return fig7().dump(1); }

// fig7 with terrain from a heightmap file the case prepares
BadCase heightmap(const char* name, std::function<void(const fs::path&)> make,
                  const char* fragment) {
  return {name,
          [make](const Ctx& c) {
            const fs::path png = c.tmp / "terrain.png";
            make(png);
            json j = fig7();
            j["terrain"] = {
                {"heightmap", png.string()}, {"size_m", {30000, 30000}}, {"height_max_m", 500}};
            c.write_json(j);
            return c.run_args();
          },
          fragment};
}

void grey_png(const fs::path& p, unsigned w, unsigned h) {
  std::vector<unsigned char> img(static_cast<std::size_t>(w) * h, 0);
  ASSERT_EQ(lodepng::encode(p.string(), img, w, h, LCT_GREY, 8), 0u);
}

json uav(int i) {
  return {{"id", "u" + std::to_string(i)},
          {"position_m", {i * 200.0, 0, 1000}},
          {"target_m", {i * 200.0, 50000, 1000}}};
}

const BadCase kCases[] = {
    // malformed JSON
    text(
        "TruncatedJson",
        [] {
          const std::string s = fig7_text();
          return s.substr(0, s.size() / 2);
        },
        "malformed JSON"),
    text(
        "TrailingGarbage", [] { return fig7_text() + "\n} garbage"; }, "malformed JSON"),
    text(
        "DeeplyNestedBrackets", [] { return std::string(100000, '[') + std::string(100000, ']'); },
        "nesting deeper than 64"),
    text(
        "EmptyFile", [] { return std::string(); }, "malformed JSON"),
    text(
        "BinaryGarbage", [] { return std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16); },
        "malformed JSON"),
    text(
        "InvalidUtf8", [] { return std::string("{\"name\": \"\xff\xfe\"}"); }, "malformed JSON"),
    text(
        "TopLevelArray", [] { return std::string("[1, 2]"); }, "(top level): must be an object"),
    text(
        "BareNaNLiteral",
        [] {
          std::string s = fig7_text();
          return s.replace(s.find("\"seed\": 7"), 9, "\"seed\": NaN");
        },
        "malformed JSON"),
    // wrong types
    edit(
        "DtIsAString", [](json& j) { j["dt_s"] = "0.1"; }, "dt_s: must be a number, got a string"),
    edit(
        "UavsIsAnObject", [](json& j) { j["uavs"] = json::object(); },
        "uavs: must be an array, got an object"),
    edit(
        "PositionElementIsAString", [](json& j) { j["uavs"][0]["position_m"][1] = "a"; },
        "uavs[0].position_m[1]: must be a number"),
    edit(
        "PositionTooShort",
        [](json& j) {
          j["uavs"][1]["position_m"] = {1, 2};
        },
        "uavs[1].position_m: must be an array of 3 numbers"),
    edit(
        "AllArriveIsANumber", [](json& j) { j["expect"]["all_arrive"] = 1; },
        "expect.all_arrive: must be true or false"),
    edit(
        "SeedIsFractional", [](json& j) { j["seed"] = 1.5; }, "seed: must be a whole number"),
    // lose events (emergency re-slotting)
    edit(
        "LoseUnknownUav",
        [](json& j) { j["mission"]["events"].push_back({{"at_time_s", 5}, {"action", "lose"}, {"uav", "wing9"}}); },
        "mission.events[1].uav: names no UAV: 'wing9' (the scene's ids: lead, wing1"),
    edit(
        "LoseWithoutUav",
        [](json& j) { j["mission"]["events"].push_back({{"at_time_s", 5}, {"action", "lose"}}); },
        "mission.events[1].uav: is required for action \"lose\""),
    edit(
        "LoseTwice",
        [](json& j) {
          j["mission"]["events"].push_back({{"at_time_s", 5}, {"action", "lose"}, {"uav", "wing1"}});
          j["mission"]["events"].push_back({{"at_time_s", 9}, {"action", "lose"}, {"uav", "wing1"}});
        },
        "mission.events[2].uav: 'wing1' is already lost by an earlier event"),
    edit(
        "LoseBadMode",
        [](json& j) {
          j["mission"]["events"].push_back(
              {{"at_time_s", 5}, {"action", "lose"}, {"uav", "wing1"}, {"mode", "crash"}});
        },
        "mission.events[1].mode: must be \"fly_on\""),
    edit(
        "ModeOnDisperse", [](json& j) { j["mission"]["events"][0]["mode"] = "remove"; },
        "mission.events[0].mode: only applies to action \"lose\""),
    // NaN / Inf spelled as strings, and numbers beyond double
    edit(
        "NaNAsString", [](json& j) { j["uavs"][2]["yaw_deg"] = "NaN"; },
        "NaN and infinities are not accepted"),
    edit(
        "InfinityAsString", [](json& j) { j["uavs"][0]["position_m"][0] = "Infinity"; },
        "uavs[0].position_m[0]: must be a number"),
    text(
        "HugeNumber1e999",
        [] {
          std::string s = fig7_text();
          return s.replace(s.find("\"duration_s\": 200"), 17, "\"duration_s\": 1e999");
        },
        "number overflow"),
    edit(
        "HugeButFinitePosition", [](json& j) { j["uavs"][0]["position_m"][0] = 1e300; },
        "uavs[0].position_m: must lie within 1e8 m"),
    edit(
        "HugeTarget", [](json& j) { j["uavs"][3]["target_m"][1] = -1e300; },
        "uavs[3].target_m: must lie within 1e8 m"),
    edit(
        "HugeWaypoint", [](json& j) { j["mission"]["waypoints_m"][1][0] = 1e200; },
        "mission.waypoints_m[1]: must lie within 1e8 m"),
    edit(
        "HugeSeed", [](json& j) { j["seed"] = 1e30; }, "seed: must be a whole number"),
    // negative or zero radius / speed / dt
    edit(
        "NegativeRadius",
        [](json& j) {
          j["airframe"] = {{"collision_radius_m", -5}};
        },
        "airframe.collision_radius_m: is -5; must lie in (0"),
    edit(
        "ZeroRadius",
        [](json& j) {
          j["uavs"][1]["airframe"] = {{"collision_radius_m", 0}};
        },
        "uavs[1].airframe.collision_radius_m: is 0; must lie in (0"),
    edit(
        "ZeroSpeed", [](json& j) { j["uavs"][0]["speed_mps"] = 0; },
        "uavs[0].speed_mps: is 0; must lie in (0"),
    edit(
        "NegativeSpeedMax",
        [](json& j) {
          j["airframe"] = {{"speed_max_mps", -300}};
        },
        "airframe.speed_max_mps: is -300"),
    edit(
        "ZeroDt", [](json& j) { j["dt_s"] = 0; }, "dt_s: is 0; must lie in (0, 1]"),
    edit(
        "NegativeDt", [](json& j) { j["dt_s"] = -0.1; }, "dt_s: is -0.1; must lie in (0, 1]"),
    edit(
        "DurationShorterThanATick", [](json& j) { j["duration_s"] = 0.01; },
        "scene.json: duration_s: must cover at least one tick"),
    edit(
        "TooManyTicks",
        [](json& j) {
          j["duration_s"] = 1e6;
          j["dt_s"] = 0.001;
        },
        "scene.json: duration_s: is more than 1e8 ticks"),
    edit(
        "SpeedOutsideRange", [](json& j) { j["uavs"][4]["speed_mps"] = 350; },
        "uavs[4].speed_mps: must lie within the airframe's"),
    edit(
        "SpeedMinAboveSpeedMax",
        [](json& j) {
          j["airframe"] = {{"speed_min_mps", 350}, {"speed_max_mps", 300}};
        },
        "airframe.speed_m"),
    edit(
        "NegativeObstacleRadius",
        [](json& j) {
          j["obstacles"] = {{{"type", "sphere"}, {"center_m", {4000, 0, 1000}}, {"radius_m", -1}}};
        },
        "obstacles[0].radius_m: is -1"),
    edit(
        "InfeasibleFormationSpacing", [](json& j) { j["mission"]["formation"]["spacing_m"] = 40; },
        "mission.formation: infeasible formation"),
    // uav arrays
    edit(
        "EmptyUavs", [](json& j) { j["uavs"] = json::array(); },
        "uavs: must hold at least one UAV"),
    edit(
        "OversizedUavs",
        [](json& j) {
          j["uavs"] = json::array();
          for (int i = 0; i < 100001; ++i) j["uavs"].push_back(uav(i));
          j.erase("mission");
          j.erase("expect");
        },
        // more than kMaxUavs (100 000) UAVs: refused at the 100 001st, by the count (the packed
        // entries keep a scene of that size inside the reader's memory budget)
        "uavs: holds more than 100000 UAVs; at most 100000 are supported"),
    edit(
        "DuplicateIds", [](json& j) { j["uavs"][3]["id"] = "wing1"; },
        "uavs[3].id: duplicate id 'wing1' (also uavs[1])"),
    edit(
        "MissingPosition", [](json& j) { j["uavs"][2].erase("position_m"); },
        "uavs[2].position_m: is required"),
    edit(
        "OverlappingStarts",
        [](json& j) {
          j["uavs"][1]["position_m"] = {30, 0, 1000};
        },
        "uavs[1].position_m: starts 30 m from uavs[0]"),
    // unknown keys
    edit(
        "UnknownTopLevelKey", [](json& j) { j["dt"] = 0.1; },
        "dt: unknown key; did you mean `dt_s`? valid keys here:"),
    edit(
        "UnknownNestedKey", [](json& j) { j["uavs"][1]["yaw"] = 10; }, "uavs[1].yaw: unknown key"),
    edit(
        "UnknownSweepKey", [](json& j) { j["sweep"]["run"] = 10; }, "sweep.run: unknown key"),
    // heightmaps
    heightmap(
        "HeightmapMissing", [](const fs::path&) {}, "terrain.heightmap:"),
    heightmap(
        "HeightmapNotAPng", [](const fs::path& p) { write_text(p, "this is not a PNG\n"); },
        "not a valid PNG"),
    heightmap(
        "HeightmapIsADirectory", [](const fs::path& p) { fs::create_directory(p); },
        "terrain.heightmap:"),
    heightmap(
        "HeightmapTooSmall", [](const fs::path& p) { grey_png(p, 1, 1); }, "terrain.heightmap:"),
    heightmap(
        "HeightmapTooLarge", [](const fs::path& p) { grey_png(p, 4097, 2); }, "terrain.heightmap:"),
    heightmap(
        "HeightmapTruncatedPng",
        [](const fs::path& p) {
          grey_png(p, 64, 64);
          const std::string s = read_text(p);
          write_text(p, s.substr(0, s.size() - 20));
        },
        "terrain.heightmap:"),
    // the scene file itself
    {"SceneFileMissing",
     [](const Ctx& c) {
       return "run " + quote(c.tmp / "nope.json") + " -q --out " + quote(c.out());
     },
     "nope.json: no such scene file"},
    {"SceneIsADirectory",
     [](const Ctx& c) {
       fs::create_directory(c.tmp / "dir.json");
       return "run " + quote(c.tmp / "dir.json") + " -q --out " + quote(c.out());
     },
     "is a directory, not a scene file"},
    // output directories
    {"OutIsAFile",
     [](const Ctx& c) {
       write_text(c.tmp / "file", "keep");
       return "run " + quote(kFig7) + " -q --out " + quote(c.tmp / "file");
     },
     "file"},
    {"OutNotWritable",
     [](const Ctx&) { return "run " + quote(kFig7) + " -q --out /proc/uavsim-robustness/out"; },
     "/proc/uavsim-robustness/out"},
    // bad flags
    {"FlagDtNegative",
     [](const Ctx& c) { return "run " + quote(kFig7) + " -q --dt -1 --out " + quote(c.out()); },
     "--dt"},
    {"FlagDtTooLarge",
     [](const Ctx& c) { return "run " + quote(kFig7) + " -q --dt 5 --out " + quote(c.out()); },
     "--dt: must lie in (0, 1]"},
    {"FlagModelFoo",
     [](const Ctx& c) { return "run " + quote(kFig7) + " -q --model foo --out " + quote(c.out()); },
     "--model: must be \"paper\" or \"pointmass\", got \"foo\""},
    {"FlagAvoidanceFoo",
     [](const Ctx& c) {
       return "run " + quote(kFig7) + " -q --avoidance foo --out " + quote(c.out());
     },
     "--avoidance"},
    {"FlagDurationNotANumber",
     [](const Ctx& c) {
       return "run " + quote(kFig7) + " -q --duration abc --out " + quote(c.out());
     },
     "--duration"},
    {"FlagUnknown",
     [](const Ctx& c) { return "run " + quote(kFig7) + " -q --bogus --out " + quote(c.out()); },
     "--bogus"},
    {"RunWithoutOut", [](const Ctx&) { return "run " + quote(kFig7) + " -q"; }, "--out"},
    // check and sweep
    {"CheckJunitFolderMissing",
     [](const Ctx& c) {
       return "check -q " + quote(kFig7) + " --junit " + quote(c.out() / "x.xml");
     },
     "--junit"},
    {"CheckJobsZero",
     [](const Ctx& c) {
       return "check -q " + quote(kFig7) + " --jobs 0 --junit " + quote(c.out());
     },
     "--jobs: must lie in [1, 1024]"},
    {"SweepSceneWithoutSweepBlock",
     [](const Ctx& c) {
       json j = fig7();
       j.erase("sweep");
       c.write_json(j);
       return "sweep -q " + quote(c.scene()) + " --runs 2 --out " + quote(c.out());
     },
     "has no \"sweep\" block"},
    {"SweepRunsZero",
     [](const Ctx& c) { return "sweep -q " + quote(kFig7) + " --runs 0 --out " + quote(c.out()); },
     "--runs: must lie in [1, 1000000]"},
    {"SweepOutIsAFile",
     [](const Ctx& c) {
       write_text(c.tmp / "file", "keep");
       return "sweep -q " + quote(kFig7) + " --runs 1 --out " + quote(c.tmp / "file");
     },
     "not a directory"},
    {"RunVariantWithoutSweepBlock",
     [](const Ctx& c) {
       json j = fig7();
       j.erase("sweep");
       c.write_json(j);
       return "run -q " + quote(c.scene()) + " --variant 5 --out " + quote(c.out());
     },
     "has no \"sweep\" block"},
    {"RunVariantNotANumber",
     [](const Ctx& c) {
       return "run -q " + quote(kFig7) + " --variant abc --out " + quote(c.out());
     },
     "--variant"},
};

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, ExitsTwoWithMessageAndWritesNothing) {
  const BadCase& bc = GetParam();
  TempDir tmp;
  const Ctx c{tmp};
  const std::string args = bc.setup(c);
  // what was there before the run (a pre-existing "file" must be left alone)
  std::vector<std::string> before;
  for (const auto& e : fs::recursive_directory_iterator(tmp.path))
    before.push_back(e.path().string());
  const std::string file_before = fs::exists(tmp / "file") ? read_text(tmp / "file") : "";

  const CmdResult r = run_uavsim(args);
  EXPECT_EQ(r.rc, 2) << "uavsim " << args << "\n" << r.out;
  EXPECT_NE(r.out.find(bc.fragment), std::string::npos)
      << "expected \"" << bc.fragment << "\" in the output of uavsim " << args << "\n"
      << r.out;
  EXPECT_EQ(r.out.find("internal error"), std::string::npos) << r.out;

  std::vector<std::string> after;
  for (const auto& e : fs::recursive_directory_iterator(tmp.path))
    after.push_back(e.path().string());
  std::sort(before.begin(), before.end());
  std::sort(after.begin(), after.end());
  EXPECT_EQ(before, after) << "uavsim " << args << " wrote files";
  EXPECT_FALSE(fs::exists(c.out())) << "uavsim " << args << " created " << c.out();
  if (!file_before.empty()) {
    EXPECT_EQ(read_text(tmp / "file"), file_before);
  }
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadInput, ::testing::ValuesIn(kCases),
                         [](const auto& p) { return std::string(p.param.name); });

// a file the user cannot read (meaningless as root, who reads everything)
TEST(BadInputPermissions, UnreadableHeightmapAndScene) {
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: permissions are not enforced";
  TempDir tmp;
  const fs::path png = tmp / "terrain.png";
  grey_png(png, 16, 16);
  fs::permissions(png, fs::perms::none);
  json j = fig7();
  j["terrain"] = {{"heightmap", png.string()}, {"size_m", {30000, 30000}}, {"height_max_m", 500}};
  write_text(tmp / "scene.json", j.dump());
  CmdResult r = run_uavsim("run " + quote(tmp / "scene.json") + " -q --out " + quote(tmp / "out"));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("terrain.heightmap"), std::string::npos) << r.out;
  fs::permissions(tmp / "scene.json", fs::perms::none);
  r = run_uavsim("run " + quote(tmp / "scene.json") + " -q --out " + quote(tmp / "out"));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("scene.json"), std::string::npos) << r.out;
  fs::create_directory(tmp / "ro");
  fs::permissions(tmp / "ro", fs::perms::owner_read | fs::perms::owner_exec);
  r = run_uavsim("run " + quote(kFig7) + " -q --out " + quote(tmp / "ro/out"));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_FALSE(fs::exists(tmp / "ro/out"));
}

}  // namespace
}  // namespace uavsim::test
