#include "rpn/envs/kitchen/collision_world.h"

#include <btBulletCollisionCommon.h>

#include <vector>

#include "rpn/base/check.h"

namespace rpn::envs::kitchen {

namespace {

constexpr btScalar kMargin = 0.001;  // m, every shape (the reference's URDF margin, 1.2)

btTransform to_bt(const Pose& p) {
  btTransform t;
  t.setIdentity();
  t.setOrigin(btVector3(p.position.x, p.position.y, p.position.z));
  t.setRotation(btQuaternion(btVector3(0, 0, 1), p.yaw));
  return t;
}

// Reports whether any contact point has distance <= 0.
struct AnyContact : btCollisionWorld::ContactResultCallback {
  bool hit = false;
  btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int,
                           const btCollisionObjectWrapper*, int, int) override {
    if (cp.getDistance() <= 0) hit = true;
    return 0;
  }
};

bool aabb_overlap(const btVector3& alo, const btVector3& ahi, const btVector3& blo,
                  const btVector3& bhi) {
  return alo.x() <= bhi.x() && blo.x() <= ahi.x() && alo.y() <= bhi.y() && blo.y() <= ahi.y() &&
         alo.z() <= bhi.z() && blo.z() <= ahi.z();
}

}  // namespace

struct CollisionWorld::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &config};

  std::vector<std::unique_ptr<btCollisionShape>> shapes;  // owns every shape, children included
  static constexpr int kGripper = kNumObjects;
  std::array<btCollisionObject, kNumObjects + 1> objects;
  std::array<Pose, kNumObjects + 1> poses;
  std::array<ObjectModel, kNumObjects> models;

  btCollisionShape* own(std::unique_ptr<btCollisionShape> s) {
    s->setMargin(kMargin);
    shapes.push_back(std::move(s));
    return shapes.back().get();
  }

  // One child shape per part: exact boxes, convex hulls of the other meshes.
  btCollisionShape* build_shape(const ObjectModel& m) {
    auto compound = std::make_unique<btCompoundShape>();
    for (const auto& part : m.parts) {
      btTransform local;
      local.setIdentity();
      btCollisionShape* child = nullptr;
      if (part.is_box) {
        child = own(std::make_unique<btBoxShape>(
            btVector3(part.box_size.x / 2, part.box_size.y / 2, part.box_size.z / 2)));
        local.setOrigin(btVector3(part.box_center.x, part.box_center.y, part.box_center.z));
      } else {
        auto hull = std::make_unique<btConvexHullShape>();
        const auto& p = part.mesh.positions;
        for (size_t i = 0; i + 2 < p.size(); i += 3) {
          hull->addPoint(btVector3(p[i], p[i + 1], p[i + 2]), false);
        }
        hull->setMargin(kMargin);  // before the cached local AABB is computed
        hull->optimizeConvexHull();
        hull->recalcLocalAabb();
        child = own(std::move(hull));
      }
      compound->addChildShape(local, child);
    }
    // The compound adds no margin of its own: boxes are inflated 1 mm, hulls 2 mm (K-3).
    btCollisionShape* c = own(std::move(compound));
    c->setMargin(0);
    return c;
  }

  int body_index(ObjectId o) const {
    RPN_CHECK(o.index >= 0 && o.index < kNumObjects, "kitchen object index {} out of range",
              o.index);
    return o.index;
  }

  void aabb_of(int i, btVector3& lo, btVector3& hi) const {
    objects[static_cast<size_t>(i)].getCollisionShape()->getAabb(
        objects[static_cast<size_t>(i)].getWorldTransform(), lo, hi);
  }

  bool pair_collides(int a, int b) const {
    btVector3 alo, ahi, blo, bhi;
    aabb_of(a, alo, ahi);
    aabb_of(b, blo, bhi);
    if (!aabb_overlap(alo, ahi, blo, bhi)) return false;
    AnyContact cb;
    const_cast<btCollisionWorld&>(world).contactPairTest(
        const_cast<btCollisionObject*>(&objects[static_cast<size_t>(a)]),
        const_cast<btCollisionObject*>(&objects[static_cast<size_t>(b)]), cb);
    return cb.hit;
  }

  bool any_collides(int moving, std::span<const ObjectId> ignore) const {
    for (int i = 0; i < kNumObjects; ++i) {
      if (i == moving) continue;
      bool skip = false;
      for (const auto& o : ignore) skip = skip || o.index == i;
      if (skip) continue;
      if (pair_collides(moving, i)) return true;
    }
    return false;
  }
};

