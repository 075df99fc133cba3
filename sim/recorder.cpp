#include "sim/recorder.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace uavsim {

void fill_samples(const SimState& s, std::vector<TrajectorySample>& out) {
  out.resize(s.uav.size());
  for (std::size_t i = 0; i < s.uav.size(); ++i) {
    const KinState& k = s.uav[i];
    TrajectorySample& r = out[i];
    r.pos_m = k.pos_m;
    r.pitch_rad = k.pitch_rad;
    r.yaw_rad = k.yaw_rad;
    r.speed_mps = k.speed_mps;
    r.pitch_rate_rps = s.cmd_pitch_rate_rps[i];
    r.yaw_rate_rps = s.cmd_yaw_rate_rps[i];
    r.f = s.trend[i];
    r.target_m = s.target[i].pos_m;
    r.phase = s.mission.phase[i];
  }
}

RunRecorder::RunRecorder(const std::filesystem::path& dir, const RunWriter::Options& opts)
    : writer_(dir, opts),
      every_(opts.record_every),
      trajectory_(opts.trajectory != TrajectoryFormat::kNone) {}

void RunRecorder::on_tick(const Scene& scene, const SimState& s) {
  if (!trajectory_) return;  // --trajectory none: no row is written, none is gathered
  if (ids_.empty())
    for (const UavSpec& u : scene.uavs) ids_.push_back(u.id);
  fill_samples(s, rows_);
  if (s.tick % every_ == 0) {
    writer_.append_tick(s.t_s, ids_, rows_);
    pending_ = false;
  } else {
    pending_ = true;  // kept in rows_ until the next recorded tick replaces it
    pending_t_s_ = s.t_s;
  }
}

void RunRecorder::on_event(const Event& e) { writer_.append_event(e); }

std::vector<std::string> RunRecorder::commit(const Scene& scene, Metrics& m) {
  // the run's last state is always in the file, whatever --record-every
  if (pending_) writer_.append_tick(pending_t_s_, ids_, rows_);
  return writer_.commit(run_scene_json_text(scene), m.to_json_text(scene));
}

MemoryRecorder::MemoryRecorder(const Scene& scene, int every)
    : run_(run_data_for(scene)), every_(std::max(every, 1)) {}

void MemoryRecorder::on_tick(const Scene&, const SimState& s) {
  if (seen_++ % every_ != 0) return;
  fill_samples(s, rows_);
  run_.t_s.push_back(s.t_s);
  run_.samples.insert(run_.samples.end(), rows_.begin(), rows_.end());
  dirty_ = true;
}

void MemoryRecorder::on_event(const Event& e) {
  run_.events.push_back(e);
  dirty_ = true;
}

const RunData& MemoryRecorder::run() {
  if (dirty_) index_collisions(run_);
  dirty_ = false;
  return run_;
}

}  // namespace uavsim
