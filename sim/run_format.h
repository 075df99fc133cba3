// sim/run_format.h: the run directory, one home for the schema of every file in it.
//
//   trajectory.csv   one row per UAV per recorded tick: trajectory_columns(), in that order; the
//                    uav column holds the UAV's id (csv_field: quoted when needed), rows are
//                    ordered by tick, then by scene index
//   trajectory.h5    the same table in HDF5 (--trajectory hdf5): group /trajectory holds one
//                    1-D dataset per column, every one as long as the table, each with a
//                    "units" attribute: t_s float64, uav_index int32 (the ids are the root
//                    dataset /uav_ids, UTF-8 strings), x_m .. yaw_rate_rps float64, f_l f_pitch
//                    f_yaw int8, target_x_m .. target_z_m float64, phase uint8 (an index into the
//                    root attribute phase_names); root attributes format = "uavsim-trajectory/1"
//                    and record_every. Chunked, shuffled and deflated; the values are the CSV's.
//   events.jsonl     one Event per line: {"t_s": ..., "type": ..., ...its fields}
//   run_scene.json   the resolved scene: written from a Scene (run_scene_json), read back as the
//                    scene part of a RunData (load_run); the renderer and plots read only this
//   metrics.json     what the run measured (sim/metrics.h writes it; load_run keeps it as JSON)
//
// The writer (RunWriter) stages every file of a run in a hidden folder inside the output
// directory and moves the set into place only when the run is complete, under a lock, so the
// directory holds either the previous complete set or the new one: never a mix, never a partial
// file (see the README's "Reliability"). The reader (load_run) refuses malformed files with an
// InputError naming the file and the line or key. Nothing here knows about Bullet or the tick loop.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "models/kinematics.h"
#include "planner/geometry.h"
#include "planner/mission.h"
#include "sim/heightmap.h"
#include "sim/errors.h"

