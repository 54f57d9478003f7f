#include "rpn/envs/kitchen/scene_sampler.h"

#include <numbers>

namespace rpn::envs::kitchen {

namespace {

constexpr double kPi = std::numbers::pi;

// One random collision-free pose of `body` on `surface`: a yaw whose footprint fits the region
// (up to 50 yaws), then a uniform position in it; the table's region is [-0.4, 0.4] x
// [-0.45, 0.45] about its centre shrunk by 30 % of the half extent, any other surface's its AABB
// shrunk by 60 %.
bool place_randomly(CollisionWorld& w, ObjectId body, ObjectId surface, int body_attempts,
                    Rng& rng, bool region_on_table) {
  const Aabb surf = w.aabb(surface);
  const Vec3 sc = surf.center();
  for (int attempt = 0; attempt < body_attempts; ++attempt) {
    bool found = false;
    Pose pose;
    for (int yaw_try = 0; yaw_try < 50 && !found; ++yaw_try) {
      const double yaw = rng.uniform(-kPi, kPi);
      const Aabb local = w.aabb_at(body, Pose{{0, 0, 0}, yaw});
      const Vec3 ext = local.extent();
      double lo[2], hi[2];
      if (region_on_table) {
        lo[0] = sc.x - 0.4 + 0.3 * ext.x / 2;
        hi[0] = sc.x + 0.4 - 0.3 * ext.x / 2;
        lo[1] = sc.y - 0.45 + 0.3 * ext.y / 2;
        hi[1] = sc.y + 0.45 - 0.3 * ext.y / 2;
      } else {
        lo[0] = surf.lo.x + 0.6 * ext.x / 2;
        hi[0] = surf.hi.x - 0.6 * ext.x / 2;
        lo[1] = surf.lo.y + 0.6 * ext.y / 2;
        hi[1] = surf.hi.y - 0.6 * ext.y / 2;
      }
      if (lo[0] > hi[0] || lo[1] > hi[1]) continue;
      const double x = rng.uniform(lo[0], hi[0]);
      const double y = rng.uniform(lo[1], hi[1]);
      const double z = surf.hi.z + ext.z / 2 + kPlaceClearance;
      pose = Pose{Vec3{x, y, z} - local.center(), yaw};
      found = true;
    }
    if (!found) return false;
    w.set_pose(body, pose);
    const ObjectId ignore[] = {surface};
    if (!w.collides_with_any(body, ignore)) return true;
  }
  return false;
}

}  // namespace

bool sample_scene(CollisionWorld& w, int body_attempts, Rng& rng) {
  // Every body starts at the origin (unplaced bodies are obstacles); the gripper waits above
  // the table.
  for (int i = 0; i < kNumObjects; ++i) w.set_pose(ObjectId{i}, Pose{});
  w.set_gripper(Pose{{0, 0, 0.7}, 0});
  // Fixed placements: AABB bottom on the table's AABB top.
  const double table_top = w.aabb(kTable).hi.z;
  const struct {
    ObjectId o;
    double x, y;
  } fixed[] = {{kStove, 0.70, 0.0},    {kSink, 0.0, -0.70},     {kServing1, -0.45, 0.60},
               {kServing2, 0.0, 0.60}, {kServing3, 0.45, 0.60}, {kTray, -0.60, -0.20}};
  for (const auto& f : fixed) {
    const Aabb local = w.aabb_at(f.o, Pose{});
    w.set_pose(f.o, Pose{{f.x, f.y, table_top - local.lo.z}, 0});
  }
  // Random placements in the reference order.
  const ObjectId on_table[] = {kCabbage, kTomato, kPumpkin, kPear,  kOrange,
                               kBanana,  kPlate0, kPlate1,  kPlate2};
  for (const auto o : on_table) {
    if (!place_randomly(w, o, kTable, body_attempts, rng, true)) return false;
  }
  for (const auto o : {kPot, kPan}) {
    if (!place_randomly(w, o, kTray, body_attempts, rng, false)) return false;
  }
  return true;
}

}  // namespace rpn::envs::kitchen