CollisionWorld::CollisionWorld() : impl_(std::make_unique<Impl>()) {
  auto& im = *impl_;
  for (int i = 0; i < kNumObjects; ++i) {
    im.models[static_cast<size_t>(i)] = build_model(ObjectId{i});
    auto& obj = im.objects[static_cast<size_t>(i)];
    obj.setCollisionShape(im.build_shape(im.models[static_cast<size_t>(i)]));
    obj.setWorldTransform(to_bt(Pose{}));
    obj.setUserIndex(i);
    im.world.addCollisionObject(&obj);
  }
  // The gripper: palm box above the grasp point plus two finger plates, in the ee frame.
  auto compound = std::make_unique<btCompoundShape>();
  btTransform local;
  local.setIdentity();
  const double palm_z = GripperGeometry::kClearance + GripperGeometry::kPalmHeight / 2;
  local.setOrigin(btVector3(0, 0, palm_z));
  compound->addChildShape(
      local, im.own(std::make_unique<btBoxShape>(btVector3(GripperGeometry::kPalmWidth / 2,
                                                           GripperGeometry::kPalmDepth / 2,
                                                           GripperGeometry::kPalmHeight / 2))));
  auto& g = im.objects[Impl::kGripper];
  g.setCollisionShape(im.own(std::move(compound)));
  g.getCollisionShape()->setMargin(0);
  g.setWorldTransform(to_bt(Pose{{0, 0, 1}, 0}));
  g.setUserIndex(Impl::kGripper);
  im.world.addCollisionObject(&g);
  im.poses[Impl::kGripper] = Pose{{0, 0, 1}, 0};
}

CollisionWorld::~CollisionWorld() {
  for (auto& o : impl_->objects) impl_->world.removeCollisionObject(&o);
}

void CollisionWorld::set_pose(ObjectId o, const Pose& pose) {
  const int i = impl_->body_index(o);
  impl_->poses[static_cast<size_t>(i)] = pose;
  impl_->objects[static_cast<size_t>(i)].setWorldTransform(to_bt(pose));
}

const Pose& CollisionWorld::pose(ObjectId o) const {
  return impl_->poses[static_cast<size_t>(impl_->body_index(o))];
}

Aabb CollisionWorld::aabb(ObjectId o) const { return aabb_at(o, pose(o)); }

Aabb CollisionWorld::aabb_at(ObjectId o, const Pose& pose) const {
  const int i = impl_->body_index(o);
  btVector3 lo, hi;
  impl_->objects[static_cast<size_t>(i)].getCollisionShape()->getAabb(to_bt(pose), lo, hi);
  return {{lo.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), hi.z()}};
}

bool CollisionWorld::in_collision(ObjectId a, ObjectId b) const {
  return impl_->pair_collides(impl_->body_index(a), impl_->body_index(b));
}

bool CollisionWorld::collides_with_any(ObjectId o, std::span<const ObjectId> ignore) const {
  return impl_->any_collides(impl_->body_index(o), ignore);
}

void CollisionWorld::set_gripper(const Pose& ee) {
  impl_->poses[Impl::kGripper] = ee;
  impl_->objects[Impl::kGripper].setWorldTransform(to_bt(ee));
}

const Pose& CollisionWorld::gripper() const { return impl_->poses[Impl::kGripper]; }

bool CollisionWorld::gripper_collides_with_any(std::span<const ObjectId> ignore) const {
  return impl_->any_collides(Impl::kGripper, ignore);
}

const ObjectModel& CollisionWorld::model(ObjectId o) const {
  return impl_->models[static_cast<size_t>(impl_->body_index(o))];
}

}  // namespace rpn::envs::kitchen