namespace uavsim {

struct Scene;

// ---- trajectory.csv ----

struct TrajectoryColumn {
  const char* name;  // CSV header field
  const char* unit;  // "m", "rad", "m/s", "rad/s", "s", "" (ids, trends, phases)
};
// the columns of trajectory.csv (and of trajectory.h5's table), in order
std::span<const TrajectoryColumn> trajectory_columns();
// the CSV header line, ending in '\n'
const std::string& trajectory_csv_header();
inline constexpr std::size_t kTrajectoryColumnCount = 17;

// how a run's trajectory is written (--trajectory)
enum class TrajectoryFormat : std::uint8_t { kCsv, kHdf5, kNone };
const char* trajectory_format_name(TrajectoryFormat f);
bool parse_trajectory_format(std::string_view s, TrajectoryFormat* out);

// One UAV at one recorded tick: the state at t_s and the command chosen at it, whose rates apply
// over [t_s, t_s + dt] (inertial frame: x east, y north, z up).
struct TrajectorySample {
  Eigen::Vector3d pos_m = Eigen::Vector3d::Zero();
  double pitch_rad = 0, yaw_rad = 0, speed_mps = 0;
  double pitch_rate_rps = 0, yaw_rate_rps = 0;  // commanded (effective, for the point-mass model)
  Trend f;                                      // zero for the point-mass model
  Eigen::Vector3d target_m = Eigen::Vector3d::Zero();
  Phase phase = Phase::kAssemble;
};

// ---- the trajectory hash ----
//
// The determinism hash of a run is over the state bytes of every tick, not over a file's text
// (Box2D's b2Hash over transforms): output formatting, --record-every and --trajectory can change
// without touching it, and a run read back from trajectory.csv (whose numbers round-trip exactly)
// hashes to the same value. Per tick: fold(h, bits(t_s)), then for each UAV in scene order
// fold(h, uav_word), where uav_word folds, from kHashSeed, the bits of x, y, z, pitch, yaw,
// speed, pitch rate, yaw rate, target x, y, z and one word packing (f_l, f_pitch, f_yaw, phase).
// fold(h, w) = ((h ^ w) * 0x100000001b3) ^ (that >> 29): FNV-1a's step on 64-bit words, with an
// xorshift so high bits reach low ones. Printed as "state64:<16 hex digits>".
inline constexpr std::uint64_t kHashSeed = 0xcbf29ce484222325ull;
inline std::uint64_t hash_fold(std::uint64_t h, std::uint64_t w) {
  h = (h ^ w) * 0x100000001b3ull;
  return h ^ (h >> 29);
}
std::uint64_t hash_word(double v);  // the bits of v
std::uint64_t hash_uav(const Eigen::Vector3d& pos_m, double pitch_rad, double yaw_rad,
                       double speed_mps, double pitch_rate_rps, double yaw_rate_rps, Trend f,
                       const Eigen::Vector3d& target_m, Phase phase);
inline std::uint64_t hash_uav(const TrajectorySample& r) {
  return hash_uav(r.pos_m, r.pitch_rad, r.yaw_rad, r.speed_mps, r.pitch_rate_rps,
                  r.yaw_rate_rps, r.f, r.target_m, r.phase);
}
// "state64:0123456789abcdef"
std::string hash_text(std::uint64_t h);

// `text` as one CSV field: as is, or in double quotes (quotes doubled) when it holds a comma, a
// quote or a line break (RFC 4180)
std::string csv_field(const std::string& text);

// Appends one tick's rows: `uav_field[i]` is UAV i's text in the uav column (already quoted per
// RFC 4180 where needed). Numbers in shortest round-trip form, so they read back exactly.
void append_csv_rows(double t_s, std::span<const std::string> uav_field,
                     std::span<const TrajectorySample> rows, std::string& out);

// ---- events.jsonl ----

// A run event: collisions, phase changes, arrivals, warnings ... (the README lists the types).
struct Event {
  double t_s = 0;
  std::string type;
  nlohmann::json data;  // the event's other fields (an object)
};
// one line of events.jsonl, ending in '\n'
std::string event_line(const Event& e);

// ---- run_scene.json ----

nlohmann::json run_scene_json(const Scene& scene);
// run_scene_json(scene).dump(2) + "\n", byte for byte, without the whole tree (dump_with_array)
std::string run_scene_json_text(const Scene& scene);

// The text `top` would dump(2) to with top[key] = [e_0, ..., e_{n-1}], byte for byte, made one
// element at a time: element(i, e) sets e to e_i (e is reused: assigning into its keys spares
// their allocation). A per-UAV array of 100 000 entries never exists as a tree (as one,
// metrics.json and run_scene.json took about 4 s to build, print and free at 100 000 UAVs, and
// 300 MB at the peak). top[key] must be null: the array is printed in its place.
std::string dump_with_array(const nlohmann::json& top, const std::string& key, std::size_t n,
                            const std::function<void(std::size_t, nlohmann::json&)>& element);

// ---- reading a run directory ----

struct RunUav {
  std::string id;
  std::size_t index = 0;
  int priority_rank = 0;
  std::string role;  // "leader", "wingman" or "independent" (no formation)
  bool leader = false;
  std::array<unsigned char, 3> rgb{};  // from "color" ("#rrggbb")
  double collision_radius_m = 0;       // > 0
  double speed_min_mps = 0, speed_max_mps = 0;
  double pitch_rate_max_rps = 0, yaw_rate_max_rps = 0, pitch_limit_rad = 0;
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> target_m;
};

struct RunTerrain {
  double ground_z_m = 0;               // flat ground (no heightmap)
  std::optional<Heightmap> heightmap;  // decoded by the simulator's own decoder
  std::filesystem::path heightmap_file;
  double min_z_m() const;  // lowest terrain point
};

// a collision episode, from events.jsonl: a UAV pair (or a UAV and terrain / an obstacle) in
// contact from t_begin_s until its collision_end event (or the run's end)
struct CollisionEpisode {
  enum class Kind : std::uint8_t { kUav, kTerrain, kObstacle } kind = Kind::kUav;
  int uav_a = -1, uav_b = -1;  // scene indices; uav_b only for kUav
  int obstacle = -1;
  double t_begin_s = 0, t_end_s = 0;
};

// a whole run, as files on disk describe it
struct RunData {
  std::filesystem::path dir;
  // from run_scene.json
  std::string scene_name;
  double dt_s = 0, duration_s = 0;
  std::vector<RunUav> uavs;
  std::vector<Eigen::Vector3d> waypoints_m;
  std::optional<Eigen::Vector3d> disperse_point_m;
  double loiter_radius_m = 600, arrival_radius_m = 300;
  RunTerrain terrain;
  std::vector<Obstacle> obstacles;
  nlohmann::json scene_json;  // the file as read
  // from trajectory.csv: per recorded tick, one sample per UAV (samples[tick * uav_count() + i])
  std::vector<double> t_s;
  std::vector<TrajectorySample> samples;
  // from events.jsonl (empty when the file is absent) and metrics.json (null when absent)
  std::vector<Event> events;
  std::vector<CollisionEpisode> collisions;
  nlohmann::json metrics;

