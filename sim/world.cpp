#include "sim/world.h"

#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>
#include <btBulletCollisionCommon.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "models/demand.h"

namespace uavsim {

namespace {

// collision groups: UAV spheres meet static geometry only (UAV pairs are the tick loop's)
constexpr int kGroupUav = 1, kGroupTerrain = 2, kGroupObstacle = 4;

// user index layout: which kind of object, and its scene index
constexpr int kKindShift = 24;
enum Kind { kUav = 1, kTerrain = 2, kObstacle = 3 };
int tag(Kind k, int index) { return (k << kKindShift) | index; }
Kind kind_of(const btCollisionObject* o) {
  return static_cast<Kind>(o->getUserIndex() >> kKindShift);
}
int index_of(const btCollisionObject* o) { return o->getUserIndex() & ((1 << kKindShift) - 1); }

btVector3 bt(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// every static object a sphere touches (penetrating: distance < 0)
struct TouchCallback : btCollisionWorld::ContactResultCallback {
  std::vector<const btCollisionObject*> hits;
  TouchCallback() {
    m_collisionFilterGroup = kGroupUav;
    m_collisionFilterMask = kGroupTerrain | kGroupObstacle;
  }
  btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper* a, int, int,
                           const btCollisionObjectWrapper* b, int, int) override {
    if (cp.getDistance() < 0) {
      const btCollisionObject* other = kind_of(a->getCollisionObject()) == kUav
                                           ? b->getCollisionObject()
                                           : a->getCollisionObject();
      hits.push_back(other);
    }
    return 0;
  }
};

// every static object a sphere's sweep over the tick hits
struct SweepHits : btCollisionWorld::ConvexResultCallback {
  std::vector<const btCollisionObject*> hits;
  SweepHits() {
    m_collisionFilterGroup = kGroupUav;
    m_collisionFilterMask = kGroupTerrain | kGroupObstacle;
  }
  btScalar addSingleResult(btCollisionWorld::LocalConvexResult& r, bool) override {
    hits.push_back(r.m_hitCollisionObject);
    return 1.0;  // keep collecting
  }
};

}  // namespace

struct BulletWorld::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &config};

  // UAV spheres are not in the broadphase: they are tested against it one by one
  std::vector<std::unique_ptr<btSphereShape>> uav_shapes;
  std::vector<std::unique_ptr<btCollisionObject>> uavs;
  std::vector<double> radius;
  std::vector<double> heights;  // heightfield samples (Bullet keeps a pointer)
  std::unique_ptr<btCollisionShape> terrain_shape;
  std::unique_ptr<btCollisionObject> terrain;
  std::vector<std::unique_ptr<btCollisionShape>> obstacle_shapes;
  std::vector<std::unique_ptr<btCollisionObject>> obstacles;
  std::vector<Eigen::Vector3d> lo, hi;  // swept bounds, scratch for the grid
  std::vector<Eigen::Vector3d> pos;     // positions at the tick's end (inside the bounds)
  mutable std::vector<int> scratch;
  std::atomic<bool> any_near_static{true};  // some UAV's bounds reach static geometry (sync's)
};

