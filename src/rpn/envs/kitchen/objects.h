#pragma once
// The 18 kitchen bodies (docs/decisions.md K-18), their procedural geometry (K-1) and the
// kitchen's symbolic domain (K-19). Object index i is the reference's uid i + 1; names follow the
// goal syntax ("plate_0", "serving1"), listed in docs/kitchen-objects.md.

#include <array>
#include <compare>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "rpn/envs/kitchen/geometry.h"
#include "rpn/symbolic/domain.h"

namespace rpn::envs::kitchen {

// A strong handle for a kitchen body: its index 0..17 (= its symbolic object id).
struct ObjectId {
  int32_t index = 0;
  auto operator<=>(const ObjectId&) const = default;
};

inline constexpr int kNumObjects = 18;
inline constexpr ObjectId kTable{0}, kCabbage{1}, kTomato{2}, kPumpkin{3}, kPear{4}, kOrange{5},
    kBanana{6}, kPlate0{7}, kPlate1{8}, kPlate2{9}, kStove{10}, kSink{11}, kPot{12}, kPan{13},
    kServing1{14}, kServing2{15}, kServing3{16}, kTray{17};

// Predicate axis order (K-19): unary grasped, cooked, cleaned, activated; binary on.
inline constexpr int kGrasped = 0, kCooked = 1, kCleaned = 2, kActivated = 3, kOn = 4;
inline constexpr int kNumPredicates = 5;

enum class Category : uint8_t {
  kTable,
  kVeggie,
  kFruit,
  kPlate,
  kStove,
  kSink,
  kCookware,
  kServing,
  kTray
};

struct ObjectInfo {
  std::string_view name;  // goal-syntax name
  std::string_view type;  // reference type (16 types)
  Category category;
  int type_index;  // index into kitchen_types() (the plates share one type)
};

const ObjectInfo& object_info(ObjectId o);
std::span<const std::string_view> kitchen_types();  // the 16 reference types, in order

inline bool is_ingredient(ObjectId o) {
  const auto c = object_info(o).category;
  return c == Category::kVeggie || c == Category::kFruit;
}
// GRASPABLE (K-19): ingredients, pot, pan and plates.
inline bool is_graspable(ObjectId o) {
  const auto c = object_info(o).category;
  return is_ingredient(o) || c == Category::kCookware || c == Category::kPlate;
}

// One convex piece of a body: a render mesh in the body frame, its colour, and how the collision
// world represents it (an exact box, or the convex hull of the mesh vertices).
struct Part {
  Mesh mesh;
  std::array<float, 3> rgb{1, 1, 1};
  bool is_box = false;
  Vec3 box_size;    // full extents when is_box
  Vec3 box_center;  // body-frame centre when is_box
  // Recoloured while the body is activated (the stove's burners glow red, the sink turns blue).
  bool glows = false;
};

struct ObjectModel {
  std::vector<Part> parts;
};

// Builds the procedural model of a body. Deterministic.
ObjectModel build_model(ObjectId o);

// The kitchen domain: 18 objects, predicates Grasped, Cooked, Cleaned, Activated, On(a, b);
// E = 18 + 18 * 18 = 342.
const symbolic::DomainPtr& kitchen_domain();

}  // namespace rpn::envs::kitchen
