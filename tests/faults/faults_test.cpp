// tests/faults: the fault-and-bad-input campaign of issue 11, kept as tests. Each item of the
// issue has a test named after it (Item1_..., Item12 is the sanitizer build: tools/test
// --sanitize), and the cases that held are kept beside them (signals in each phase, read-only and
// full disks, concurrent runs, hostile paths).
//
// Invariants checked throughout:
//   - bad input: exit 2, a message naming the file/flag and what is wrong, nothing written;
//   - a fault (full disk, signal, a second run) leaves the old complete set or the new complete
//     set of run files, never a mix, and never "internal error";
//   - nothing hangs: every child gets a deadline and is killed (and the test fails) past it;
//   - memory before a rejection stays bounded (the child's peak RSS from wait4).
//
// Full and read-only disks need a small tmpfs, which only root can mount: elsewhere those tests
// are skipped with the reason.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <lodepng.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <tuple>
#include <thread>
#include <vector>

#include "../robustness/helpers.h"
#include "sim/scene.h"

namespace uavsim::test {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

// "PREFIX<k>SUFFIX" (appended piecewise: gcc 12's -Wrestrict misfires on "literal" + std::string)
std::string numbered(const char* prefix, long k, const char* suffix = "") {
  std::string s(prefix);
  s.append(std::to_string(k)).append(suffix);
  return s;
}


const fs::path kPair = kSourceDir / "tests/robustness/data/pair_pass.json";
const fs::path kFig7 = kSourceDir / "scenes/paper_fig7.json";
const char* const kRunFiles[] = {"trajectory.csv", "events.jsonl", "run_scene.json",
                                 "metrics.json"};

// ---- running the binary as a child we can signal, time and measure ----

struct Child {
  pid_t pid = -1;
  fs::path log;
  Clock::time_point start;
};

struct Exit {
  int rc = -1;      // exit code, or -1 when killed by a signal
  int signal = 0;   // the signal that killed it
  bool hung = false;
  double wall_s = 0;
  long maxrss_kb = 0;
  std::string out;  // stdout and stderr
};

Child spawn(const std::vector<std::string>& args, const fs::path& log) {
  Child c;
  c.log = log;
  c.start = Clock::now();
  std::vector<std::string> argv_s = {kUavsim};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  c.pid = ::fork();
  if (c.pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int nul = ::open("/dev/null", O_RDONLY);
    if (fd < 0 || nul < 0) ::_exit(127);
    ::dup2(nul, 0);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return c;
}

// waits for the child; past timeout_s it is killed and hung is set
Exit wait_for(const Child& c, double timeout_s = 120) {
  Exit e;
  int st = 0;
  struct rusage ru {};
  for (;;) {
    const pid_t r = ::wait4(c.pid, &st, WNOHANG, &ru);
    if (r == c.pid) break;
    if (std::chrono::duration<double>(Clock::now() - c.start).count() > timeout_s) {
      ::kill(c.pid, SIGKILL);
      ::wait4(c.pid, &st, 0, &ru);
      e.hung = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  e.wall_s = std::chrono::duration<double>(Clock::now() - c.start).count();
  e.maxrss_kb = ru.ru_maxrss;
  if (WIFEXITED(st)) e.rc = WEXITSTATUS(st);
  if (WIFSIGNALED(st)) e.signal = WTERMSIG(st);
  e.out = read_text(c.log);
  return e;
}

Exit run(const TempDir& tmp, const std::vector<std::string>& args, double timeout_s = 120) {
  static int n = 0;
  return wait_for(spawn(args, tmp / numbered("log", n++, ".txt")), timeout_s);
}

std::string describe(const Exit& e) {
  return "rc " + std::to_string(e.rc) + (e.signal ? " signal " + std::to_string(e.signal) : "") +
         (e.hung ? " (HUNG: killed)" : "") + ", " + std::to_string(e.wall_s) + " s\n" + e.out;
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// the entries of a directory (names), sorted; empty when it does not exist
std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> v;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    v.push_back(it->path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

// the four run files' bytes
std::map<std::string, std::string> run_set(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const char* f : kRunFiles)
    if (fs::exists(dir / f)) m[f] = read_text(dir / f);
  return m;
}

// a scene file: pair_pass with a name and duration
fs::path pair_scene(const TempDir& tmp, const std::string& name, double duration_s) {
  json j = read_scene_json(kPair);
  j["name"] = name;
  j["duration_s"] = duration_s;
  const fs::path p = tmp / (name + ".json");
  write_text(p, j.dump(1));
  return p;
}

// a tmpfs of `bytes` at `dir` (root only); unmounted by the destructor
struct Tmpfs {
  fs::path dir;
  bool mounted = false;
  std::string why;
  Tmpfs(const fs::path& d, std::size_t bytes, bool read_only = false) : dir(d) {
    fs::create_directories(dir);
    if (::geteuid() != 0) {
      why = "not root: cannot mount a small tmpfs to fill";
      return;
    }
    const std::string opts = "size=" + std::to_string(bytes);
    if (::mount("tmpfs", dir.c_str(), "tmpfs", read_only ? MS_RDONLY : 0, opts.c_str()) != 0) {
      why = std::string("mount tmpfs failed: ") + std::strerror(errno);
      return;
    }
    mounted = true;
  }
  ~Tmpfs() {
    if (mounted) ::umount2(dir.c_str(), MNT_DETACH);
  }
};

void grey8_png(const fs::path& p, unsigned w, unsigned h) {
  std::vector<unsigned char> img(static_cast<std::size_t>(w) * h);
  for (std::size_t k = 0; k < img.size(); ++k) img[k] = static_cast<unsigned char>(k % 251);
  ASSERT_EQ(lodepng::encode(p.string(), img, w, h, LCT_GREY, 8), 0u);
}

void palette_png(const fs::path& p, unsigned w, unsigned h) {
  lodepng::State st;
  st.info_raw.colortype = LCT_PALETTE;
  st.info_raw.bitdepth = 8;
  st.info_png.color.colortype = LCT_PALETTE;
  st.info_png.color.bitdepth = 8;
  st.encoder.auto_convert = 0;
  for (unsigned g = 0; g < 256; g += 17) {
    lodepng_palette_add(&st.info_png.color, static_cast<unsigned char>(g),
                        static_cast<unsigned char>(g), static_cast<unsigned char>(g), 255);
    lodepng_palette_add(&st.info_raw, static_cast<unsigned char>(g), static_cast<unsigned char>(g),
                        static_cast<unsigned char>(g), 255);
  }
  std::vector<unsigned char> img(static_cast<std::size_t>(w) * h);
  for (std::size_t k = 0; k < img.size(); ++k) img[k] = static_cast<unsigned char>(k % 16);
  std::vector<unsigned char> png;
  ASSERT_EQ(lodepng::encode(png, img, w, h, st), 0u);
  ASSERT_EQ(lodepng::save_file(png, p.string()), 0u);
}

// pair_pass over a heightmap terrain from `png` (flat-ish, far below the flight)
fs::path terrain_scene(const TempDir& tmp, const fs::path& png, double duration_s = 3) {
  json j = read_scene_json(kPair);
  j["duration_s"] = duration_s;
  j["terrain"] = {{"heightmap", png.string()},
                  {"origin_m", {-20000, -20000}},
                  {"size_m", {60000, 60000}},
                  {"height_max_m", 100}};
  const fs::path p = tmp / "terrain_scene.json";
  write_text(p, j.dump(1));
  return p;
}

// ---- item 1: every heightmap `run` accepts, `render` renders ----

#ifdef UAVSIM_TEST_RENDER
TEST(Item1_RenderHeightmaps, Grey8AndPaletteRenderAsTheyRun) {
  for (const char* kind : {"grey8", "palette"}) {
    TempDir tmp;
    const fs::path png = tmp / "terrain.png";
    if (std::string(kind) == "grey8")
      grey8_png(png, 64, 64);
    else
      palette_png(png, 64, 64);
    const fs::path scene = terrain_scene(tmp, png);
    const Exit e = run(tmp, {"render", scene.string(), "-q", "--out", (tmp / "out").string(),
                             "--width", "64", "--height", "48", "--fps", "1"});
    EXPECT_EQ(e.rc, 0) << kind << ": " << describe(e);
    EXPECT_FALSE(has(e.out, "cannot decode")) << e.out;
    EXPECT_TRUE(fs::exists(tmp / "out/frames/frame_00000.png")) << kind;
    // and again from the recorded run
    const Exit r = run(tmp, {"render", "--replay", (tmp / "out").string(), "-q", "--width", "64",
                             "--height", "48", "--fps", "1"});
    EXPECT_EQ(r.rc, 0) << kind << " --replay: " << describe(r);
  }
}
#endif

// ---- item 2 and 11: a full disk never mixes two runs, and says so plainly ----

TEST(Item2_FullDisk, NeverMixesTwoRunsAndSaysNoSpace) {
  TempDir tmp;
  Tmpfs disk(tmp / "disk", 2u << 20);
  if (!disk.mounted) GTEST_SKIP() << disk.why;
  const fs::path out = disk.dir / "out";
  const fs::path a = pair_scene(tmp, "A", 20), b = pair_scene(tmp, "B", 60);
  Exit e = run(tmp, {"run", a.string(), "-q", "--out", out.string()});
  ASSERT_EQ(e.rc, 0) << describe(e);
  const auto set_a = run_set(out);
  ASSERT_EQ(set_a.size(), 4u);
  // B into the same folder with less and less room: whenever it fails, A's set is untouched
  // (and whenever it succeeds, B's set is complete); the free space is taken by a filler file
  // sized so the failure falls at every stage: the stream, the final files, the renames
  int failures = 0;
  for (std::uintmax_t room_kb : {4, 40, 120, 200, 260, 300, 340, 400, 600}) {
    std::error_code ec;
    fs::remove(disk.dir / "filler", ec);
    // restore A when B won the previous round
    if (run_set(out) != set_a) {
      for (const auto& [f, bytes] : set_a) write_text(out / f, bytes);
    }
    const auto free_now = fs::space(disk.dir).available;
    if (free_now > room_kb * 1024) {
      std::ofstream fill(disk.dir / "filler", std::ios::binary);
      const std::string chunk(4096, 'x');
      for (std::uintmax_t k = 0; k < (free_now - room_kb * 1024) / 4096; ++k) fill << chunk;
    }
    e = run(tmp, {"run", b.string(), "-q", "--out", out.string()});
    const auto after = run_set(out);
    if (e.rc == 0) {
      EXPECT_EQ(after.size(), 4u) << room_kb << " KB free";
      EXPECT_TRUE(has(after.at("run_scene.json"), "\"B\"")) << room_kb << " KB free";
      EXPECT_TRUE(has(after.at("metrics.json"), "\"completed\": true")) << room_kb;
      continue;
    }
    ++failures;
    EXPECT_EQ(e.rc, 1) << room_kb << " KB free: " << describe(e);
    EXPECT_TRUE(has(e.out, "uavsim: error: no space left on device writing " + out.string()))
        << room_kb << " KB free: " << e.out;
    EXPECT_FALSE(has(e.out, "internal error")) << e.out;
    EXPECT_TRUE(after == set_a) << room_kb << " KB free: the folder no longer holds A's set";
    for (const std::string& name : entries(out))
      EXPECT_TRUE(name == ".uavsim.lock" || set_a.count(name)) << "left behind: " << name;
  }
  EXPECT_GT(failures, 0) << "the disk never filled: the test proves nothing";
}

TEST(Item11_FullDisk, FreshNestedOutLeavesNothingItCreated) {
  TempDir tmp;
  Tmpfs disk(tmp / "disk", 64u << 10);
  if (!disk.mounted) GTEST_SKIP() << disk.why;
  const Exit e = run(tmp, {"run", pair_scene(tmp, "B", 60).string(), "-q", "--out",
                           (disk.dir / "a/b/c").string()});
  EXPECT_EQ(e.rc, 1) << describe(e);
  EXPECT_TRUE(has(e.out, "no space left on device")) << e.out;
  EXPECT_FALSE(has(e.out, "internal error")) << e.out;
  EXPECT_TRUE(entries(disk.dir).empty()) << "left " << entries(disk.dir).front();
}

TEST(Item11_ReadOnlyDisk, RefusedBeforeWorkWithTheReason) {
  TempDir tmp;
  Tmpfs disk(tmp / "ro", 1u << 20, /*read_only=*/true);
  if (!disk.mounted) GTEST_SKIP() << disk.why;
  const Exit e = run(tmp, {"run", kPair.string(), "-q", "--out", (disk.dir / "out").string()});
  EXPECT_EQ(e.rc, 2) << describe(e);
  EXPECT_TRUE(has(e.out, "read-only file system")) << e.out;
  EXPECT_FALSE(has(e.out, "outputs")) << "the run went ahead: " << e.out;
}

// ---- item 3 and 11: files that are not regular files, and signals ----

TEST(Item3_NotRegularFiles, HeightmapFifoInReplayFailsAtOnce) {
  TempDir tmp;
  const fs::path png = tmp / "terrain.png";
  grey8_png(png, 32, 32);
  const fs::path out = tmp / "out";
  Exit e = run(tmp, {"run", terrain_scene(tmp, png).string(), "-q", "--out", out.string()});
  ASSERT_EQ(e.rc, 0) << describe(e);
  // the recorded heightmap becomes a FIFO nobody writes to
  fs::remove(png);
  ASSERT_EQ(::mkfifo(png.c_str(), 0644), 0);
  e = run(tmp, {"view", out.string(), "-q", "--out", (tmp / "v.html").string()}, 20);
  EXPECT_FALSE(e.hung) << describe(e);
  EXPECT_EQ(e.rc, 2) << describe(e);
#ifdef UAVSIM_TEST_RENDER
  e = run(tmp, {"render", "--replay", out.string(), "-q", "--width", "32", "--height", "32"}, 20);
  EXPECT_FALSE(e.hung) << describe(e);
  EXPECT_EQ(e.rc, 2) << describe(e);
  EXPECT_TRUE(has(e.out, "not a regular file (a FIFO)")) << e.out;
#endif
}

struct OddFile {
  const char* name;
  std::function<fs::path(const TempDir&)> make;
  const char* message;
};

TEST(Item11_Messages, HeightmapThatIsNotARegularFileSaysWhatItIs) {
  const std::vector<OddFile> cases = {
      {"fifo",
       [](const TempDir& t) {
         const fs::path p = t / "h.png";
         ::mkfifo(p.c_str(), 0644);
         return p;
       },
       "not a regular file (a FIFO)"},
      {"directory",
       [](const TempDir& t) {
         fs::create_directory(t / "h.png");
         return t / "h.png";
       },
       "is a directory"},
      {"dev_zero", [](const TempDir&) { return fs::path("/dev/zero"); },
       "not a regular file (a character device)"},
      {"symlink_loop",
       [](const TempDir& t) {
         fs::create_symlink(t / "loop2", t / "loop1");
         fs::create_symlink(t / "loop1", t / "loop2");
         return t / "loop1";
       },
       "too many levels of symbolic links"},
  };
  for (const OddFile& c : cases) {
    TempDir tmp;
    const fs::path scene = terrain_scene(tmp, c.make(tmp));
    const Exit e = run(tmp, {"run", scene.string(), "-q", "--out", (tmp / "out").string()}, 20);
    EXPECT_FALSE(e.hung) << c.name << ": " << describe(e);
    EXPECT_EQ(e.rc, 2) << c.name << ": " << describe(e);
    EXPECT_TRUE(has(e.out, "terrain.heightmap")) << c.name << ": " << e.out;
    EXPECT_TRUE(has(e.out, c.message)) << c.name << ": " << e.out;
    EXPECT_FALSE(has(e.out, "no such file")) << c.name << ": " << e.out;
    EXPECT_FALSE(fs::exists(tmp / "out")) << c.name;
  }
}

TEST(Item11_Messages, SceneThatIsASymlinkLoopOrFifo) {
  TempDir tmp;
  fs::create_symlink(tmp / "b.json", tmp / "a.json");
  fs::create_symlink(tmp / "a.json", tmp / "b.json");
  Exit e = run(tmp, {"run", (tmp / "a.json").string(), "-q", "--out", (tmp / "out").string()});
  EXPECT_EQ(e.rc, 2) << describe(e);
  EXPECT_TRUE(has(e.out, "too many levels of symbolic links")) << e.out;
  EXPECT_FALSE(has(e.out, "no such scene file")) << e.out;
  ASSERT_EQ(::mkfifo((tmp / "fifo.json").c_str(), 0644), 0);
  e = run(tmp, {"run", (tmp / "fifo.json").string(), "-q", "--out", (tmp / "out").string()}, 20);
  EXPECT_FALSE(e.hung) << describe(e);
  EXPECT_EQ(e.rc, 2) << describe(e);
  EXPECT_TRUE(has(e.out, "not a regular file (a FIFO)")) << e.out;
}

// a scene that takes a while to read and parse (valid JSON, about 55 MB; its description is
// not a string, so it would be rejected once read: exit 2, unless the signal comes first)
fs::path slow_scene(const TempDir& tmp) {
  const fs::path p = tmp / "slow.json";
  std::ofstream f(p, std::ios::binary);
  f << R"({"name": "slow", "description": [)";
  for (int k = 0; k < 3000000; ++k) f << (k ? "," : "") << "1.2345678901234567";
  f << "]}";
  return p;
}

TEST(Item3_Signals, TermDuringLoadEndsPromptlyWith130) {
  TempDir tmp;
  const fs::path scene = slow_scene(tmp);
  // how long the load takes without a signal
  const Exit plain = run(tmp, {"run", scene.string(), "-q", "--out", (tmp / "out").string()});
  ASSERT_EQ(plain.rc, 2) << describe(plain);
  if (plain.wall_s < 0.4) GTEST_SKIP() << "the load took " << plain.wall_s << " s: too fast to hit";
  for (int sig : {SIGTERM, SIGINT}) {
    const Child c = spawn({"run", scene.string(), "-q", "--out", (tmp / "out").string()},
                          tmp / "sig.txt");
    std::this_thread::sleep_for(std::chrono::duration<double>(plain.wall_s / 4));
    const auto sent = Clock::now();
    ::kill(c.pid, sig);
    const Exit e = wait_for(c, 30);
    const double after = std::chrono::duration<double>(Clock::now() - sent).count();
    EXPECT_EQ(e.rc, 130) << "signal " << sig << ": " << describe(e);
    EXPECT_LT(after, 0.5 + plain.wall_s / 2) << "signal " << sig << " took " << after << " s";
    EXPECT_FALSE(fs::exists(tmp / "out"));
  }
}

TEST(Item3_Signals, IntDuringSimulateKeepsACompleteSetWith130) {
  TempDir tmp;
  const fs::path out = tmp / "out";
  const Child c = spawn({"run", kFig7.string(), "-q", "--duration", "100000", "--out", out.string()},
                        tmp / "sim.txt");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(c.pid, SIGINT);
  const Exit e = wait_for(c, 30);
  EXPECT_EQ(e.rc, 130) << describe(e);
  EXPECT_LT(e.wall_s, 10);
  const auto set = run_set(out);
  ASSERT_EQ(set.size(), 4u) << describe(e);
  EXPECT_TRUE(has(set.at("metrics.json"), "\"completed\": false"));
}

#ifdef UAVSIM_TEST_RENDER
TEST(Item3_Signals, TermDuringRenderKeepsCompleteFramesWith130) {
  TempDir tmp;
  const fs::path out = tmp / "out";
  Exit e = run(tmp, {"run", kPair.string(), "-q", "--out", out.string()});
  ASSERT_EQ(e.rc, 0) << describe(e);
  const Child c = spawn({"render", "--replay", out.string(), "-q", "--width", "320", "--height",
                         "240", "--fps", "60"},
                        tmp / "render.txt");
  // until a few frames are written
  for (int k = 0; k < 400 && entries(out / "frames").size() < 4; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ::kill(c.pid, SIGTERM);
  e = wait_for(c, 30);
  EXPECT_EQ(e.rc, 130) << describe(e);
  EXPECT_TRUE(has(e.out, "interrupted")) << e.out;
  for (const std::string& name : entries(out / "frames")) {
    EXPECT_FALSE(has(name, ".tmp")) << "left a temporary: " << name;
    if (name.rfind("frame_", 0) != 0) continue;
    std::vector<unsigned char> img;
    unsigned w = 0, h = 0;
    EXPECT_EQ(lodepng::decode(img, w, h, (out / "frames" / name).string()), 0u) << name;
  }
}
#endif

// a signal at any moment of a run (load, simulate, the write and commit at the end) ends it with
// 130 (or 0 when it came after the work), leaving nothing or one complete set, never a part
TEST(Item3_Signals, AtAnyMomentNothingOrACompleteSet) {
  TempDir tmp;
  const fs::path scene = pair_scene(tmp, "A", 60);
  const Exit plain = run(tmp, {"run", scene.string(), "-q", "--out", (tmp / "plain").string()});
  ASSERT_EQ(plain.rc, 0) << describe(plain);
  for (int k = 0; k < 10; ++k) {
    const fs::path out = tmp / numbered("out", k);
    const Child c = spawn({"run", scene.string(), "-q", "--out", out.string()}, tmp / "any.txt");
    std::this_thread::sleep_for(std::chrono::duration<double>(plain.wall_s * k / 9.0));
    const int sig = k % 2 ? SIGTERM : SIGINT;
    ::kill(c.pid, sig);
    const Exit e = wait_for(c, 30);
    // before uavsim's code runs (the dynamic loader maps and relocates its libraries, about
    // 0.2 s), the signal's default action ends it: nothing written, the shell says 128 + N
    const bool before_main = e.signal == sig && !fs::exists(out);
    EXPECT_TRUE(e.rc == 130 || e.rc == 0 || before_main) << k << ": " << describe(e);
    const auto set = run_set(out);
    EXPECT_TRUE(set.empty() || set.size() == 4u) << k << ": " << set.size() << " run files";
    for (const std::string& name : entries(out))
      EXPECT_TRUE(name == ".uavsim.lock" || set.count(name)) << k << ": left " << name;
  }
}

// ---- item 4: output places are checked before the work ----

TEST(Item4_OutputsCheckedFirst, UnwritablePlacesExitTwoBeforeAnyWork) {
  TempDir tmp;
  write_text(tmp / "file", "keep");
  const std::string bad = (tmp / "file/sub").string();
  struct Case {
    std::vector<std::string> args;
    const char* flag;
  };
  const std::vector<Case> cases = {
      {{"check", kPair.string(), "-q", "--junit", bad + "/report.xml"}, "--junit"},
      {{"run", kPair.string(), "-q", "--out", bad}, "--out"},
      {{"sweep", kPair.string(), "-q", "--runs", "2", "--out", bad}, "--out"},
#ifdef UAVSIM_TEST_RENDER
      {{"render", kPair.string(), "-q", "--out", bad}, "--out"},
#endif
  };
  for (const Case& c : cases) {
    const Exit e = run(tmp, c.args);
    EXPECT_EQ(e.rc, 2) << c.args[0] << ": " << describe(e);
    EXPECT_TRUE(has(e.out, std::string(c.flag) + " " + bad)) << c.args[0] << ": " << e.out;
    EXPECT_FALSE(has(e.out, "passed")) << c.args[0] << " ran first: " << e.out;
    EXPECT_FALSE(has(e.out, "outputs")) << c.args[0] << " ran first: " << e.out;
    EXPECT_FALSE(has(e.out, "internal error")) << e.out;
  }
  EXPECT_EQ(read_text(tmp / "file"), "keep");
}

// ---- item 5: memory and time before a rejection ----

// Peak memory is a promise of the release build: under AddressSanitizer the shadow memory and
// the quarantine of freed blocks add hundreds of MB, so these bounds are not measured there
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
constexpr const char* kNoMemoryUnderSanitizers =
    "peak memory is measured in the release build only (ASan's shadow memory and quarantine)";

TEST(Item5_Memory, HugeSparseHeightmapRejectedFromItsHeader) {
  if (kSanitized) GTEST_SKIP() << kNoMemoryUnderSanitizers;
  TempDir tmp;
  const fs::path png = tmp / "huge.png";
  {
    std::ofstream f(png, std::ios::binary);
  }
  fs::resize_file(png, std::uintmax_t{1} << 30);  // sparse: costs no disk
  const Exit e = run(tmp, {"run", terrain_scene(tmp, png).string(), "-q", "--out",
                           (tmp / "out").string()});
  EXPECT_EQ(e.rc, 2) << describe(e);
  EXPECT_TRUE(has(e.out, "PNG")) << e.out;
  EXPECT_LT(e.maxrss_kb, 200 * 1024) << "peak " << e.maxrss_kb << " KB";
  EXPECT_LT(e.wall_s, 5);
}

TEST(Item5_Memory, HeaderDeclaringAHugeImageIsRejectedBeforeDecoding) {
  if (kSanitized) GTEST_SKIP() << kNoMemoryUnderSanitizers;
  TempDir tmp;
  // a real 64x64 PNG whose IHDR is edited to claim 60000x60000 (CRC fixed up)
  const fs::path png = tmp / "liar.png";
  grey8_png(png, 64, 64);
  std::vector<unsigned char> b;
  ASSERT_EQ(lodepng::load_file(b, png.string()), 0u);
  for (int k = 0; k < 2; ++k) {
    const unsigned v = 60000;
    b[16 + 4 * k] = 0;
    b[17 + 4 * k] = 0;
    b[18 + 4 * k] = static_cast<unsigned char>(v >> 8);
    b[19 + 4 * k] = static_cast<unsigned char>(v & 255);
  }
  lodepng_chunk_generate_crc(b.data() + 8);
  ASSERT_EQ(lodepng::save_file(b, png.string()), 0u);
  const Exit e = run(tmp, {"run", terrain_scene(tmp, png).string(), "-q", "--out",
                           (tmp / "out").string()});
  EXPECT_EQ(e.rc, 2) << describe(e);
  EXPECT_TRUE(has(e.out, "60000x60000")) << e.out;
  EXPECT_TRUE(has(e.out, "at most 4096")) << e.out;
  EXPECT_LT(e.maxrss_kb, 200 * 1024);
}

// a 60 MB scene of `{"KEY": [{}, {}, ...]}`
fs::path empty_objects_scene(const TempDir& tmp, const std::string& key) {
  const fs::path p = tmp / (key + ".json");
  std::ofstream f(p, std::ios::binary);
  f << "{\"" << key << "\": [";
  std::string chunk;
  for (int k = 0; k < 1 << 16; ++k) chunk += "{}, ";
  for (int k = 0; k < 60 * 4; ++k) f << chunk;  // 240 x 256 KB = 60 MB
  f << "{}]}";
  return p;
}

TEST(Item5_Memory, UnknownKeyAtTheStartOfAHugeSceneFailsFast) {
  TempDir tmp;
  const fs::path scene = empty_objects_scene(tmp, "zz");
  const std::uintmax_t size = fs::file_size(scene);
  const Exit e = run(tmp, {"run", scene.string(), "-q", "--out", (tmp / "out").string()});
  EXPECT_EQ(e.rc, 2) << describe(e);
  EXPECT_TRUE(has(e.out, "zz: unknown key")) << e.out;
  EXPECT_LT(static_cast<double>(e.maxrss_kb) * 1024, 4.0 * size + 64e6);
  EXPECT_LT(e.wall_s, 10);
}

TEST(Item5_Memory, HugeSceneUnderAKnownKeyStaysUnderFourTimesItsSize) {
  if (kSanitized) GTEST_SKIP() << kNoMemoryUnderSanitizers;
  TempDir tmp;
  for (const char* key : {"obstacles", "description", "expect"}) {
    const fs::path scene = empty_objects_scene(tmp, key);
    const std::uintmax_t size = fs::file_size(scene);
    const Exit e = run(tmp, {"run", scene.string(), "-q", "--out", (tmp / "out").string()});
    EXPECT_EQ(e.rc, 2) << key << ": " << describe(e);
    EXPECT_TRUE(has(e.out, "too large for a scene: its values would take more than")) << e.out;
    EXPECT_LT(static_cast<double>(e.maxrss_kb) * 1024, 4.0 * size + 64e6)
        << key << ": peak " << e.maxrss_kb << " KB for a " << size << "-byte scene";
    EXPECT_FALSE(fs::exists(tmp / "out"));
  }
}

// A 100 000-UAV scene (12 MB, kMaxUavs) is read within the same bound: each uavs[i] is kept
// packed once complete, and the start-overlap check is linear. The last UAV starts inside
// uavs[54321]'s sphere, so the run stops right after reading, at validation, naming the pair.
TEST(Item5_Memory, HundredThousandUavSceneIsReadUnderFourTimesItsSize) {
  if (kSanitized) GTEST_SKIP() << kNoMemoryUnderSanitizers;
  TempDir tmp;
  const fs::path scene = tmp / "swarm_100k.json";
  {
    std::ofstream f(scene, std::ios::binary);
    f << "{\"name\": \"swarm_100k\", \"duration_s\": 1, \"mission\": {\"cruise_speed_mps\": 160,"
         " \"loiter_radius_m\": 600}, \"uavs\": [\n";
    const int n = static_cast<int>(kMaxUavs), row = 317;
    auto pos = [&](int i) { return std::pair<int, int>{(i % row) * 600, (i / row) * 600}; };
    for (int i = 0; i < n; ++i) {
      auto [x, y] = pos(i);
      if (i == n - 1) std::tie(x, y) = pos(54321), x += 30;
      f << "{\"id\": \"u" << i << "\", \"position_m\": [" << x << ", " << y
        << ", 1000], \"yaw_deg\": " << (i * 37) % 360 - 180 << ", \"speed_mps\": 160, \"target_m\": ["
        << y << ", " << x << ", 1000]}" << (i + 1 < n ? ",\n" : "\n");
    }
    f << "]}\n";
  }
  const std::uintmax_t size = fs::file_size(scene);
  ASSERT_GT(size, 10'000'000u);
  const Exit e = run(tmp, {"run", scene.string(), "-q", "--out", (tmp / "out").string()});
  EXPECT_EQ(e.rc, 2) << describe(e);
  EXPECT_TRUE(has(e.out, "uavs[99999].position_m: starts 30 m from uavs[54321] ('u54321')")) << e.out;
  EXPECT_LT(static_cast<double>(e.maxrss_kb) * 1024, 4.0 * size + 64e6)
      << "peak " << e.maxrss_kb << " KB for a " << size << "-byte scene";
  EXPECT_FALSE(fs::exists(tmp / "out"));
}

// ---- item 6: two runs creating one new --out ----

TEST(Item6_ConcurrentCreate, AFolderAnotherRunJustMadeIsSuccess) {
  TempDir tmp;
  const fs::path scene = pair_scene(tmp, "A", 1);
  for (int k = 0; k < 20; ++k) {
    const fs::path out = tmp / numbered("t", k) / "a/b/out";
    const Child c1 = spawn({"run", scene.string(), "-q", "--out", out.string()}, tmp / "c1.txt");
    const Child c2 = spawn({"run", scene.string(), "-q", "--out", out.string()}, tmp / "c2.txt");
    const Exit e1 = wait_for(c1), e2 = wait_for(c2);
    EXPECT_EQ(e1.rc, 0) << describe(e1);
    EXPECT_EQ(e2.rc, 0) << describe(e2);
    EXPECT_FALSE(has(e1.out + e2.out, "cannot create directory")) << e1.out << e2.out;
    EXPECT_EQ(run_set(out).size(), 4u);
  }
}

// (held) many runs of two scenes into one existing folder: the result is one scene's set
TEST(Held_ConcurrentRuns, OneFolderHoldsOneRunsSet) {
  TempDir tmp;
  const fs::path a = pair_scene(tmp, "A", 5), b = pair_scene(tmp, "B", 10);
  const fs::path out = tmp / "out";
  std::vector<Child> kids;
  for (int k = 0; k < 8; ++k)
    kids.push_back(spawn({"run", (k % 2 ? a : b).string(), "-q", "--out", out.string()},
                         tmp / numbered("k", k, ".txt")));
  for (const Child& c : kids) {
    const Exit e = wait_for(c);
    EXPECT_EQ(e.rc, 0) << describe(e);
  }
  const auto set = run_set(out);
  ASSERT_EQ(set.size(), 4u);
  const bool is_a = has(set.at("run_scene.json"), "\"scene\": \"A\"");
  // the trajectory's length tells the scenes apart: 5 s or 10 s at 10 ticks a second
  const auto rows = std::count(set.at("trajectory.csv").begin(), set.at("trajectory.csv").end(), '\n');
  EXPECT_EQ(rows, 1 + 2 * (is_a ? 51 : 101)) << (is_a ? "A" : "B");
  EXPECT_EQ(has(set.at("metrics.json"), "\"scene\": \"A\""), is_a);
}

// (held) hostile output paths: spaces, quotes, a newline, a leading dash, unicode
TEST(Held_HostilePaths, OddOutputNamesWork) {
  TempDir tmp;
  for (const char* name : {"with space", "quote\"d'", "new\nline", "-dash", "\xc3\xa9t\xc3\xa9"}) {
    const fs::path out = tmp / name;
    const Exit e = run(tmp, {"run", pair_scene(tmp, "A", 1).string(), "-q", "--out", out.string()});
    EXPECT_EQ(e.rc, 0) << name << ": " << describe(e);
    EXPECT_EQ(run_set(out).size(), 4u) << name;
  }
}

// ---- item 7: every flag against the scene before simulating ----

#ifdef UAVSIM_TEST_RENDER
TEST(Item7_RenderFlags, FromBeyondTheRunWritesNothing) {
  TempDir tmp;
  const Exit e = run(tmp, {"render", kPair.string(), "-q", "--out", (tmp / "out").string(),
                           "--from", "1000"});
  EXPECT_EQ(e.rc, 2) << describe(e);
  EXPECT_TRUE(has(e.out, "--from")) << e.out;
  EXPECT_FALSE(fs::exists(tmp / "out")) << "wrote " << entries(tmp / "out").size() << " entries";
}
#endif

// ---- item 8: SIGKILL's leftovers are cleared by the next run ----

TEST(Item8_StaleTemps, KilledRunsLeftoversAreClearedByTheNext) {
  TempDir tmp;
  const fs::path out = tmp / "out";
  Exit e = run(tmp, {"run", kPair.string(), "-q", "--out", out.string()});
  ASSERT_EQ(e.rc, 0) << describe(e);
  // a run killed mid-simulation (its staging files are being written)
  const Child c = spawn({"run", kFig7.string(), "-q", "--duration", "100000", "--out", out.string()},
                        tmp / "kill.txt");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(c.pid, SIGKILL);
  wait_for(c);
  // and the older layouts' temporaries of a dead process
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const std::string d = std::to_string(dead);
  write_text(out / ("trajectory.csv.tmp." + d), std::string(1 << 20, 'x'));
  write_text(out / ("events.jsonl.tmp." + d), "x");
  write_text(out / ("metrics.json.tmp-" + d + "-0"), "x");
  // a live process's temporary is not ours to remove
  const std::string live = "trajectory.csv.tmp." + std::to_string(::getpid());
  write_text(out / live, "x");
  EXPECT_GT(entries(out).size(), 6u);
  e = run(tmp, {"run", kPair.string(), "-q", "--out", out.string()});
  ASSERT_EQ(e.rc, 0) << describe(e);
  std::vector<std::string> want = {".uavsim.lock", "events.jsonl", "metrics.json",
                                   "run_scene.json", "trajectory.csv", live};
  std::sort(want.begin(), want.end());
  std::vector<std::string> got = entries(out);
  got.erase(std::remove(got.begin(), got.end(), std::string(".uavsim.lock")), got.end());
  want.erase(std::remove(want.begin(), want.end(), std::string(".uavsim.lock")), want.end());
  EXPECT_EQ(got, want);
}

// ---- item 9: --seed takes what a scene file takes ----

TEST(Item9_Seed, RangeIsZeroToTwoToThe63MinusOne) {
  TempDir tmp;
  for (const char* bad : {"-1", "99999999999999999999999", "9223372036854775808", "1.5", "x"}) {
    const Exit e = run(tmp, {"run", kPair.string(), "-q", "--seed", bad, "--out",
                             (tmp / "out").string()});
    EXPECT_EQ(e.rc, 2) << bad << ": " << describe(e);
    EXPECT_TRUE(has(e.out, "--seed")) << bad << ": " << e.out;
    EXPECT_TRUE(has(e.out, "9223372036854775807")) << bad << ": " << e.out;
    EXPECT_FALSE(fs::exists(tmp / "out")) << bad;
  }
  const Exit e = run(tmp, {"run", kPair.string(), "-q", "--seed", "9223372036854775807", "--out",
                           (tmp / "out").string()});
  ASSERT_EQ(e.rc, 0) << describe(e);
  EXPECT_TRUE(has(read_text(tmp / "out/run_scene.json"), "9223372036854775807"));
}

// ---- item 10: a sweep that checked nothing did not pass ----

TEST(Item10_Sweep, EveryVariantInfeasibleExitsNonZeroAndSaysWhy) {
  TempDir tmp;
  json j = read_scene_json(kPair);
  j["sweep"]["min_start_separation_m"] = 100000;  // no variant can start this far apart
  write_text(tmp / "s.json", j.dump(1));
  const Exit e = run(tmp, {"sweep", (tmp / "s.json").string(), "-q", "--runs", "3", "--out",
                           (tmp / "out").string()});
  EXPECT_NE(e.rc, 0) << describe(e);
  EXPECT_TRUE(has(e.out, "infeasible")) << e.out;
  EXPECT_TRUE(has(e.out, "nothing was checked")) << e.out;
}

}  // namespace
}  // namespace uavsim::test
