// models/model.h: a kinematic model as one concept: its name, the command it takes each tick,
// how it steps, how it predicts a command held, and which commands are valid. The tick loop, the
// controllers, the recorder and the command line see models only through this header; a new model
// is a new source file in models/ and one row in the table in models/model.cpp.
//
// Models here:
//   paper      the direction-restricted fixed-wing model, eq. (1)-(6) (models/kinematics.h):
//              the command is a trend matrix f in {-1, 0, 1}^3
//   pointmass  the traditional point-mass model of the paper's Fig. 5 (models/pointmass.h):
//              the command is a velocity vector, bounded only in magnitude
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "models/airframe.h"
#include "models/primitives.h"
#include "models/kinematics.h"

namespace uavsim {

enum class ModelKind : std::uint8_t { kPaper, kPointMass };

// what a controller returns for one UAV and one tick: the field its model reads
struct Command {
  Trend f;                                                // paper: eq. (5)
  Eigen::Vector3d vel_mps = Eigen::Vector3d::Zero();      // pointmass: inertial frame
};

struct ModelInfo {
  ModelKind kind;
  const char* name;          // "paper", "pointmass" (scene key "model", --model)
  const char* description;   // one line
  const char* command;       // what the command is, for messages and docs
};

// every model, in a fixed order
std::span<const ModelInfo> models();
const ModelInfo& model_info(ModelKind m);
const char* model_name(ModelKind m);
bool parse_model(std::string_view s, ModelKind* out);
// "paper | pointmass", for messages
std::string model_names();

// Advances s by dt_s with command c held over the tick (dt_s > 0 and finite).
KinState model_step(ModelKind m, const Airframe& a, const KinState& s, const Command& c,
                    double dt_s);

// Empty when c is a valid command for model m, else what is wrong, naming the field and what is
// valid (e.g. "f_pitch is 2; each trend entry must be -1, 0 or 1").
std::string check_command(ModelKind m, const Command& c);

// The command that continues what s is doing: the guess for a teammate that has not decided yet.
// paper: f = (0, sign of the pitch rate, sign of the yaw rate); pointmass: the current velocity.
Command held_command(ModelKind m, const KinState& s);

// Positions after k * sample_dt_s, k = 1 .. out.size(), with c held from s: the model's own
// prediction of a command held (paper: one step of sample_dt_s from the last sample;
// pointmass: the straight line, each sample in closed form).
void predict_positions(ModelKind m, const Airframe& a, const KinState& s, const Command& c,
                       double sample_dt_s, std::span<Eigen::Vector3d> out);

// The rates (rad/s) command c applies over a tick from s, as recorded: for the paper model the
// commanded rates of eq. (4); for the point-mass model the effective attitude change / dt.
void command_rates(ModelKind m, const Airframe& a, const KinState& s, const Command& c,
                   double dt_s, double* pitch_rate_rps, double* yaw_rate_rps);

// The trend to record for c (zero for models without one).
Trend recorded_trend(ModelKind m, const Command& c);

// A model prepared for one airframe and one tick length: the tick loop's integrator. For the
// paper model it uses the tabulated closed form of models/primitives.h (the model's exact
// solution to rounding: within 1e-9 m of step() per tick, tested), about a sixth of step()'s
// cost; other models step directly.
class ModelStepper {
 public:
  // sample_dt_s: the spacing of predict()'s samples
  ModelStepper(ModelKind m, const Airframe& a, double dt_s, double sample_dt_s);
  ~ModelStepper();
  ModelStepper(ModelStepper&&) noexcept;
  ModelStepper& operator=(ModelStepper&&) noexcept;
  const Airframe& airframe() const { return a_; }
  // the state after dt_s with c held from s; *half_pos_m gets the position after dt_s / 2
  // (ph: s's attitude phasors when the caller has them, PrimitiveTable::phasors(s.pitch_rad,
  // s.yaw_rad) bit for bit; null: taken here. Read by the paper model only.)
  KinState step(const KinState& s, const Command& c, Eigen::Vector3d* half_pos_m,
                const PrimitiveTable::Phasors* ph = nullptr) const;
  // predict_positions() with the tables: positions after k * sample_dt_s, k = 1 .. out.size()
  void predict(const KinState& s, const Command& c, std::span<Eigen::Vector3d> out,
               const PrimitiveTable::Phasors* ph = nullptr) const;

 private:
  ModelKind m_;
  Airframe a_;
  double dt_, sample_dt_;
  std::unique_ptr<class PrimitiveTable> table_, samples_;  // paper model: ticks, predictions
};

}  // namespace uavsim
