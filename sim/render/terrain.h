// sim/render/terrain.h: the backdrop, compiled into display lists once per renderer: the sky dome,
// a flat ground out to the horizon, its grid, and the run's heightfield.
#pragma once

#include <GL/gl.h>

#include <Eigen/Core>

#include "sim/run_format.h"

namespace uavsim::render {

// display lists the backdrop is compiled into (names from GlContext::alloc_lists)
struct TerrainLists {
  GLuint ground = 0;       // flat ground, lit; under the heightfield if there is one
  GLuint grid = 0;         // unlit grid on flat ground (empty over a heightfield)
  GLuint heightfield = 0;  // lit, coloured by height (empty without a heightmap)
};

// compiles t into the lists; lo_m..hi_m bounds everything the run draws (the ground and grid are
// centred on it and sized by it)
void build_terrain(const RunTerrain& t, const Eigen::Vector3d& lo_m, const Eigen::Vector3d& hi_m,
                   const TerrainLists& lists);

// compiles a unit sky sphere coloured by elevation into list l (drawn around the eye, unlit,
// without depth test)
void build_sky(GLuint l);

}  // namespace uavsim::render