BulletWorld::BulletWorld(const Scene& scene, double cell_m)
    : impl_(std::make_unique<Impl>()), cell_m_(cell_m) {
  UAVSIM_DEMAND(cell_m > 0);
  Impl& w = *impl_;
  // terrain
  if (scene.heightmap) {
    const Heightmap& hm = *scene.heightmap;
    heightmap_ = &hm;
    w.heights = hm.z_m;
    auto shape = std::make_unique<btHeightfieldTerrainShape>(
        hm.nx, hm.ny, w.heights.data(), hm.height_min_m, hm.height_max_m, /*upAxis=*/2,
        /*flipQuadEdges=*/false);
    shape->setLocalScaling(btVector3(hm.dx(), hm.dy(), 1.0));
    // Bullet centres the shape on its bounds
    btTransform tr;
    tr.setIdentity();
    tr.setOrigin(btVector3(hm.origin_m.x() + 0.5 * hm.size_m.x(),
                           hm.origin_m.y() + 0.5 * hm.size_m.y(),
                           0.5 * (hm.height_min_m + hm.height_max_m)));
    w.terrain = std::make_unique<btCollisionObject>();
    w.terrain->setWorldTransform(tr);
    w.terrain_shape = std::move(shape);
    terrain_max_z_ = hm.max_height();
    terrain_min_z_ = *std::min_element(hm.z_m.begin(), hm.z_m.end());
  } else {
    ground_z_m_ = scene.terrain.ground_z_m;
    w.terrain_shape = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), ground_z_m_);
    w.terrain = std::make_unique<btCollisionObject>();
    terrain_max_z_ = terrain_min_z_ = ground_z_m_;
  }
  w.terrain->setCollisionShape(w.terrain_shape.get());
  w.terrain->setUserIndex(tag(kTerrain, 0));
  w.world.addCollisionObject(w.terrain.get(), kGroupTerrain, kGroupUav);

  // static obstacles
  for (std::size_t k = 0; k < scene.obstacles.size(); ++k) {
    const Obstacle& o = scene.obstacles[k];
    obstacle_lo_.push_back(o.lo());
    obstacle_hi_.push_back(o.hi());
    btTransform tr;
    tr.setIdentity();
    std::unique_ptr<btCollisionShape> shape;
    switch (o.type) {
      case Obstacle::Type::kSphere:
        shape = std::make_unique<btSphereShape>(o.radius_m);
        tr.setOrigin(bt(o.center_m));
        break;
      case Obstacle::Type::kBox:
        shape = std::make_unique<btBoxShape>(bt(o.half_extents_m));
        tr.setOrigin(bt(o.center_m));
        break;
      case Obstacle::Type::kCylinder:
        shape = std::make_unique<btCylinderShapeZ>(
            btVector3(o.radius_m, o.radius_m, 0.5 * (o.z_max_m - o.z_min_m)));
        tr.setOrigin(btVector3(o.center_m.x(), o.center_m.y(), 0.5 * (o.z_min_m + o.z_max_m)));
        break;
    }
    // cylinders and boxes keep no collision margin beyond their surface
    shape->setMargin(o.type == Obstacle::Type::kSphere ? o.radius_m : 0.0);
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(shape.get());
    obj->setWorldTransform(tr);
    obj->setUserIndex(tag(kObstacle, static_cast<int>(k)));
    w.world.addCollisionObject(obj.get(), kGroupObstacle, kGroupUav);
    w.obstacle_shapes.push_back(std::move(shape));
    w.obstacles.push_back(std::move(obj));
  }

  // one kinematic sphere per UAV
  const std::size_t n = scene.uavs.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double r = scene.uavs[i].airframe.collision_radius_m;
    auto shape = std::make_unique<btSphereShape>(r);
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(shape.get());
    obj->setCollisionFlags(obj->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    btTransform tr;
    tr.setIdentity();
    tr.setOrigin(bt(scene.uavs[i].initial.pos_m));
    obj->setWorldTransform(tr);
    obj->setUserIndex(tag(kUav, static_cast<int>(i)));
    w.radius.push_back(r);
    w.uav_shapes.push_back(std::move(shape));
    w.uavs.push_back(std::move(obj));
  }
  w.lo.resize(n);
  w.hi.resize(n);
  w.scratch.reserve(n + scene.obstacles.size() + 8);
  w.world.updateAabbs();
}

BulletWorld::~BulletWorld() = default;

void BulletWorld::sync(std::span<const KinState> before, std::span<const KinState> after,
                       const RangeRunner& run) {
  Impl& w = *impl_;
  w.pos.resize(w.uavs.size());
  // each UAV's own body and bounds (a body's transform is its own: any split gives the same),
  // and whether any comes near static geometry (written only when one does)
  w.any_near_static.store(false, std::memory_order_relaxed);
  run_ranges(run, w.uavs.size(), [&](std::size_t b, std::size_t e) {
    bool near = false;
    for (std::size_t i = b; i < e; ++i) {
      w.pos[i] = after[i].pos_m;
      btTransform tr;
      tr.setIdentity();
      tr.setOrigin(bt(after[i].pos_m));
      w.uavs[i]->setWorldTransform(tr);
      // the swept bounds of the tick: candidates for the continuous checks and the planner
      w.lo[i] = before[i].pos_m.cwiseMin(after[i].pos_m).array() - w.radius[i];
      w.hi[i] = before[i].pos_m.cwiseMax(after[i].pos_m).array() + w.radius[i];
      near = near || near_static(i);
    }
    if (near) w.any_near_static.store(true, std::memory_order_relaxed);
  });
  grid_.build(w.lo, w.hi, cell_m_, w.pos);
}

// only a UAV whose swept sphere reaches below the terrain's top, or into an obstacle's bounds,
// can touch static geometry
bool BulletWorld::near_static(std::size_t i) const {
  const Impl& w = *impl_;
  if (w.lo[i].z() <= terrain_max_z_) return true;
  for (std::size_t k = 0; k < obstacle_lo_.size(); ++k)
    if ((w.lo[i].array() <= obstacle_hi_[k].array()).all() &&
        (w.hi[i].array() >= obstacle_lo_[k].array()).all())
      return true;
  return false;
}

