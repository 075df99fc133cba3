#include "sim/world.h"

#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>
#include <btBulletCollisionCommon.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace uavsim {

namespace {

// collision groups: UAVs meet everything, static geometry meets only UAVs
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

// collects the objects of one kind whose broadphase bounds overlap a box
struct BoxCollector : btBroadphaseAabbCallback {
  Kind want;
  std::vector<int>* out;
  BoxCollector(Kind k, std::vector<int>* o) : want(k), out(o) {}
  bool process(const btBroadphaseProxy* proxy) override {
    const auto* obj = static_cast<const btCollisionObject*>(proxy->m_clientObject);
    if (kind_of(obj) == want) out->push_back(index_of(obj));
    return true;
  }
};

}  // namespace

struct BulletWorld::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &config};

  std::vector<std::unique_ptr<btSphereShape>> uav_shapes;
  std::vector<std::unique_ptr<btCollisionObject>> uavs;
  std::vector<double> radius;
  std::vector<double> heights;  // heightfield samples (Bullet keeps a pointer)
  std::unique_ptr<btCollisionShape> terrain_shape;
  std::unique_ptr<btCollisionObject> terrain;
  std::vector<std::unique_ptr<btCollisionShape>> obstacle_shapes;
  std::vector<std::unique_ptr<btCollisionObject>> obstacles;
  mutable std::vector<int> scratch;
};

BulletWorld::BulletWorld(const Scene& scene) : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  // terrain
  if (scene.heightmap) {
    const Heightmap& hm = *scene.heightmap;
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
    w.terrain_shape =
        std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), scene.terrain.ground_z_m);
    w.terrain = std::make_unique<btCollisionObject>();
    terrain_max_z_ = terrain_min_z_ = scene.terrain.ground_z_m;
  }
  w.terrain->setCollisionShape(w.terrain_shape.get());
  w.terrain->setUserIndex(tag(kTerrain, 0));
  w.world.addCollisionObject(w.terrain.get(), kGroupTerrain, kGroupUav);

  // static obstacles
  for (std::size_t k = 0; k < scene.obstacles.size(); ++k) {
    const Obstacle& o = scene.obstacles[k];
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
  for (std::size_t i = 0; i < scene.uavs.size(); ++i) {
    const double r = scene.uavs[i].airframe.collision_radius_m;
    auto shape = std::make_unique<btSphereShape>(r);
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(shape.get());
    obj->setCollisionFlags(obj->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    obj->setActivationState(DISABLE_DEACTIVATION);
    btTransform tr;
    tr.setIdentity();
    tr.setOrigin(bt(scene.uavs[i].initial.pos_m));
    obj->setWorldTransform(tr);
    obj->setUserIndex(tag(kUav, static_cast<int>(i)));
    w.world.addCollisionObject(obj.get(), kGroupUav, kGroupUav | kGroupTerrain | kGroupObstacle);
    w.radius.push_back(r);
    w.uav_shapes.push_back(std::move(shape));
    w.uavs.push_back(std::move(obj));
  }
  w.scratch.reserve(scene.uavs.size() + scene.obstacles.size() + 8);
  w.world.updateAabbs();
}

BulletWorld::~BulletWorld() = default;

void BulletWorld::sync(std::span<const KinState> before, std::span<const KinState> after) {
  Impl& w = *impl_;
  for (std::size_t i = 0; i < w.uavs.size(); ++i) {
    btCollisionObject* o = w.uavs[i].get();
    btTransform tr;
    tr.setIdentity();
    tr.setOrigin(bt(after[i].pos_m));
    o->setWorldTransform(tr);
    // the swept bounds of the tick: candidates for the continuous checks
    const Eigen::Vector3d lo = before[i].pos_m.cwiseMin(after[i].pos_m).array() - w.radius[i];
    const Eigen::Vector3d hi = before[i].pos_m.cwiseMax(after[i].pos_m).array() + w.radius[i];
    w.broadphase.setAabb(o->getBroadphaseHandle(), bt(lo), bt(hi), &w.dispatcher);
  }
}

void BulletWorld::detect(std::span<const KinState> before, std::span<const KinState> after,
                         ContactReport& out) {
  Impl& w = *impl_;
  out.clear();
  // the stages of performDiscreteCollisionDetection() minus updateAabbs(), which would replace
  // the swept bounds set in sync() with the spheres' instantaneous ones
  w.broadphase.calculateOverlappingPairs(&w.dispatcher);
  w.dispatcher.dispatchAllCollisionPairs(w.broadphase.getOverlappingPairCache(),
                                         w.world.getDispatchInfo(), &w.dispatcher);
  const int nm = w.dispatcher.getNumManifolds();
  for (int m = 0; m < nm; ++m) {
    const btPersistentManifold* man = w.dispatcher.getManifoldByIndexInternal(m);
    bool touching = false;
    for (int c = 0; c < man->getNumContacts(); ++c)
      touching = touching || man->getContactPoint(c).getDistance() < 0;
    if (!touching) continue;
    const btCollisionObject* a = man->getBody0();
    const btCollisionObject* b = man->getBody1();
    if (kind_of(a) != kUav) std::swap(a, b);
    const int i = index_of(a);
    switch (kind_of(b)) {
      case kUav:
        out.uav_pairs.emplace_back(std::min(i, index_of(b)), std::max(i, index_of(b)));
        break;
      case kTerrain:
        out.terrain.push_back(i);
        break;
      case kObstacle:
        out.obstacles.emplace_back(i, index_of(b));
        break;
    }
  }
  // sweep each UAV's sphere over the tick against static geometry it may reach
  struct SweepHits : btCollisionWorld::ConvexResultCallback {
    const btCollisionObject* self;
    std::vector<const btCollisionObject*> hits;
    explicit SweepHits(const btCollisionObject* s) : self(s) {
      m_collisionFilterGroup = kGroupUav;
      m_collisionFilterMask = kGroupTerrain | kGroupObstacle;
    }
    btScalar addSingleResult(btCollisionWorld::LocalConvexResult& r, bool) override {
      if (r.m_hitCollisionObject != self) hits.push_back(r.m_hitCollisionObject);
      return 1.0;  // keep collecting
    }
  };
  for (std::size_t i = 0; i < w.uavs.size(); ++i) {
    const double zlo = std::min(before[i].pos_m.z(), after[i].pos_m.z()) - w.radius[i];
    const bool near_terrain = zlo <= terrain_max_z_;
    bool near_obstacle = false;
    if (!w.obstacles.empty()) {
      w.scratch.clear();
      obstacles_in_box(before[i].pos_m.cwiseMin(after[i].pos_m).array() - w.radius[i],
                       before[i].pos_m.cwiseMax(after[i].pos_m).array() + w.radius[i], w.scratch);
      near_obstacle = !w.scratch.empty();
    }
    if (!near_terrain && !near_obstacle) continue;
    if ((after[i].pos_m - before[i].pos_m).squaredNorm() < 1e-12) continue;
    btTransform from, to;
    from.setIdentity();
    to.setIdentity();
    from.setOrigin(bt(before[i].pos_m));
    to.setOrigin(bt(after[i].pos_m));
    SweepHits cb(w.uavs[i].get());
    w.world.convexSweepTest(w.uav_shapes[i].get(), from, to, cb);
    for (const btCollisionObject* h : cb.hits) {
      if (kind_of(h) == kTerrain)
        out.terrain.push_back(static_cast<int>(i));
      else if (kind_of(h) == kObstacle)
        out.obstacles.emplace_back(static_cast<int>(i), index_of(h));
    }
  }
  // one entry per UAV / pair, in a fixed order
  auto uniq = [](auto& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  };
  uniq(out.uav_pairs);
  uniq(out.terrain);
  uniq(out.obstacles);
}

void BulletWorld::pairs_within(double watch_m, std::vector<std::pair<int, int>>& out) const {
  const Impl& w = *impl_;
  out.clear();
  for (std::size_t i = 0; i < w.uavs.size(); ++i) {
    btVector3 lo, hi;
    w.broadphase.getAabb(w.uavs[i]->getBroadphaseHandle(), lo, hi);
    const btVector3 pad(watch_m, watch_m, watch_m);
    w.scratch.clear();
    BoxCollector cb(kUav, &w.scratch);
    const_cast<btDbvtBroadphase&>(w.broadphase).aabbTest(lo - pad, hi + pad, cb);
    for (int j : w.scratch)
      if (j > static_cast<int>(i)) out.emplace_back(static_cast<int>(i), j);
  }
  std::sort(out.begin(), out.end());
}

void BulletWorld::uavs_in_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                              std::vector<int>& out) const {
  BoxCollector cb(kUav, &out);
  const_cast<btDbvtBroadphase&>(impl_->broadphase).aabbTest(bt(lo), bt(hi), cb);
}

