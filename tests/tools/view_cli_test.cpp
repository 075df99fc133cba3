// `uavsim view` through the real binary: the page holds the run's data (decoded back here and
// compared with trajectory.csv), decimation keeps the last tick and the size budget, and bad
// input (no run, a missing or truncated trajectory.csv) is exit 2 with nothing written.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "sim/run_format.h"
#include "tests/test_support.h"
#include "tools/view_pack.h"

namespace {

namespace fs = std::filesystem;
using uavsim::cli::base64;
using uavsim::test::CmdResult;
using uavsim::test::read_text;
using uavsim::test::run_merged;
using uavsim::test::TempDir;
using uavsim::test::write_text;
const std::string kBin = UAVSIM_BINARY_DIR;
const std::string kSrc = UAVSIM_SOURCE_DIR;

std::vector<unsigned char> unbase64(const std::string& s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : (c == '/' ? 63 : -1);
  };
  std::vector<unsigned char> out;
  unsigned acc = 0;
  int bits = 0;
  for (char c : s) {
    const int v = val(c);
    if (v < 0) break;
    acc = (acc << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((acc >> bits) & 255));
    }
  }
  return out;
}

template <class T>
std::vector<T> decode(const nlohmann::json& d, const char* key) {
  const auto bytes = unbase64(d.at(key).get<std::string>());
  std::vector<T> v(bytes.size() / sizeof(T));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
  return v;
}

nlohmann::json page_data(const std::string& html) {
  const std::string open = "<script id=\"uavsim-data\" type=\"application/json\">";
  const auto a = html.find(open);
  EXPECT_NE(a, std::string::npos);
  const auto b = html.find("</script>", a);
  return nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
}

TEST(ViewPack, Base64MatchesRfc4648) {
  EXPECT_EQ(base64("", 0), "");
  EXPECT_EQ(base64("f", 1), "Zg==");
  EXPECT_EQ(base64("fo", 2), "Zm8=");
  EXPECT_EQ(base64("foo", 3), "Zm9v");
  EXPECT_EQ(base64("foobar", 6), "Zm9vYmFy");
}

TEST(ViewCli, ThePageHoldsTheRunAndDecimationKeepsTheLastTick) {
  if (!UAVSIM_VIEWER_BUILT) GTEST_SKIP() << "this build has no viewer bundle (UAVSIM_VIEWER=OFF)";
  const TempDir dir;
  const fs::path run = dir / "run";
  ASSERT_EQ(run_merged(kBin + "/uavsim run " + kSrc +
                       "/scenes/paper_fig7.json -q --duration 30 --out " + run.string() + " --view")
                .rc,
            0);
  ASSERT_TRUE(fs::exists(run / "view.html")) << "run --view writes RUN/view.html";
  const uavsim::RunData csv = uavsim::load_run(run);
  for (int every : {1, 7}) {
    const fs::path html = run / ("page" + std::to_string(every) + ".html");
    const CmdResult r = run_merged(kBin + "/uavsim view " + run.string() + " -q --every " +
                                   std::to_string(every) + " --out " + html.string());
    ASSERT_EQ(r.rc, 0) << r.out;
    const std::string page = read_text(html);
    EXPECT_EQ(page.find("<!--UAVSIM_"), std::string::npos) << "every placeholder replaced";
    const nlohmann::json d = page_data(page);
    EXPECT_EQ(d["format"], "uavsim-view/1");
    const std::size_t n = d["n"].get<std::size_t>();
    ASSERT_EQ(n, csv.uav_count());
    const auto t = decode<double>(d, "t_s");
    const auto pos = decode<float>(d, "pos_m");
    const std::size_t M = t.size();
    const std::size_t last = csv.tick_count() - 1, e = static_cast<std::size_t>(every);
    EXPECT_EQ(M, last / e + 1 + (last % e != 0 ? 1 : 0)) << "every " << every;
    EXPECT_EQ(t.front(), csv.t_s.front());
    EXPECT_EQ(t.back(), csv.t_s.back()) << "the last tick is always kept";
    ASSERT_EQ(pos.size(), M * n * 3);
    const auto origin = d["origin_m"];
    for (std::size_t m = 0; m < M; ++m) {
      const std::size_t k = std::min<std::size_t>(m * every, csv.tick_count() - 1);
      ASSERT_EQ(t[m], csv.t_s[k]);
      for (std::size_t i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a)
          ASSERT_NEAR(pos[(m * n + i) * 3 + a] + origin[a].get<double>(), csv.at(k, i).pos_m[a], 0.01);
    }
    // nearest teammate: checked by brute force at one sample
    const auto nd = decode<float>(d, "nearest_m");
    const auto ni = decode<std::int32_t>(d, "nearest_idx");
    const std::size_t m = M / 2, k = std::min<std::size_t>(m * every, csv.tick_count() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      double best = 1e300;
      int who = -1;
      for (std::size_t j = 0; j < n; ++j)
        if (j != i && (csv.at(k, i).pos_m - csv.at(k, j).pos_m).norm() < best) {
          best = (csv.at(k, i).pos_m - csv.at(k, j).pos_m).norm();
          who = static_cast<int>(j);
        }
      EXPECT_NEAR(nd[m * n + i], best, 1e-3 * best);
      EXPECT_EQ(ni[m * n + i], who);
    }
  }
}

TEST(ViewCli, BadInputIsExitTwoNamingTheFileWithNothingWritten) {
  const TempDir dir;
  const fs::path& base = dir.path;
  // no run at all
  CmdResult r = run_merged(kBin + "/uavsim view " + (base / "nothing").string());
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("uavsim: error:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("nothing"), std::string::npos) << r.out;
  // a run whose trajectory.csv is missing, then truncated mid-row
  const fs::path run = base / "run";
  ASSERT_EQ(run_merged(kBin + "/uavsim run " + kSrc +
                       "/scenes/paper_fig4_swap.json -q --duration 5 --out " + run.string())
                .rc,
            0);
  const std::string csv = read_text(run / "trajectory.csv");
  fs::remove(run / "trajectory.csv");
  r = run_merged(kBin + "/uavsim view " + run.string());
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("trajectory.csv"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(run / "view.html"));
  write_text(run / "trajectory.csv", csv.substr(0, csv.size() / 2));
  r = run_merged(kBin + "/uavsim view " + run.string());
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("trajectory.csv: line"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(run / "view.html"));
  // an output place that cannot be written: refused before anything is read
  r = run_merged(kBin + "/uavsim view " + run.string() + " --out " +
                 (base / "no/such/dir/v.html").string());
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("--out"), std::string::npos) << r.out;
  r = run_merged(kBin + "/uavsim view " + run.string() + " --max-mb 0");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("--max-mb"), std::string::npos) << r.out;
}

}  // namespace
