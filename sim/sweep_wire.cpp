#include "sim/sweep_wire.h"

#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>

namespace uavsim {

namespace {

// A tripwire for the rule in sim/sweep_wire.h (every field travels): on the one ABI these sizes
// were taken on, a field added to these structs changes their size and stops the build here.
// Add the field to put()/get_metrics() (and bump kMagic), then update the size.
#if defined(__x86_64__) && defined(__GLIBCXX__) && !defined(_GLIBCXX_DEBUG)
static_assert(sizeof(Metrics) == 240, "Metrics changed: carry the new field in sweep_wire.cpp");
static_assert(sizeof(UavMetrics) == 280, "UavMetrics changed: carry the new field here");
static_assert(sizeof(SweepRun) == 336, "SweepRun changed: carry the new field here");
static_assert(sizeof(ExpectResult) == 136, "ExpectResult changed: carry the new field here");
#endif

constexpr std::string_view kMagic = "uavsim-sweep-runs/4\n";

class Out {
 public:
  void u64(std::uint64_t v) {
    for (int b = 0; b < 8; ++b) s_ += static_cast<char>((v >> (8 * b)) & 0xff);
  }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    u64(bits);
  }
  void flag(bool v) { s_ += static_cast<char>(v ? 1 : 0); }
  void str(const std::string& v) {
    u64(v.size());
    s_ += v;
  }
  void opt(const std::optional<double>& v) {
    flag(v.has_value());
    if (v) f64(*v);
  }
  void raw(std::string_view v) { s_ += v; }
  std::string take() { return std::move(s_); }