void BulletWorld::obstacles_in_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                   std::vector<int>& out) const {
  BoxCollector cb(kObstacle, &out);
  const_cast<btDbvtBroadphase&>(impl_->broadphase).aabbTest(bt(lo), bt(hi), cb);
}

double BulletWorld::terrain_height_below(const Eigen::Vector3d& p, double max_drop_m) const {
  const Impl& w = *impl_;
  // cast from above the terrain's top so a point already below the surface still finds it
  const double top = std::max(p.z(), terrain_max_z_) + 1.0;
  const double bottom = std::max(p.z() - max_drop_m, terrain_min_z_ - 1.0);
  if (!(bottom < top)) return -std::numeric_limits<double>::infinity();
  const btVector3 from(p.x(), p.y(), top), to(p.x(), p.y(), bottom);
  btCollisionWorld::ClosestRayResultCallback cb(from, to);
  cb.m_collisionFilterGroup = kGroupUav;
  cb.m_collisionFilterMask = kGroupTerrain;
  w.world.rayTest(from, to, cb);
  if (!cb.hasHit()) return -std::numeric_limits<double>::infinity();
  return cb.m_hitPointWorld.z();
}

double BulletWorld::height_above_terrain(const Eigen::Vector3d& p) const {
  const double h = terrain_height_below(p, std::numeric_limits<double>::infinity());
  return std::isfinite(h) ? p.z() - h : std::numeric_limits<double>::infinity();
}

}  // namespace uavsim
