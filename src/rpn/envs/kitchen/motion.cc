#include "rpn/envs/kitchen/motion.h"

#include <fmt/format.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SO2StateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "rpn/base/rng.h"

namespace rpn::envs::kitchen {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kYawWeight = 0.1;  // m per rad in the configuration distance

double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

// Uniform sampling from an rpn::Rng, so plans depend only on the query seed.
class RngSampler : public ob::StateSampler {
 public:
  RngSampler(const ob::StateSpace* space, std::shared_ptr<Rng> rng, Vec3 lo, Vec3 hi)
      : ob::StateSampler(space), rng_(std::move(rng)), lo_(lo), hi_(hi) {}

  void sampleUniform(ob::State* state) override {
    auto* c = state->as<ob::CompoundState>();
    auto* p = c->as<ob::RealVectorStateSpace::StateType>(0);
    p->values[0] = rng_->uniform(lo_.x, hi_.x);
    p->values[1] = rng_->uniform(lo_.y, hi_.y);
    p->values[2] = rng_->uniform(lo_.z, hi_.z);
    c->as<ob::SO2StateSpace::StateType>(1)->value = rng_->uniform(-kPi, kPi);
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    space_->copyState(state, near);
    auto* c = state->as<ob::CompoundState>();
    auto* p = c->as<ob::RealVectorStateSpace::StateType>(0);
    const double lo[3] = {lo_.x, lo_.y, lo_.z}, hi[3] = {hi_.x, hi_.y, hi_.z};
    for (int i = 0; i < 3; ++i) {
      p->values[i] = std::clamp(p->values[i] + rng_->uniform(-distance, distance), lo[i], hi[i]);
    }
    auto* yaw = c->as<ob::SO2StateSpace::StateType>(1);
    yaw->value = wrap(yaw->value + rng_->uniform(-distance, distance) / kYawWeight);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double stddev) override {
    sampleUniformNear(state, mean, stddev);
  }

 private:
  std::shared_ptr<Rng> rng_;
  Vec3 lo_, hi_;
};

Pose to_pose(const ob::State* s) {
  const auto* c = s->as<ob::CompoundState>();
  const auto* p = c->as<ob::RealVectorStateSpace::StateType>(0);
  return Pose{{p->values[0], p->values[1], p->values[2]},
              c->as<ob::SO2StateSpace::StateType>(1)->value};
}

void from_pose(const Pose& pose, ob::State* s) {
  auto* c = s->as<ob::CompoundState>();
  auto* p = c->as<ob::RealVectorStateSpace::StateType>(0);
  p->values[0] = pose.position.x;
  p->values[1] = pose.position.y;
  p->values[2] = pose.position.z;
  c->as<ob::SO2StateSpace::StateType>(1)->value = wrap(pose.yaw);
}

// Restores the gripper and held body on scope exit.
struct WorldRestore {
  CollisionWorld& world;
  std::optional<ObjectId> held;
  Pose gripper, held_pose;
  WorldRestore(CollisionWorld& w, std::optional<ObjectId> h) : world(w), held(h) {
    gripper = w.gripper();
    if (held) held_pose = w.pose(*held);
  }
  ~WorldRestore() {
    world.set_gripper(gripper);
    if (held) world.set_pose(*held, held_pose);
  }
};

}  // namespace

Status MotionPlannerOptions::validate() const {
  if (max_iterations < 1)
    return Error{fmt::format("motion planner: max_iterations {} < 1", max_iterations)};
  if (!(time_budget_s > 0)) return Error{"motion planner: time_budget_s must be > 0"};
  if (!(resolution_m > 0 && resolution_m < 0.1)) {
    return Error{"motion planner: resolution_m must be in (0, 0.1)"};
  }
  if (!(lower.x < upper.x && lower.y < upper.y && lower.z < upper.z)) {
    return Error{"motion planner: empty workspace bounds"};
  }
  return ok_status();
}

const char* motion_status_name(MotionStatus s) {
  switch (s) {
    case MotionStatus::kDirect:
      return "direct";
    case MotionStatus::kPlanned:
      return "planned";
    case MotionStatus::kStartInCollision:
      return "start in collision";
    case MotionStatus::kGoalInCollision:
      return "goal in collision";
    case MotionStatus::kNoPath:
      return "no path within the budget";
  }
  return "?";
}

Pose held_pose(const Pose& ee, const Pose& held_in_ee) {
  return Pose{ee.apply(held_in_ee.position), wrap(ee.yaw + held_in_ee.yaw)};
}