void BulletWorld::detect(std::span<const KinState> before, std::span<const KinState> after,
                         ContactReport& out) {
  Impl& w = *impl_;
  out.clear();
  // none near (sync saw to it): no UAV's bounds read again here, on one thread
  if (!w.any_near_static.load(std::memory_order_relaxed)) return;
  for (std::size_t i = 0; i < w.uavs.size(); ++i) {
    if (!near_static(i)) continue;
    auto record = [&](const btCollisionObject* h) {
      if (kind_of(h) == kTerrain)
        out.terrain.push_back(static_cast<int>(i));
      else if (kind_of(h) == kObstacle)
        out.obstacles.emplace_back(static_cast<int>(i), index_of(h));
    };
    // narrowphase at the tick's end
    TouchCallback touch;
    w.world.contactTest(w.uavs[i].get(), touch);
    for (const btCollisionObject* h : touch.hits) record(h);
    // and the sweep over the tick
    if ((after[i].pos_m - before[i].pos_m).squaredNorm() < 1e-12) continue;
    btTransform from, to;
    from.setIdentity();
    to.setIdentity();
    from.setOrigin(bt(before[i].pos_m));
    to.setOrigin(bt(after[i].pos_m));
    SweepHits sweep;
    w.world.convexSweepTest(w.uav_shapes[i].get(), from, to, sweep);
    for (const btCollisionObject* h : sweep.hits) record(h);
  }
  // one entry per UAV / pair, in a fixed order
  auto uniq = [](auto& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  };
  uniq(out.terrain);
  uniq(out.obstacles);
}

void BulletWorld::pairs_within(double watch_m, std::vector<std::pair<int, int>>& out) const {
  const Impl& w = *impl_;
  out.clear();
  // sorted as it is made: by i, then by j
  for (std::size_t i = 0; i < w.uavs.size(); ++i)
    pairs_of(static_cast<int>(i), watch_m, w.scratch, out);
}

const Eigen::Vector3d& BulletWorld::swept_lo(int i) const {
  return impl_->lo[static_cast<std::size_t>(i)];
}
const Eigen::Vector3d& BulletWorld::swept_hi(int i) const {
  return impl_->hi[static_cast<std::size_t>(i)];
}
void BulletWorld::watch_box(int i, double watch_m, Eigen::Vector3d& qlo, Eigen::Vector3d& qhi) const {
  const auto ui = static_cast<std::size_t>(i);
  qlo = impl_->lo[ui].array() - watch_m;
  qhi = impl_->hi[ui].array() + watch_m;
}

void BulletWorld::pairs_of(int i, double watch_m, std::vector<int>& scratch,
                           std::vector<std::pair<int, int>>& out) const {
  scratch.clear();
  Eigen::Vector3d qlo, qhi;
  watch_box(i, watch_m, qlo, qhi);
  grid_.query(qlo, qhi, scratch);
  SpatialGrid::sort_ids(scratch);
  for (int j : scratch)
    if (j > i) out.emplace_back(i, j);
}

void BulletWorld::uavs_in_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                              std::vector<int>& out) const {
  grid_.query(lo, hi, out);
}

void BulletWorld::uavs_within(const Eigen::Vector3d& c, double r, std::vector<int>& out) const {
  grid_.query_within(c, r, out);
}

void BulletWorld::obstacles_in_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                   std::vector<int>& out) const {
  for (std::size_t k = 0; k < obstacle_lo_.size(); ++k)
    if ((obstacle_lo_[k].array() <= hi.array()).all() && (obstacle_hi_[k].array() >= lo.array()).all())
      out.push_back(static_cast<int>(k));
}

double BulletWorld::terrain_height_below(const Eigen::Vector3d& p, double max_drop_m) const {
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  const double h = heightmap_ ? heightmap_->height_at(p.x(), p.y()) : ground_z_m_;
  if (!std::isfinite(h)) return kNone;  // outside the heightmap: no terrain
  if (p.z() - h > max_drop_m) return kNone;
  return h;
}

double BulletWorld::height_above_terrain(const Eigen::Vector3d& p) const {
  const double h = terrain_height_below(p, std::numeric_limits<double>::infinity());
  return std::isfinite(h) ? p.z() - h : std::numeric_limits<double>::infinity();
}

}  // namespace uavsim
