// sim/render/frame_renderer.h: draws one frame of a run with OSMesa (llvmpipe) into an RGBA image.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "sim/render/image.h"
#include "sim/render/render.h"
#include "sim/run_format.h"

namespace uavsim::render {

// Owns an OSMesa context, the terrain and airframe meshes and the caption font. Build it once per
// run and call render() for each frame time, all on one thread (the context is made current on
// the calling thread). Not copyable. The run must outlive the renderer.
class FrameRenderer {
 public:
  // validates opts (throws InputError), loads the font (InputError naming the file),
  // creates the GL context (std::runtime_error if OSMesa fails)
  FrameRenderer(const RunData& run, const RenderOptions& opts);
  ~FrameRenderer();
  FrameRenderer(const FrameRenderer&) = delete;
  FrameRenderer& operator=(const FrameRenderer&) = delete;

  // draws the scene at simulated time t_s (clamped to the run) into out (resized to width x height)
  void render(double t_s, Image& out);

  // pixel coordinates (x right, y down, pixel centres at i + 0.5) of world point p_m under the
  // camera of the last render(); nullopt if it is behind the camera or outside the depth range
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_m) const;

  // pairs (i < j) in a collision episode (events.jsonl) at the time of the last render()
  const std::vector<std::pair<std::size_t, std::size_t>>& colliding_pairs() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace uavsim::render
