// sim/sweep_wire.h: sweep runs survive the trip between MPI ranks exactly, and broken bytes are
// refused; sweep shares (run k on rank k mod P) merge into the one-process sweep.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "helpers.h"
#include "sim/sweep_wire.h"

namespace uavsim::test {
namespace {

const fs::path kFig7 = kSourceDir / "scenes/paper_fig7.json";

TEST(SweepWire, RunsRoundTripExactly) {
  Scene s = load_scene(kFig7, duration(12.0));
  // some variants infeasible, so skip reasons travel too: demand the median of the 6 variants'
  // closest start distances
  std::vector<double> closest;
  for (int k = 0; k < 6; ++k) {
    const Scene v = make_variant(s, variant_seed(9, static_cast<std::uint64_t>(k)));
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < v.uavs.size(); ++i)
      for (std::size_t j = i + 1; j < v.uavs.size(); ++j)
        d = std::min(d, (v.uavs[i].initial.pos_m - v.uavs[j].initial.pos_m).norm());
    closest.push_back(d);
  }
  std::sort(closest.begin(), closest.end());
  s.sweep->min_start_separation_m = 0.5 * (closest[2] + closest[3]);
  SweepResult r = run_sweep(s, 6, 9, 2, nullptr, {}, 1);
  ASSERT_EQ(r.runs.size(), 6u);
  int skipped = 0;
  for (const SweepRun& x : r.runs) skipped += !x.feasible;
  ASSERT_GT(skipped, 0) << "no infeasible variant to carry";
  ASSERT_LT(skipped, 6);
  // the awkward values: infinities, NaN bits, an empty optional, a failing row
  r.runs[0].metrics.min_terrain_clearance_m = std::numeric_limits<double>::infinity();
  r.runs[0].metrics.wall_time_s = -0.0;
  r.runs[0].rows.push_back({"made_up", ">= 1", "0", "t=1 s, a-b", false});

  const std::string bytes = encode_sweep_runs(r.runs);
  const std::vector<SweepRun> back = decode_sweep_runs(bytes);
  ASSERT_EQ(back.size(), r.runs.size());
  for (std::size_t k = 0; k < back.size(); ++k) {
    SCOPED_TRACE(k);
    const SweepRun &a = r.runs[k], &b = back[k];
    EXPECT_EQ(a.index, b.index);
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.feasible, b.feasible);
    EXPECT_EQ(a.skip_reason, b.skip_reason);
    EXPECT_EQ(a.done, b.done);
    EXPECT_EQ(a.pass, b.pass);
    EXPECT_EQ(a.metrics.to_json(s).dump(), b.metrics.to_json(s).dump());
    EXPECT_EQ(a.metrics.wall_time_s, b.metrics.wall_time_s);
    EXPECT_EQ(std::signbit(a.metrics.wall_time_s), std::signbit(b.metrics.wall_time_s));
    EXPECT_EQ(a.metrics.min_terrain_clearance_m, b.metrics.min_terrain_clearance_m);
    ASSERT_EQ(a.rows.size(), b.rows.size());
    for (std::size_t i = 0; i < a.rows.size(); ++i) {
      EXPECT_EQ(a.rows[i].figure, b.rows[i].figure);
      EXPECT_EQ(a.rows[i].expected, b.rows[i].expected);
      EXPECT_EQ(a.rows[i].measured, b.rows[i].measured);
      EXPECT_EQ(a.rows[i].where, b.rows[i].where);
      EXPECT_EQ(a.rows[i].pass, b.rows[i].pass);
    }
  }
  SweepResult again = r;
  again.runs = back;
  EXPECT_EQ(sweep_json(r).dump(2), sweep_json(again).dump(2));
  EXPECT_EQ(sweep_csv(r), sweep_csv(again));
  EXPECT_EQ(encode_sweep_runs(back), bytes) << "encoding is a function of the runs";
}

TEST(SweepWire, BrokenBytesAreRefused) {
  Scene s = load_scene(kFig7, duration(2.0));
  const std::string bytes = encode_sweep_runs(run_sweep(s, 2, 1, 1, nullptr, {}, 1).runs);
  EXPECT_EQ(decode_sweep_runs(encode_sweep_runs({})).size(), 0u);
  for (std::size_t cut : {std::size_t{0}, std::size_t{5}, bytes.size() / 2, bytes.size() - 1})
    EXPECT_THROW(decode_sweep_runs(std::string_view(bytes).substr(0, cut)), std::runtime_error)
        << cut;
  EXPECT_THROW(decode_sweep_runs(bytes + "x"), std::runtime_error);
  std::string foreign = bytes;
  foreign[0] = 'X';
  EXPECT_THROW(decode_sweep_runs(foreign), std::runtime_error);
}

TEST(SweepShares, RoundRobinSharesMergeIntoTheWholeSweep) {
  const Scene s = load_scene(kFig7, duration(8.0));
  const SweepResult whole = run_sweep(s, 7, 3, 1, nullptr, {}, 1);
  for (int p : {1, 2, 3, 8}) {
    std::vector<SweepResult> shares;
    std::size_t runs = 0;
    for (int r = 0; r < p; ++r) {
      shares.push_back(run_sweep_share(s, 7, 3, 2, SweepShare{r, p}, nullptr, {}, 1));
      for (const SweepRun& x : shares.back().runs) EXPECT_EQ(x.index % p, r);
      runs += shares.back().runs.size();
    }
    EXPECT_EQ(runs, 7u) << p << " ranks";
    // shares arrive in any order
    std::reverse(shares.begin(), shares.end());
    const SweepResult merged = merge_sweep_shares(std::move(shares));
    EXPECT_EQ(sweep_json(merged).dump(2), sweep_json(whole).dump(2)) << p << " ranks";
  }
}

}  // namespace
}  // namespace uavsim::test
