// tools/view_pack.h: a run directory packed into one self-contained HTML page (`uavsim view`).
//
// The page is tools/viewer's template with its CSS, its bundled script (three.js inside) and the
// run's data inlined: the "uavsim-view/1" JSON object that tools/viewer/README.md defines
// (typed arrays as base64, positions relative to an origin so float32 keeps them to a millimetre,
// decimated to stay within a size budget). Nothing is fetched when it opens.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "sim/run_format.h"

namespace uavsim::cli {

struct ViewOptions {
  int every = 0;        // keep every k-th recorded tick (and the last); 0: as --max-mb allows
  double max_mb = 40;   // with every == 0: the largest k that keeps the data within this many MB
};

// where the viewer's built assets are (viewer.js, viewer.css, template.html): $UAVSIM_VIEWER_DIR,
// else the build's own folder
std::filesystem::path viewer_assets_dir();

struct ViewPage {
  std::string html;
  int every = 1;              // the decimation used
  std::size_t samples = 0;    // ticks kept
  std::string reason;         // "--every K" or "--max-mb M"
};

// Throws InputError naming the flag for bad options, and naming the missing asset when the
// viewer was not built (tools/setup-deps installs node, tools/build bundles it).
ViewPage pack_view(const RunData& run, const ViewOptions& opts,
                   const std::filesystem::path& assets = viewer_assets_dir());

// checks the options alone (before any work): InputError naming the flag
void validate_view_options(const ViewOptions& opts);

// base64 (RFC 4648, with padding)
std::string base64(const void* data, std::size_t bytes);

}  // namespace uavsim::cli