bool config_free(CollisionWorld& world, const MotionQuery& q, const Pose& ee) {
  std::vector<ObjectId> ignore = q.ignore;
  if (q.held) ignore.push_back(*q.held);
  world.set_gripper(ee);
  if (world.gripper_collides_with_any(ignore)) return false;
  if (q.held) {
    world.set_pose(*q.held, held_pose(ee, q.held_in_ee));
    if (world.collides_with_any(*q.held, ignore)) return false;
  }
  return true;
}

bool segment_free(CollisionWorld& world, const MotionQuery& q, const Pose& a, const Pose& b,
                  const MotionPlannerOptions& options) {
  const Vec3 d = b.position - a.position;
  const double dyaw = wrap(b.yaw - a.yaw);
  const double len =
      std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z), std::abs(dyaw) * kYawWeight});
  const int n = std::max(1, static_cast<int>(std::ceil(len / options.resolution_m)));
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    const Pose p{a.position + d * t, wrap(a.yaw + dyaw * t)};
    if (!config_free(world, q, p)) return false;
  }
  return true;
}

bool path_free(CollisionWorld& world, const MotionQuery& q, std::span<const Pose> waypoints,
               const MotionPlannerOptions& options) {
  if (waypoints.size() == 1) return config_free(world, q, waypoints[0]);
  for (size_t i = 1; i < waypoints.size(); ++i) {
    if (!segment_free(world, q, waypoints[i - 1], waypoints[i], options)) return false;
  }
  return true;
}

MotionPlan plan_motion(CollisionWorld& world, const MotionQuery& query,
                       const MotionPlannerOptions& options, uint64_t seed) {
  WorldRestore restore(world, query.held);
  MotionPlan plan;
  // 1. The ends must be free; then the straight segment is tried first.
  if (!config_free(world, query, query.start)) {
    plan.status = MotionStatus::kStartInCollision;
    return plan;
  }
  if (!config_free(world, query, query.goal)) {
    plan.status = MotionStatus::kGoalInCollision;
    return plan;
  }
  if (segment_free(world, query, query.start, query.goal, options)) {
    plan.status = MotionStatus::kDirect;
    plan.waypoints = {query.start, query.goal};
    return plan;
  }

  // 2. RRT-Connect in R^3 x SO(2).
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  auto r3 = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  bounds.setLow(0, options.lower.x);
  bounds.setLow(1, options.lower.y);
  bounds.setLow(2, options.lower.z);
  bounds.setHigh(0, options.upper.x);
  bounds.setHigh(1, options.upper.y);
  bounds.setHigh(2, options.upper.z);
  r3->setBounds(bounds);
  auto space = std::make_shared<ob::CompoundStateSpace>();
  space->addSubspace(r3, 1.0);
  space->addSubspace(std::make_shared<ob::SO2StateSpace>(), kYawWeight);
  auto rng = std::make_shared<Rng>(derive_seed(seed, "kitchen-rrt", 0));
  const Vec3 lo = options.lower, hi = options.upper;
  space->setStateSamplerAllocator([rng, lo, hi](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<RngSampler>(s, rng, lo, hi);
  });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(
      [&world, &query](const ob::State* s) { return config_free(world, query, to_pose(s)); });
  si->setStateValidityCheckingResolution(options.resolution_m / space->getMaximumExtent());
  si->setup();

  ob::ScopedState<> start(space), goal(space);
  from_pose(query.start, start.get());
  from_pose(query.goal, goal.get());
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal);
  auto planner = std::make_shared<og::RRTConnect>(si);
  planner->setNearestNeighbors<ompl::NearestNeighborsLinear>();
  planner->setProblemDefinition(pdef);
  planner->setup();
  ob::IterationTerminationCondition iterations(static_cast<unsigned>(options.max_iterations));
  const auto ptc = ob::plannerOrTerminationCondition(
      ob::timedPlannerTerminationCondition(options.time_budget_s), iterations);
  const ob::PlannerStatus status = planner->solve(ptc);
  plan.iterations = options.max_iterations;
  if (status != ob::PlannerStatus::EXACT_SOLUTION || !pdef->hasExactSolution()) {
    plan.status = MotionStatus::kNoPath;
    return plan;
  }
  const auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
  for (size_t i = 0; i < path->getStateCount(); ++i)
    plan.waypoints.push_back(to_pose(path->getState(i)));
  plan.status = MotionStatus::kPlanned;
  return plan;
}

}  // namespace rpn::envs::kitchen
