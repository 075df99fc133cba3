// sim/render/meshes.h: small triangle meshes (airplane, sphere, cylinder, box), compiled into
// OpenGL display lists once per renderer.
#pragma once

#include <GL/gl.h>

#include <Eigen/Core>
#include <array>
#include <vector>

namespace uavsim::render {

// triangles with one normal per vertex
struct Mesh {
  std::vector<Eigen::Vector3d> pos, nrm;
  // a flat triangle, normal (b - a) x (c - a)
  void tri(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);
  void quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
            const Eigen::Vector3d& d);
  // a flat plate: quad a b c d (counter-clockwise seen from +thick) extruded by +-thick/2
  void slab(const std::array<Eigen::Vector3d, 4>& q, const Eigen::Vector3d& thick);
  // immediate-mode GL_TRIANGLES
  void draw() const;
};

// fixed-wing airplane, wingspan 1, centred on the wing, in the renderer's body frame
// (x forward, y left, z up; see attitude() in sim/render/view_math.h)
Mesh airplane_mesh();
// unit sphere about the origin, smooth normals
Mesh sphere_mesh(int lat = 14, int lon = 24);
// radius 1, z in 0..1, with caps
Mesh cylinder_mesh(int seg = 32);
// unit half extents about the origin
Mesh box_mesh();

// records m.draw() into display list l
void compile_list(GLuint l, const Mesh& m);

}  // namespace uavsim::render
