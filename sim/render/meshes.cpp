// sim/render/meshes.cpp: mesh builders.
#include "sim/render/meshes.h"

#include <Eigen/Geometry>
#include <cmath>

#include "sim/render/view_math.h"

namespace uavsim::render {

using Eigen::Vector3d;

void Mesh::tri(const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  Vector3d n = (b - a).cross(c - a);
  if (n.squaredNorm() > 0) n.normalize();
  for (const Vector3d* p : {&a, &b, &c}) {
    pos.push_back(*p);
    nrm.push_back(n);
  }
}

void Mesh::quad(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d) {
  tri(a, b, c);
  tri(a, c, d);
}

void Mesh::slab(const std::array<Vector3d, 4>& q, const Vector3d& thick) {
  std::array<Vector3d, 4> t, b;
  for (int i = 0; i < 4; ++i) {
    t[i] = q[i] + thick / 2;
    b[i] = q[i] - thick / 2;
  }
  quad(t[0], t[1], t[2], t[3]);
  quad(b[3], b[2], b[1], b[0]);
  for (int i = 0; i < 4; ++i) {
    const int j = (i + 1) % 4;
    quad(b[i], b[j], t[j], t[i]);
  }
}

void Mesh::draw() const {
  glBegin(GL_TRIANGLES);
  for (std::size_t i = 0; i < pos.size(); ++i) {
    glNormal3d(nrm[i].x(), nrm[i].y(), nrm[i].z());
    glVertex3d(pos[i].x(), pos[i].y(), pos[i].z());
  }
  glEnd();
}

Mesh airplane_mesh() {
  Mesh m;
  const double fw = 0.05;  // fuselage half width
  // fuselage box and a pointed nose
  m.slab({Vector3d(-0.5, -fw, 0), Vector3d(0.36, -fw, 0), Vector3d(0.36, fw, 0),
          Vector3d(-0.5, fw, 0)},
         Vector3d(0, 0, 2 * fw));
  const Vector3d nose(0.58, 0, 0);
  const Vector3d a(0.36, -fw, -fw), b(0.36, fw, -fw), c(0.36, fw, fw), d(0.36, -fw, fw);
  m.tri(a, nose, d);
  m.tri(d, nose, c);
  m.tri(c, nose, b);
  m.tri(b, nose, a);
  // swept main wing, one plate a side
  m.slab({Vector3d(-0.14, 0, 0.01), Vector3d(-0.13, -0.5, 0.01), Vector3d(0.06, -0.5, 0.01),
          Vector3d(0.16, 0, 0.01)},
         Vector3d(0, 0, 0.025));
  m.slab({Vector3d(-0.14, 0, 0.01), Vector3d(0.16, 0, 0.01), Vector3d(0.06, 0.5, 0.01),
          Vector3d(-0.13, 0.5, 0.01)},
         Vector3d(0, 0, 0.025));
  // horizontal tail
  m.slab({Vector3d(-0.52, -0.2, 0.02), Vector3d(-0.43, -0.2, 0.02), Vector3d(-0.43, 0.2, 0.02),
          Vector3d(-0.52, 0.2, 0.02)},
         Vector3d(0, 0, 0.02));
  // vertical fin (plate in the x-z plane)
  m.slab({Vector3d(-0.5, 0, fw), Vector3d(-0.36, 0, fw), Vector3d(-0.46, 0, 0.24),
          Vector3d(-0.52, 0, 0.24)},
         Vector3d(0, 0.02, 0));
  return m;
}

Mesh sphere_mesh(int lat, int lon) {
  Mesh m;
  auto p = [&](int i, int j) {
    const double th = kPi * i / lat - kPi / 2, ph = 2 * kPi * j / lon;
    return Vector3d(std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), std::sin(th));
  };
  for (int i = 0; i < lat; ++i) {
    for (int j = 0; j < lon; ++j) {
      const Vector3d a = p(i, j), b = p(i, j + 1), c = p(i + 1, j + 1), d = p(i + 1, j);
      // smooth normals: the position on the unit sphere
      for (const Vector3d* v : {&a, &b, &c, &a, &c, &d}) {
        m.pos.push_back(*v);
        m.nrm.push_back(*v);
      }
    }
  }
  return m;
}

Mesh cylinder_mesh(int seg) {
  Mesh m;
  for (int j = 0; j < seg; ++j) {
    const double a0 = 2 * kPi * j / seg, a1 = 2 * kPi * (j + 1) / seg;
    const Vector3d p0(std::cos(a0), std::sin(a0), 0), p1(std::cos(a1), std::sin(a1), 0);
    const Vector3d z(0, 0, 1);
    for (const Vector3d& v : {p0, p1, Vector3d(p1 + z), p0, Vector3d(p1 + z), Vector3d(p0 + z)}) {
      m.pos.push_back(v);
      m.nrm.push_back(Vector3d(v.x(), v.y(), 0));
    }
    m.tri(z, p0 + z, p1 + z);
    m.tri(Vector3d::Zero(), p1, p0);
  }
  return m;
}

Mesh box_mesh() {
  Mesh m;
  m.slab({Vector3d(-1, -1, 0), Vector3d(1, -1, 0), Vector3d(1, 1, 0), Vector3d(-1, 1, 0)},
         Vector3d(0, 0, 2));
  return m;
}

void compile_list(GLuint l, const Mesh& m) {
  glNewList(l, GL_COMPILE);
  m.draw();
  glEndList();
}

}  // namespace uavsim::render
