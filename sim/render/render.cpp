// sim/render/render.cpp: option checks and the frame sequencer (draw on the calling thread,
// encode and write PNGs on a small pool, so drawing and encoding overlap).
#include "sim/render/render.h"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "sim/atomic_file.h"
#include "sim/input_file.h"
#include "sim/interrupt.h"
#include "sim/render/camera.h"
#include "sim/render/frame_renderer.h"
#include "sim/render/image.h"

namespace uavsim::render {
namespace {

namespace fs = std::filesystem;

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// a bounded hand-off between the drawing thread and the encoders. images are recycled through
// `free_` so no frame allocates after the first few.
struct Pipeline {
  std::mutex mu;
  std::condition_variable cv;
  std::deque<std::pair<std::size_t, Image>> todo;
  std::vector<Image> free_;
  std::size_t done = 0;
  bool closing = false;
  std::exception_ptr error;
};

// the output directory, created and cleared of an earlier render's frames (and temp files) so a
// shorter render never leaves stale frames for make-video to pick up
fs::path frame_path(const fs::path& out, std::size_t k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%05zu.png", k);
  return out / buf;
}

// an encoder thread: takes frames from pl.todo until closing, writes each PNG, recycles the image;
// the first error is kept in pl.error
void encode_frames(Pipeline& pl, const fs::path& out, int level) {
  while (true) {
    std::pair<std::size_t, Image> job;
    {
      std::unique_lock lk(pl.mu);
      pl.cv.wait(lk, [&] { return !pl.todo.empty() || pl.closing; });
      if (pl.todo.empty()) return;
      job = std::move(pl.todo.front());
      pl.todo.pop_front();
    }
    try {
      write_file_atomic(frame_path(out, job.first), encode_png(job.second, level));
    } catch (...) {
      std::lock_guard lk(pl.mu);
      if (!pl.error) pl.error = std::current_exception();
    }
    std::lock_guard lk(pl.mu);
    ++pl.done;
    pl.free_.push_back(std::move(job.second));
    pl.cv.notify_all();
  }
}

// the encoder threads of one render; close() lets them drain the queue and joins them (also on
// unwinding)
class EncoderPool {
 public:
  EncoderPool(Pipeline& pl, std::size_t nthreads, const fs::path& out, int level) : pl_(pl) {
    for (std::size_t i = 0; i < nthreads; ++i)
      pool_.emplace_back([&pl, out, level] { encode_frames(pl, out, level); });
  }
  ~EncoderPool() { close(); }
  EncoderPool(const EncoderPool&) = delete;
  EncoderPool& operator=(const EncoderPool&) = delete;
  void close() {
    {
      std::lock_guard lk(pl_.mu);
      pl_.closing = true;
    }
    pl_.cv.notify_all();
    for (auto& t : pool_) t.join();
    pool_.clear();
  }

 private:
  Pipeline& pl_;
  std::vector<std::thread> pool_;
};

// draws every frame on the calling thread and hands it to the encoders (or, with no encoder
// threads, encodes it here); stops early on opts.stop or an encoder's error. returns the time spent
// drawing.
double draw_frames(FrameRenderer& renderer, const std::vector<double>& times,
                   const RenderOptions& opts, const fs::path& out, Pipeline& pl,
                   const ProgressFn& progress, RenderStats& st) {
  const bool inline_encode = opts.encoder_threads == 0;
  double render_s = 0;
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (opts.stop && opts.stop->load()) {
      st.interrupted = true;
      break;
    }
    Image img;
    std::size_t done_now;
    {
      // wait for a free buffer (bounded memory; the encoders are the bottleneck otherwise)
      std::unique_lock lk(pl.mu);
      pl.cv.wait(lk, [&] { return !pl.free_.empty() || pl.error; });
      if (pl.error) break;
      img = std::move(pl.free_.back());
      pl.free_.pop_back();
    }
    const auto r0 = std::chrono::steady_clock::now();
    renderer.render(times[k], img);
    render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
    if (inline_encode) {
      write_file_atomic(frame_path(out, k), encode_png(img, opts.png_level));
      std::lock_guard lk(pl.mu);
      ++pl.done;
      pl.free_.push_back(std::move(img));
      done_now = pl.done;
    } else {
      std::lock_guard lk(pl.mu);
      pl.todo.emplace_back(k, std::move(img));
      done_now = pl.done;
      pl.cv.notify_all();
    }
    if (progress) progress(done_now, times.size());
  }
  return render_s;
}

}  // namespace

