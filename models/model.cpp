#include "models/model.h"

#include <algorithm>
#include <cmath>

#include "models/demand.h"
#include "models/pointmass.h"
#include "models/primitives.h"

namespace uavsim {

namespace {

// ---- paper model (eq. 1-6) ----

KinState paper_step(const Airframe& a, const KinState& s, const Command& c, double dt) {
  return step(a, s, c.f, dt);
}

std::string paper_check(const Command& c) {
  const struct {
    const char* name;
    int v;
  } entries[] = {{"f_l", c.f.f_l}, {"f_pitch", c.f.f_pitch}, {"f_yaw", c.f.f_yaw}};
  for (const auto& e : entries)
    if (e.v < -1 || e.v > 1)
      return std::string(e.name) + " is " + std::to_string(e.v) +
             "; each trend entry must be -1, 0 or 1 (eq. 5)";
  return {};
}

Command paper_held(const KinState& s) {
  auto sgn = [](double x) -> std::int8_t { return x > 0 ? 1 : (x < 0 ? -1 : 0); };
  Command c;
  c.f = Trend{0, sgn(s.pitch_rate_rps), sgn(s.yaw_rate_rps)};
  return c;
}

void paper_rates(const Airframe& a, const KinState&, const Command& c, double, double* pr,
                 double* yr) {
  *pr = pitch_rate_of(a, c.f);  // eq. (4)
  *yr = yaw_rate_of(a, c.f);
}

Trend paper_trend(const Command& c) { return c.f; }

// ---- point-mass model (Fig. 5) ----

KinState pm_step(const Airframe& a, const KinState& s, const Command& c, double dt) {
  return step_pointmass(a, s, c.vel_mps, dt);
}

std::string pm_check(const Command& c) {
  const char* axis[] = {"vel_mps[0] (x)", "vel_mps[1] (y)", "vel_mps[2] (z)"};
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(c.vel_mps[k]))
      return std::string(axis[k]) + " is not finite; a velocity command must be finite (m/s)";
  return {};
}

Command pm_held(const KinState& s) {
  Command c;
  c.vel_mps = s.speed_mps * heading_vector(s.pitch_rad, s.yaw_rad);
  return c;
}

void pm_rates(const Airframe& a, const KinState& s, const Command& c, double dt, double* pr,
              double* yr) {
  const KinState nx = step_pointmass(a, s, c.vel_mps, dt);
  *pr = nx.pitch_rate_rps;
  *yr = nx.yaw_rate_rps;
}

Trend pm_trend(const Command&) { return Trend{}; }

// a held velocity is a straight line: each sample in closed form, no accumulated round-off
void pm_predict(const Airframe& a, const KinState& s, const Command& c, double dt,
                std::span<Eigen::Vector3d> out) {
  const Eigen::Vector3d v = clamp_velocity(a, s, c.vel_mps);
  for (std::size_t k = 0; k < out.size(); ++k)
    out[k] = s.pos_m + v * (static_cast<double>(k + 1) * dt);
}

// the paper model is integrated sample by sample, as the tick loop integrates it
void paper_predict(const Airframe& a, const KinState& s, const Command& c, double dt,
                   std::span<Eigen::Vector3d> out) {
  KinState sk = s;
  for (Eigen::Vector3d& p : out) {
    sk = step(a, sk, c.f, dt);
    p = sk.pos_m;
  }
}

struct ModelOps {
  ModelInfo info;
  KinState (*step)(const Airframe&, const KinState&, const Command&, double);
  std::string (*check)(const Command&);
  Command (*held)(const KinState&);
  void (*rates)(const Airframe&, const KinState&, const Command&, double, double*, double*);
  Trend (*trend)(const Command&);
  void (*predict)(const Airframe&, const KinState&, const Command&, double,
                  std::span<Eigen::Vector3d>);
};

// the one table of models: a new model is a row here (and its own source file)
const ModelOps kModels[] = {
    {{ModelKind::kPaper, "paper",
      "the paper's direction-restricted fixed-wing model, eq. (1)-(6): rates of +-a or 0, speed "
      "ramps at a_l",
      "a trend matrix f = (f_l, f_pitch, f_yaw), each -1, 0 or 1"},
     paper_step, paper_check, paper_held, paper_rates, paper_trend, paper_predict},
    {{ModelKind::kPointMass, "pointmass",
      "the traditional point-mass model (Fig. 5): any velocity of magnitude within the speed "
      "range, at once",
      "a velocity vector (m/s, inertial frame), clamped to the speed range"},
     pm_step, pm_check, pm_held, pm_rates, pm_trend, pm_predict},
};

const ModelOps& ops(ModelKind m) {
  for (const ModelOps& o : kModels)
    if (o.info.kind == m) return o;
  UAVSIM_DEMAND(false && "unknown ModelKind");
  return kModels[0];
}

}  // namespace