 private:
  std::string s_;
};

class In {
 public:
  explicit In(std::string_view s) : s_(s) {}
  std::uint64_t u64() {
    need(8);
    std::uint64_t v = 0;
    for (int b = 0; b < 8; ++b)
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(s_[p_ + b])) << (8 * b);
    p_ += 8;
    return v;
  }
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  int i32() { return static_cast<int>(i64()); }
  double f64() {
    const std::uint64_t bits = u64();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  bool flag() {
    need(1);
    const char c = s_[p_++];
    if (c != 0 && c != 1) throw std::runtime_error("sweep runs: corrupt flag byte");
    return c == 1;
  }
  std::string str() {
    const std::uint64_t n = u64();
    need(n);
    std::string v(s_.substr(p_, n));
    p_ += n;
    return v;
  }
  std::optional<double> opt() {
    if (!flag()) return std::nullopt;
    return f64();
  }
  std::uint64_t count() {  // a length that must fit in what is left (one byte per element at least)
    const std::uint64_t n = u64();
    if (n > s_.size() - p_) throw std::runtime_error("sweep runs: corrupt element count");
    return n;
  }
  void expect(std::string_view magic) {
    need(magic.size());
    if (s_.substr(p_, magic.size()) != magic)
      throw std::runtime_error("sweep runs: not a uavsim sweep record (or another version)");
    p_ += magic.size();
  }
  bool done() const { return p_ == s_.size(); }

 private:
  void need(std::uint64_t n) const {
    if (n > s_.size() - p_) throw std::runtime_error("sweep runs: truncated record");
  }
  std::string_view s_;
  std::size_t p_ = 0;
};

void put(Out& o, const Metrics& m) {
  o.i64(m.ticks);
  o.f64(m.sim_time_s);
  o.f64(m.wall_time_s);
  o.flag(m.completed);
  o.str(m.stop_reason);
  o.f64(m.min_separation_m);
  o.i64(m.min_separation_pair.first);
  o.i64(m.min_separation_pair.second);
  o.f64(m.min_separation_time_s);
  o.i64(m.collisions);
  o.i64(m.terrain_collisions);
  o.i64(m.obstacle_collisions);
  o.f64(m.min_terrain_clearance_m);
  o.i64(m.constraint_violations);
  o.i64(m.numerical_faults);
  o.opt(m.assembly_time_s);
  o.f64(m.formation_error_sq_sum);
  o.i64(m.formation_error_samples);
  o.f64(m.formation_error_max_m);
  o.opt(m.reassembly_time_s);
  o.u64(m.per_uav.size());
  for (const UavMetrics& u : m.per_uav) {
    o.f64(u.path_length_m);
    o.opt(u.arrival_time_s);
    o.f64(u.max_yaw_rate_rps);
    o.f64(u.max_pitch_rate_rps);
    o.f64(u.max_speed_mps);
    o.f64(u.min_speed_mps);
    o.f64(u.min_separation_m);
    o.i64(u.pitch_reversals);
    o.i64(u.yaw_reversals);
    for (std::size_t p = 0; p < kPhaseCount; ++p) {
      o.i64(u.phase_ticks[p]);
      o.i64(u.phase_pitch_reversals[p]);
      o.i64(u.phase_yaw_reversals[p]);
    }
    o.f64(u.max_altitude_error_m);
    o.f64(u.max_loiter_altitude_error_m);
    o.flag(u.lost);
    o.f64(u.max_above_slot_m);
    o.flag(u.holding_altitude);
    o.f64(u.held_altitude_m);
    o.i64(u.last_f_pitch);
    o.i64(u.last_f_yaw);
  }
  o.str(m.trajectory_hash);
}

Metrics get_metrics(In& in) {
  Metrics m;
  m.ticks = in.i64();
  m.sim_time_s = in.f64();
  m.wall_time_s = in.f64();
  m.completed = in.flag();
  m.stop_reason = in.str();
  m.min_separation_m = in.f64();
  m.min_separation_pair.first = in.i32();
  m.min_separation_pair.second = in.i32();
  m.min_separation_time_s = in.f64();
  m.collisions = in.i32();
  m.terrain_collisions = in.i32();
  m.obstacle_collisions = in.i32();
  m.min_terrain_clearance_m = in.f64();
  m.constraint_violations = in.i64();
  m.numerical_faults = in.i32();
  m.assembly_time_s = in.opt();
  m.formation_error_sq_sum = in.f64();
  m.formation_error_samples = in.i64();
  m.formation_error_max_m = in.f64();
  m.reassembly_time_s = in.opt();
  m.per_uav.resize(in.count());
  for (UavMetrics& u : m.per_uav) {
    u.path_length_m = in.f64();
    u.arrival_time_s = in.opt();
    u.max_yaw_rate_rps = in.f64();
    u.max_pitch_rate_rps = in.f64();
    u.max_speed_mps = in.f64();
    u.min_speed_mps = in.f64();
    u.min_separation_m = in.f64();
    u.pitch_reversals = in.i64();
    u.yaw_reversals = in.i64();
    for (std::size_t p = 0; p < kPhaseCount; ++p) {
      u.phase_ticks[p] = in.i64();
      u.phase_pitch_reversals[p] = in.i64();
      u.phase_yaw_reversals[p] = in.i64();
    }
    u.max_altitude_error_m = in.f64();
    u.max_loiter_altitude_error_m = in.f64();
    u.lost = in.flag();
    u.max_above_slot_m = in.f64();
    u.holding_altitude = in.flag();
    u.held_altitude_m = in.f64();
    u.last_f_pitch = static_cast<std::int8_t>(in.i64());
    u.last_f_yaw = static_cast<std::int8_t>(in.i64());
  }
  m.trajectory_hash = in.str();
  return m;
}

}  // namespace

std::string encode_sweep_runs(const std::vector<SweepRun>& runs) {
  Out o;
  o.raw(kMagic);
  o.u64(runs.size());
  for (const SweepRun& r : runs) {
    o.i64(r.index);
    o.u64(r.seed);
    o.flag(r.feasible);
    o.str(r.skip_reason);
    o.flag(r.done);
    put(o, r.metrics);
    o.u64(r.rows.size());
    for (const ExpectResult& e : r.rows) {
      o.str(e.figure);
      o.str(e.expected);
      o.str(e.measured);
      o.str(e.where);
      o.flag(e.pass);
    }
    o.flag(r.pass);
  }
  return o.take();
}

std::vector<SweepRun> decode_sweep_runs(std::string_view bytes) {
  In in(bytes);
  in.expect(kMagic);
  std::vector<SweepRun> runs(in.count());
  for (SweepRun& r : runs) {
    r.index = in.i32();
    r.seed = in.u64();
    r.feasible = in.flag();
    r.skip_reason = in.str();
    r.done = in.flag();
    r.metrics = get_metrics(in);
    r.rows.resize(in.count());
    for (ExpectResult& e : r.rows) {
      e.figure = in.str();
      e.expected = in.str();
      e.measured = in.str();
      e.where = in.str();
      e.pass = in.flag();
    }
    r.pass = in.flag();
  }
  if (!in.done()) throw std::runtime_error("sweep runs: trailing bytes after the last run");
  return runs;
}

}  // namespace uavsim