void validate_options(const RenderOptions& o) {
  if (o.width < 16 || o.width > 8192) {
    throw InputError("--width: must be an integer in 16..8192, got " + std::to_string(o.width));
  }
  if (o.height < 16 || o.height > 8192) {
    throw InputError("--height: must be an integer in 16..8192, got " + std::to_string(o.height));
  }
  if (!std::isfinite(o.fps) || !(o.fps > 0) || o.fps > 1000) {
    throw InputError("--fps: must be a finite number in (0, 1000], got " + num(o.fps));
  }
  if (!parse_camera(o.camera)) {
    throw InputError("--camera: must be one of overview, chase, top, orbit, got \"" + o.camera +
                     "\"");
  }
  if (!std::isfinite(o.trail_s) || o.trail_s < 0) {
    throw InputError("--trail: must be a finite number >= 0 (seconds), got " + num(o.trail_s));
  }
  if (o.from_s && !std::isfinite(*o.from_s))
    throw InputError("--from: must be finite, got " + num(*o.from_s));
  if (o.to_s && !std::isfinite(*o.to_s))
    throw InputError("--to: must be finite, got " + num(*o.to_s));
  if (o.from_s && o.to_s && !(*o.from_s < *o.to_s)) {
    throw InputError("--from: must be less than --to, got " + num(*o.from_s) +
                     " >= " + num(*o.to_s));
  }
  if (o.encoder_threads < 0 || o.encoder_threads > 64) {
    throw InputError("--encoders: must be an integer in 0..64, got " +
                     std::to_string(o.encoder_threads));
  }
  if (o.png_level < 1 || o.png_level > 9) {
    throw InputError("png level: must be an integer in 1..9, got " + std::to_string(o.png_level));
  }
}

std::vector<double> frame_times(const RunData& run, const RenderOptions& o) {
  return frame_times(run.t_begin_s(), run.t_end_s(), o);
}

std::vector<double> frame_times(double t0, double t1, const RenderOptions& o) {
  validate_options(o);
  // a run of a single tick has one frame, unless a range was asked for
  if (t0 == t1 && !o.from_s && !o.to_s) return {t0};
  const double from = o.from_s.value_or(t0), to = o.to_s.value_or(t1);
  const std::string range = std::string("[").append(num(t0)) + ", " + num(t1) + "] s";
  // a tolerance of a microsecond so --to 200 matches a last tick printed as 199.99999999999997
  const double eps = 1e-6;
  if (from < t0 - eps || from > t1 + eps)
    throw InputError("--from: must be within the run " + range + ", got " + num(from));
  if (to < t0 - eps || to > t1 + eps)
    throw InputError("--to: must be within the run " + range + ", got " + num(to));
  if (!(from < to))
    throw InputError("--from: must be less than --to (" + num(from) + " >= " + num(to) + ")");
  const auto n = static_cast<std::size_t>(std::floor((to - from) * o.fps + 1e-9)) + 1;
  std::vector<double> ts(n);
  // each time from its index, not accumulated, so late frames do not drift
  for (std::size_t k = 0; k < n; ++k) ts[k] = from + double(k) / o.fps;
  return ts;
}

fs::path frames_dir(const fs::path& run_dir, const RenderOptions& o) {
  return o.out_dir.empty() ? run_dir / "frames" : o.out_dir;
}

namespace {

bool is_frame_file(const std::string& name) {
  // frame_00012.png, and the temporaries of frame writes (frame_00012.png.tmp-PID-N)
  return name.rfind("frame_", 0) == 0 && name.find(".png") != std::string::npos;
}

// the run a frames folder's marker names ("" when it has none or it does not read)
std::string marker_run(const fs::path& dir) {
  std::error_code ec;
  const fs::path m = dir / kFramesMarker;
  if (!fs::is_regular_file(m, ec)) return "";
  try {
    const nlohmann::json j = nlohmann::json::parse(read_input_file(m, 1u << 20));
    return j.value("run", std::string());
  } catch (const std::exception&) {
    return "";
  }
}

std::string run_identity(const fs::path& run_dir) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(fs::absolute(run_dir, ec), ec);
  return (ec ? run_dir : c).string();
}

}  // namespace

