// models/primitives.h against the model itself: every trend from random states (speeds and
// pitches on and off their bounds), sample by sample, is step() to within 1e-8 m.
#include "models/primitives.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace uavsim {
namespace {

TEST(Primitives, SamplesAndTickAreTheModelsOwnStepsToRounding) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  int cuts[4] = {0, 0, 0, 0};  // intervals meeting no bound, speed's, pitch's, both
  for (int trial = 0; trial < 300; ++trial) {
    Airframe a;
    if (trial % 3 == 1) {  // another airframe: faster rates, other limits
      a.yaw_rate_max_rps = 0.9;
      a.pitch_rate_max_rps = 0.3;
      a.speed_min_mps = 60;
      a.speed_max_mps = 250;
      a.pitch_limit_rad = 0.6;
    }
    const double sample_dt = trial % 2 ? 0.5 : 0.25, dt = trial % 4 < 2 ? 0.1 : 0.05;
    const PrimitiveTable table(a, sample_dt, dt);
    KinState s;
    s.pos_m = {1e4 * (u(rng) - 0.5), 1e4 * (u(rng) - 0.5), 2000 * u(rng)};
    s.yaw_rad = wrap_angle(7 * u(rng));
    // on the bounds a third of the time
    s.speed_mps = trial % 3 == 0 ? (u(rng) < 0.5 ? a.speed_min_mps : a.speed_max_mps)
                                 : a.speed_min_mps + (a.speed_max_mps - a.speed_min_mps) * u(rng);
    s.pitch_rad = trial % 5 == 0 ? (u(rng) < 0.5 ? -a.pitch_limit_rad : a.pitch_limit_rad)
                                 : a.pitch_limit_rad * (2 * u(rng) - 1);
    const auto ph = PrimitiveTable::phasors(s.pitch_rad, s.yaw_rad);
    for (const Trend& f : all_trends()) {
      Eigen::Vector3d got[49];
      double end_pitch = 0, end_yaw = 0;
      table.samples(s, ph, f, 48, got, &end_pitch, &end_yaw);
      KinState k = s;
      for (int i = 1; i <= 48; ++i) {
        // which bound this interval meets strictly inside it (each kind is its own code path)
        const bool speed_cut =
            (f.f_l > 0 && k.speed_mps < a.speed_max_mps &&
             k.speed_mps + a.accel_up_mps2 * sample_dt > a.speed_max_mps) ||
            (f.f_l < 0 && k.speed_mps > a.speed_min_mps &&
             k.speed_mps - a.accel_down_mps2 * sample_dt < a.speed_min_mps);
        const bool pitch_cut =
            (f.f_pitch > 0 && k.pitch_rad < a.pitch_limit_rad &&
             k.pitch_rad + a.pitch_rate_max_rps * sample_dt > a.pitch_limit_rad) ||
            (f.f_pitch < 0 && k.pitch_rad > -a.pitch_limit_rad &&
             k.pitch_rad - a.pitch_rate_max_rps * sample_dt < -a.pitch_limit_rad);
        cuts[speed_cut + 2 * pitch_cut] += 1;
        k = step(a, k, f, sample_dt);
        ASSERT_LT((got[i] - k.pos_m).norm(), 1e-8) << "trial " << trial << " sample " << i;
      }
      EXPECT_NEAR(end_pitch, k.pitch_rad, 1e-9);
      EXPECT_NEAR(wrap_angle(end_yaw - k.yaw_rad), 0, 1e-9);
      Eigen::Vector3d vel;
      const KinState t = table.tick(s, ph, f, &vel);
      const KinState want = step(a, s, f, dt);
      ASSERT_LT((t.pos_m - want.pos_m).norm(), 1e-9) << "trial " << trial;
      EXPECT_NEAR(t.speed_mps, want.speed_mps, 1e-9);
      EXPECT_NEAR(t.pitch_rad, want.pitch_rad, 1e-12);
      EXPECT_NEAR(wrap_angle(t.yaw_rad - want.yaw_rad), 0, 1e-12);
      // tick() in parts (the planner's attraction pass): the bound test is the OR of the speed
      // entry's and the pitch entry's, and off a bound the closed position and the fan's
      // direction at the end speed are tick()'s position and velocity, bit for bit
      PrimitiveTable::TickFan fan;
      table.tick_fan(ph, fan);
      const bool bound_inside =
          (f.f_l > 0 && s.speed_mps + a.accel_up_mps2 * dt > a.speed_max_mps) ||
          (f.f_l < 0 && s.speed_mps - a.accel_down_mps2 * dt < a.speed_min_mps) ||
          (f.f_pitch > 0 && s.pitch_rad + a.pitch_rate_max_rps * dt > a.pitch_limit_rad) ||
          (f.f_pitch < 0 && s.pitch_rad - a.pitch_rate_max_rps * dt < -a.pitch_limit_rad);
      ASSERT_EQ(table.tick_meets_bound(s, f), bound_inside) << "trial " << trial;
      ASSERT_EQ(table.tick_meets_bound(s, f), table.tick_meets_bound(s, Trend{f.f_l, 0, 0}) ||
                                                  table.tick_meets_bound(s, Trend{0, f.f_pitch, 0}));
      // the nine closed positions of f_l at once, in lanes: each closed_tick_position's bits
      PrimitiveTable::FanRows nine;
      table.closed_tick_positions(s, ph, f.f_l, nine);
      // and written at an offset into longer rows (the planner's 27 trends), the same bits
      PrimitiveTable::Rows<21> at9;
      table.closed_tick_positions(s, ph, f.f_l, at9, 9);
      for (std::size_t q = 0; q < PrimitiveTable::kFanPadded; ++q) ASSERT_EQ(at9.at(9 + q), nine.at(q));
      ASSERT_EQ(nine.at(static_cast<std::size_t>(PrimitiveTable::fan_index(f))),
                table.closed_tick_position(s, ph, f))
          << "trial " << trial;
      // the padding repeats the last of the nine, in both rows
      for (std::size_t q = 9; q < PrimitiveTable::kFanPadded; ++q) {
        ASSERT_EQ(nine.at(q), nine.at(8));
        ASSERT_EQ(fan.dir.at(q), fan.dir.at(8));
        ASSERT_EQ(fan.head_x[q], fan.head_x[8]);
        ASSERT_EQ(fan.head_y[q], fan.head_y[8]);
      }
      if (!bound_inside) {
        EXPECT_EQ(table.closed_tick_position(s, ph, f), t.pos_m) << "trial " << trial;
        const Eigen::Vector3d dir = fan.dir.at(static_cast<std::size_t>(PrimitiveTable::fan_index(f)));
        EXPECT_NEAR(dir.norm(), 1.0, 1e-12);
        EXPECT_EQ(table.tick_end_speed(s, f) * dir, vel) << "trial " << trial;
        EXPECT_EQ(table.tick_end_speed(s, f), t.speed_mps);
        // the fan's end heading: the end yaw's cosine and sine (the planner's level velocity)
        const auto q = static_cast<std::size_t>(PrimitiveTable::fan_index(f));
        EXPECT_NEAR(fan.head_x[q], std::cos(t.yaw_rad), 1e-14) << "trial " << trial;
        EXPECT_NEAR(fan.head_y[q], std::sin(t.yaw_rad), 1e-14) << "trial " << trial;
      }
      EXPECT_LT((vel - want.speed_mps * heading_vector(want.pitch_rad, want.yaw_rad)).norm(), 1e-9);
    }
  }
  // every kind of interval was exercised, many times
  for (int c : cuts) EXPECT_GT(c, 50);
}

}  // namespace
}  // namespace uavsim
