// sim/recorder.h: run outputs. trajectory.csv rows (shortest round-trip numbers), the trajectory
// hash, events.jsonl, metrics.json and run_scene.json, all written atomically: to temporary
// names first, renamed into place only when the run has finished.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "sim/atomic_file.h"
#include "sim/sim.h"

namespace uavsim {

inline constexpr char kTrajectoryHeader[] =
    "t_s,uav,x_m,y_m,z_m,pitch_rad,yaw_rad,speed_mps,pitch_rate_rps,yaw_rate_rps,f_l,f_pitch,"
    "f_yaw,target_x_m,target_y_m,target_z_m,phase\n";

// FNV-1a, 64 bit: the determinism hash of trajectory.csv
struct Fnv1a {
  std::uint64_t h = 0xcbf29ce484222325ull;
  void update(const char* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i)
      h = (h ^ static_cast<unsigned char>(p[i])) * 0x100000001b3ull;
  }
  std::string hex() const;
};

// appends one tick's rows to `out`
void format_rows(const Scene& scene, const SimState& s, std::string& out);

// Formats and hashes the trajectory without writing it (headless runs).
class HashObserver : public TickObserver {
 public:
  HashObserver();
  void on_tick(const Scene& scene, const SimState& s) override;
  void on_event(const Event&) override {}
  std::string hash() const { return fnv_.hex(); }

 private:
  std::string buf_;
  Fnv1a fnv_;
};

// Writes DIR/trajectory.csv, events.jsonl, metrics.json and run_scene.json.
class RunRecorder : public TickObserver {
 public:
  // Creates DIR if needed and opens temporary files in it. Throws InputError when DIR is a file
  // or cannot be written (nothing is left behind then).
  explicit RunRecorder(const std::filesystem::path& dir);
  ~RunRecorder() override;  // removes temporaries if commit() was not reached

  void on_tick(const Scene& scene, const SimState& s) override;
  void on_event(const Event& e) override;
  std::string hash() const { return fnv_.hex(); }

  // Flushes everything and renames the files into place; `m` gets the trajectory hash.
  void commit(const Scene& scene, Metrics& m);

 private:
  void flush();
  std::filesystem::path dir_;
  bool created_dir_ = false;
  std::filesystem::path csv_tmp_, events_tmp_;
  std::FILE* csv_ = nullptr;
  std::FILE* events_ = nullptr;
  std::string buf_;
  Fnv1a fnv_;
  bool committed_ = false;
};

// the resolved scene as the renderer and the plot tool read it (run_scene.json)
nlohmann::json run_scene_json(const Scene& scene);

}  // namespace uavsim