void check_frames_dir(const fs::path& run_dir, const RenderOptions& o) {
  const fs::path out = frames_dir(run_dir, o);
  std::error_code ec;
  const fs::file_status st = fs::status(out, ec);
  if (fs::exists(st) && !fs::is_directory(st))
    throw InputError("--out " + out.string() + ": exists and is not a directory");
  if (o.force || !fs::exists(st)) return;
  // the run's own frames folder is always its to replace
  if (run_identity(out) == run_identity(run_dir / "frames")) return;
  const std::string mine = run_identity(run_dir);
  const std::string owner = marker_run(out);
  bool frames = false;
  for (fs::directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name == kFramesMarker) continue;
    if (!is_frame_file(name))
      throw InputError("--out " + out.string() + ": holds files that are not frames (" + name +
                       "); give an empty or new folder, or add --force");
    frames = true;
  }
  if (!frames || owner == mine) return;
  throw InputError("--out " + out.string() + ": holds the frames of " +
                   (owner.empty() ? std::string("another render (no ") + kFramesMarker + ")"
                                  : "another run (" + owner + ")") +
                   "; give another --out, or add --force to replace them");
}

// The output directory, cleared of an earlier render's frames (and temp files) so a shorter
// render never leaves stale frames for make-video to pick up, with the marker saying which run
// these frames show (check_frames_dir reads it before another render replaces them).
fs::path prepare_frames_dir(const RunData& run, const RenderOptions& opts) {
  const fs::path out = frames_dir(run.dir, opts);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out))
    throw OutputError("cannot create " + out.string() + ": " +
                      (ec ? ec.message() : std::string("not a directory")));
  for (fs::directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (is_frame_file(name) || name == kFramesMarker) fs::remove(it->path(), ec);
  }
  uavsim::write_file_atomic(out / kFramesMarker,
                            nlohmann::json{{"run", run_identity(run.dir)},
                                           {"scene", run.scene_name},
                                           {"width", opts.width},
                                           {"height", opts.height},
                                           {"fps", opts.fps},
                                           {"camera", opts.camera}}
                                    .dump(2) +
                                "\n");
  return out;
}

RenderStats render_run(const fs::path& run_dir, const RenderOptions& opts, ProgressFn progress) {
  validate_options(opts);
  check_frames_dir(run_dir, opts);
  std::optional<RunData> run;
  {
    const AbortablePhase reading;  // nothing written yet: a signal may end the process here
    run.emplace(load_run(run_dir));
  }
  return render_run(*run, opts, std::move(progress));
}

RenderStats render_run(const RunData& run, const RenderOptions& opts, ProgressFn progress) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  // check everything before touching the output directory
  const std::vector<double> times = frame_times(run, opts);
  std::optional<FrameRenderer> renderer_slot;
  {
    const AbortablePhase building;  // terrain meshes, fonts: nothing written yet
    renderer_slot.emplace(run, opts);
  }
  FrameRenderer& renderer = *renderer_slot;
  const fs::path out = prepare_frames_dir(run, opts);

  // draw here, encode on the pool, with encoders + 2 images in flight
  RenderStats st;
  st.frames_total = times.size();
  const std::size_t nthreads = static_cast<std::size_t>(opts.encoder_threads);
  Pipeline pl;
  for (std::size_t i = 0; i < nthreads + 2; ++i) pl.free_.emplace_back();
  EncoderPool pool(pl, nthreads, out, opts.png_level);
  const double render_s = draw_frames(renderer, times, opts, out, pl, progress, st);
  pool.close();
  if (pl.error) std::rethrow_exception(pl.error);

  st.frames = pl.done;
  st.render_s = render_s;
  st.wall_s = std::chrono::duration<double>(clock::now() - start).count();
  st.fps = st.wall_s > 0 ? double(st.frames) / st.wall_s : 0;
  if (progress) progress(st.frames, times.size());
  return st;
}

}  // namespace uavsim::render
