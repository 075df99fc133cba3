// sim/render/render.h: the public entry point: render a run directory to a numbered PNG sequence.
//
//   uavsim::render::RenderOptions opts;            // 640x480, 10 fps, overview camera
//   opts.stop = &g_stop;                           // set from a SIGINT handler
//   auto stats = uavsim::render::render_run(dir, opts, [](std::size_t done, std::size_t total)
//   {...});
//
// Errors in the run directory or the options throw InputError (CLI: print what(), exit 2).
#pragma once

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "sim/run_format.h"

namespace uavsim::render {

struct RenderOptions {
  int width = 640;   // pixels, 16..8192 (--width)
  int height = 480;  // pixels, 16..8192 (--height)
  double fps = 10;   // frames per simulated second, finite, 0 < fps <= 1000 (--fps)
  // "overview" (perspective, keeps every UAV in view, smoothed framing), "chase" (behind and
  // above the lead plane), "top" (orthographic plan view, fixed over the run), "orbit" (circles
  // the formation centroid once a minute of simulated time)  (--camera)
  std::string camera = "overview";
  std::optional<double> from_s;  // first frame time, s; default: first tick (--from)
  std::optional<double> to_s;    // last frame time, s; default: last tick; from < to (--to)
  double trail_s = 20;           // trail length, s of simulated time, finite, >= 0 (--trail)
  bool spheres = false;  // translucent collision spheres of radius collision_radius_m (--spheres)
  int encoder_threads =
      2;              // PNG encoder threads, 0..64; 0 encodes on the calling thread (--encoders)
  int png_level = 2;  // zlib level 1..9 (speed versus size)
  // polled once per frame; when it becomes true, rendering stops after the frames in flight are
  // written (complete PNGs only) and stats.interrupted is set. may be null.
  std::atomic<bool>* stop = nullptr;
  std::filesystem::path out_dir;  // default: RUN_DIR/frames (--out with --replay)
  // replace frames in out_dir that another run's render left, or render into a folder holding
  // other files (--force); without it check_frames_dir refuses both
  bool force = false;
  std::filesystem::path font_path = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
};

struct RenderStats {
  std::size_t frames = 0;        // PNGs written
  std::size_t frames_total = 0;  // frames the time range asked for
  double wall_s = 0;             // wall-clock time of render_run
  double fps = 0;                // frames / wall_s
  double render_s = 0;           // time the calling thread spent drawing
  bool interrupted = false;      // stopped by opts.stop
};

// called on the calling thread with (frames written, frames total), at least once at the end
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

// checks the options that do not depend on the run; throws InputError naming the flag and
// the valid range (e.g. "--width: must be an integer in 16..8192, got 9")
void validate_options(const RenderOptions& opts);

// frame times from..to every 1/fps s: floor((to - from) * fps) + 1 frames (a D-second run at F
// fps gives D*F+1); a one-tick run gives one frame. throws InputError if from/to fall
// outside the run or from >= to.
std::vector<double> frame_times(const RunData& run, const RenderOptions& opts);
// the same for a run spanning [t_begin_s, t_end_s] (a scene not yet simulated: [0, duration])
std::vector<double> frame_times(double t_begin_s, double t_end_s, const RenderOptions& opts);

// where the frames of run_dir go: opts.out_dir, or RUN_DIR/frames
std::filesystem::path frames_dir(const std::filesystem::path& run_dir, const RenderOptions& opts);
// the file in a frames folder that names the run its frames show
inline constexpr const char* kFramesMarker = ".uavsim-frames.json";
// Refuses (InputError naming --out) a frames folder that is a file, holds files other than
// frames, or holds the frames of another run (its marker names another run directory, or there
// is none), unless opts.force. RUN_DIR/frames is always the run's own to replace.
void check_frames_dir(const std::filesystem::path& run_dir, const RenderOptions& opts);

// renders every frame time to OUT/frame_%05d.png (OUT = frames_dir(), created if needed and
// checked by check_frames_dir; stale frame_*.png there are removed first, and OUT/.uavsim-frames.json
// records which run they show). drawing happens on the calling thread, PNG encoding on
// opts.encoder_threads threads; each PNG is written to a temp name and renamed. A full disk
// throws OutputError naming the frame.
RenderStats render_run(const std::filesystem::path& run_dir, const RenderOptions& opts,
                       ProgressFn progress = {});
// the same for a run already in memory
RenderStats render_run(const RunData& run, const RenderOptions& opts, ProgressFn progress = {});

}  // namespace uavsim::render