  std::size_t uav_count() const { return uavs.size(); }
  std::size_t tick_count() const { return t_s.size(); }
  const TrajectorySample& at(std::size_t tick, std::size_t uav) const {
    return samples[tick * uavs.size() + uav];
  }
  double t_begin_s() const { return t_s.front(); }
  double t_end_s() const { return t_s.back(); }
};

// Every UAV at time t_s, linearly interpolated between the two enclosing ticks (clamped to the
// run's span): the one interpolation of recorded runs. Angles take the short way round; phase,
// trend and target come from the earlier tick.
void sample_at(const RunData& run, double t_s, std::vector<TrajectorySample>& out);

// Reads DIR/run_scene.json, DIR/trajectory.csv (or trajectory.h5), and DIR/events.jsonl and
// DIR/metrics.json when present. Throws InputError naming the file and the line or key on any
// malformed input; a file that is there but not a regular file (a FIFO, a device, a symlink
// loop) is refused before it is opened (sim/input_file.h).
RunData load_run(const std::filesystem::path& dir);

// A run directory's files in memory (what load_run reads from disk; the fuzz target's entry).
// Without trajectory_csv, DIR/trajectory.h5 is read from disk.
struct RunFiles {
  std::filesystem::path dir;  // names the files in messages; RunData::dir
  std::string run_scene_json;
  std::optional<std::string> trajectory_csv, events_jsonl, metrics_json;
};
RunData parse_run(const RunFiles& files);

// The scene part of a RunData for a scene in memory (what its run_scene.json would give), for
// recording a run straight into memory (the Python bindings, tests).
RunData run_data_for(const Scene& scene);

// (Re)builds run.collisions from run.events (load_run does this itself).
void index_collisions(RunData& run);

// The trajectory hash of a recorded run; equal to the simulator's when every tick was recorded.
std::uint64_t trajectory_hash(const RunData& run);

// ---- writing a run directory ----

// Stages a run's files and commits them as a set (see the top of this file).
//   RunWriter w(dir);              // checks DIR, creates it if needed, opens the staging folder
//   w.append_trajectory(bytes);    // while the run goes
//   w.append_event(e);
//   w.commit(run_scene, metrics);  // their JSON texts: writes them, then moves the set in place
// Destroyed without commit(): the staging folder is removed, DIR is left as it was (and removed
// if this writer created it and it is empty).
class RunWriter {
 public:
  struct Options {
    bool force = false;  // write into a non-empty directory that holds no uavsim run
    TrajectoryFormat trajectory = TrajectoryFormat::kCsv;
    int record_every = 1;  // recorded in trajectory.h5's attributes (the recorder picks ticks)
  };
  // Throws InputError (naming `flag` and DIR) when DIR is a file, cannot be created or written,
  // or holds files that are not a uavsim run (unless force).
  explicit RunWriter(const std::filesystem::path& dir, const Options& opts,
                     const std::string& flag = "--out");
  explicit RunWriter(const std::filesystem::path& dir) : RunWriter(dir, Options{}) {}
  ~RunWriter();
  RunWriter(const RunWriter&) = delete;
  RunWriter& operator=(const RunWriter&) = delete;

  const std::filesystem::path& dir() const { return dir_; }
  // one recorded tick: every UAV's sample, `ids` their ids in scene order
  void append_tick(double t_s, std::span<const std::string> ids,
                   std::span<const TrajectorySample> rows);
  void append_event(const Event& e);
  // Writes run_scene.json and metrics.json into the staging folder, then moves all four files
  // into DIR (metrics.json last) and removes what an earlier run there had derived from its own
  // data (frames/, plots/, video.mp4, video.gif, view.html), returning their names. Throws
  // std::runtime_error naming DIR/<file> and the OS's reason (e.g. no space left on device);
  // DIR then still holds the previous set.
  // The two are the files' texts (run_scene_json_text, Metrics::to_json_text).
  std::vector<std::string> commit(std::string_view run_scene, std::string_view metrics);

 private:
  void open();     // the constructor's work (it cleans up when this throws)
  void discard();  // removes the staging folder and the folders this writer created
  void write_staged(const char* name, std::string_view bytes);
  void flush_csv();
  Options opts_;
  std::filesystem::path dir_, staging_;
  std::filesystem::path created_top_;  // the topmost folder this writer created
  std::string flag_;
  bool created_dir_ = false;
  std::FILE* csv_ = nullptr;
  std::FILE* events_ = nullptr;
  std::string csv_buf_;                      // formatted rows not yet written
  std::vector<std::string> csv_ids_;         // each UAV's uav-column text
  std::vector<std::string> ids_;
  std::unique_ptr<class H5TrajectoryWriter> h5_;
  bool committed_ = false;
};

}  // namespace uavsim