std::span<const ModelInfo> models() {
  static const auto infos = [] {
    std::vector<ModelInfo> v;
    for (const ModelOps& o : kModels) v.push_back(o.info);
    return v;
  }();
  return infos;
}

const ModelInfo& model_info(ModelKind m) { return ops(m).info; }
const char* model_name(ModelKind m) { return ops(m).info.name; }

bool parse_model(std::string_view s, ModelKind* out) {
  for (const ModelOps& o : kModels) {
    if (s == o.info.name) {
      *out = o.info.kind;
      return true;
    }
  }
  return false;
}

std::string model_names() {
  std::string s;
  for (const ModelOps& o : kModels) s += (s.empty() ? "" : " | ") + std::string(o.info.name);
  return s;
}

KinState model_step(ModelKind m, const Airframe& a, const KinState& s, const Command& c,
                    double dt_s) {
  UAVSIM_DEMAND(dt_s > 0 && std::isfinite(dt_s));
  return ops(m).step(a, s, c, dt_s);
}

std::string check_command(ModelKind m, const Command& c) { return ops(m).check(c); }

Command held_command(ModelKind m, const KinState& s) { return ops(m).held(s); }

void predict_positions(ModelKind m, const Airframe& a, const KinState& s, const Command& c,
                       double sample_dt_s, std::span<Eigen::Vector3d> out) {
  UAVSIM_DEMAND(sample_dt_s > 0 && std::isfinite(sample_dt_s));
  ops(m).predict(a, s, c, sample_dt_s, out);
}

void command_rates(ModelKind m, const Airframe& a, const KinState& s, const Command& c,
                   double dt_s, double* pitch_rate_rps, double* yaw_rate_rps) {
  ops(m).rates(a, s, c, dt_s, pitch_rate_rps, yaw_rate_rps);
}

Trend recorded_trend(ModelKind m, const Command& c) { return ops(m).trend(c); }

ModelStepper::ModelStepper(ModelKind m, const Airframe& a, double dt_s, double sample_dt_s)
    : m_(m), a_(a), dt_(dt_s), sample_dt_(sample_dt_s) {
  UAVSIM_DEMAND(dt_s > 0 && std::isfinite(dt_s) && sample_dt_s > 0 && std::isfinite(sample_dt_s));
  if (m == ModelKind::kPaper) {
    table_ = std::make_unique<PrimitiveTable>(a, 0.5 * dt_s, dt_s);
    samples_ = std::make_unique<PrimitiveTable>(a, sample_dt_s, dt_s);
  }
}
ModelStepper::~ModelStepper() = default;
ModelStepper::ModelStepper(ModelStepper&&) noexcept = default;
ModelStepper& ModelStepper::operator=(ModelStepper&&) noexcept = default;

KinState ModelStepper::step(const KinState& s, const Command& c, Eigen::Vector3d* half,
                           const PrimitiveTable::Phasors* given) const {
  if (!table_) {
    if (half) *half = model_step(m_, a_, s, c, 0.5 * dt_).pos_m;
    return model_step(m_, a_, s, c, dt_);
  }
  // one set of attitude phasors for both
  const PrimitiveTable::Phasors ph = given ? *given : PrimitiveTable::phasors(s.pitch_rad, s.yaw_rad);
  if (half) {
    Eigen::Vector3d p[2];
    table_->samples(s, ph, c.f, 1, p, nullptr, nullptr);
    *half = p[1];
  }
  return table_->tick(s, ph, c.f, nullptr);
}

void ModelStepper::predict(const KinState& s, const Command& c, std::span<Eigen::Vector3d> out,
                           const PrimitiveTable::Phasors* given) const {
  if (!samples_ || out.empty()) {
    predict_positions(m_, a_, s, c, sample_dt_, out);
    return;
  }
  // samples() writes p[1 .. n]
  constexpr std::size_t kMax = 256;
  UAVSIM_DEMAND(out.size() < kMax);
  Eigen::Vector3d p[kMax];
  samples_->samples(s, given ? *given : PrimitiveTable::phasors(s.pitch_rad, s.yaw_rad), c.f,
                    static_cast<int>(out.size()), p, nullptr, nullptr);
  std::copy(p + 1, p + 1 + out.size(), out.begin());
}

}  // namespace uavsim
