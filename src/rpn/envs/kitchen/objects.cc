#include "rpn/envs/kitchen/objects.h"

#include <string>

#include "rpn/base/check.h"

namespace rpn::envs::kitchen {

namespace {

constexpr std::string_view kTypes[] = {
    "table", "cabbage", "tomato", "pumpkin", "pear",     "orange",   "banana",   "plate",
    "stove", "sink",    "pot",    "pan",     "serving1", "serving2", "serving3", "tray"};

constexpr ObjectInfo kObjects[kNumObjects] = {
    {"table", "table", Category::kTable, 0},
    {"cabbage", "cabbage", Category::kVeggie, 1},
    {"tomato", "tomato", Category::kVeggie, 2},
    {"pumpkin", "pumpkin", Category::kVeggie, 3},
    {"pear", "pear", Category::kFruit, 4},
    {"orange", "orange", Category::kFruit, 5},
    {"banana", "banana", Category::kFruit, 6},
    {"plate_0", "plate", Category::kPlate, 7},
    {"plate_1", "plate", Category::kPlate, 7},
    {"plate_2", "plate", Category::kPlate, 7},
    {"stove", "stove", Category::kStove, 8},
    {"sink", "sink", Category::kSink, 9},
    {"pot", "pot", Category::kCookware, 10},
    {"pan", "pan", Category::kCookware, 11},
    {"serving1", "serving1", Category::kServing, 12},
    {"serving2", "serving2", Category::kServing, 13},
    {"serving3", "serving3", Category::kServing, 14},
    {"tray", "tray", Category::kTray, 15},
};

Part mesh_part(Mesh mesh, std::array<float, 3> rgb, bool glows = false) {
  Part p;
  p.mesh = std::move(mesh);
  p.rgb = rgb;
  p.glows = glows;
  return p;
}

Part box_part(const Vec3& size, const Vec3& center, std::array<float, 3> rgb, bool glows = false) {
  Part p;
  p.mesh = make_box(size);
  p.mesh.transform({1, 1, 1}, center);
  p.rgb = rgb;
  p.is_box = true;
  p.box_size = size;
  p.box_center = center;
  p.glows = glows;
  return p;
}

// An ellipsoid of full extents `size` resting on z = 0, centred at (cx, cy).
Mesh ellipsoid_at(const Vec3& size, double cx = 0, double cy = 0, double z0 = 0) {
  Mesh m = make_ellipsoid(size);
  m.transform({1, 1, 1}, {cx, cy, z0 + size.z / 2});
  return m;
}

// A frying pan (the reference's pot and pan share one mesh at scales 1.0 and 0.6): a lathed
// body of radius 0.123 and height 0.06, the handle rising along +x to 0.313 / 0.097.
void frying_pan(ObjectModel& m, double s, std::array<float, 3> rgb) {
  const double r = 0.123 * s, h = 0.06 * s;
  Mesh body = make_lathe({{0.85 * r, 0.0}, {0.95 * r, 0.15 * h}, {r, h}, {0.9 * r, h}}, 24);
  m.parts.push_back(mesh_part(std::move(body), rgb));
  // The dark inner bottom, visible from above: a thin disc just inside the rim.
  Mesh inner = make_cylinder(0.84 * r, 0.004 * s, 24);
  inner.transform({1, 1, 1}, {0, 0, h - 0.006 * s});
  m.parts.push_back(mesh_part(std::move(inner), {rgb[0] * 0.6f, rgb[1] * 0.6f, rgb[2] * 0.6f}));
  m.parts.push_back(
      mesh_part(make_rod({0.11 * s, 0, 0.045 * s}, {0.302 * s, 0, 0.086 * s}, 0.011 * s), rgb));
}

// The pumpkin: ribbed, 0.132 x 0.104 (lying on its side in the reference) x 0.104.
void pumpkin(ObjectModel& m) {
  std::vector<std::array<double, 2>> profile;
  for (int i = 0; i <= 10; ++i) {
    const double phi = -1.5707963 + 3.1415926 * i / 10;
    profile.push_back({i == 0 || i == 10 ? 0.0 : 0.5 * std::cos(phi), 0.5 + 0.5 * std::sin(phi)});
  }
  Mesh body = make_lathe(profile, 24, 8, 0.12);
  body.transform({0.132, 0.132, 0.09}, {0, 0, 0});
  m.parts.push_back(mesh_part(std::move(body), {1.0f, 0.46f, 0.1f}));
  Mesh stem = make_cylinder(0.008, 0.02, 8);
  stem.transform({1, 1, 1}, {0, 0, 0.085});
  m.parts.push_back(mesh_part(std::move(stem), {0.35f, 0.45f, 0.15f}));
}

// The banana: three segments along a curve, 0.11 x 0.18 x 0.038.
void banana(ObjectModel& m) {
  const double seg[3][3] = {{0.03, -0.06, 0.35}, {0.0, 0.0, 0.0}, {0.03, 0.06, -0.35}};
  for (const auto& sgm : seg) {
    Mesh piece = make_ellipsoid({0.04, 0.075, 0.037});
    // Rotate about z by sgm[2], then move into place.
    const double c = std::cos(sgm[2]), s = std::sin(sgm[2]);
    for (size_t i = 0; i < piece.positions.size(); i += 3) {
      const double x = piece.positions[i], y = piece.positions[i + 1];
      piece.positions[i] = static_cast<float>(c * x - s * y + sgm[0] + 0.035);
      piece.positions[i + 1] = static_cast<float>(s * x + c * y + sgm[1]);
      piece.positions[i + 2] = static_cast<float>(piece.positions[i + 2] + 0.0185);
      const double nx = piece.normals[i], ny = piece.normals[i + 1];
      piece.normals[i] = static_cast<float>(c * nx - s * ny);
      piece.normals[i + 1] = static_cast<float>(s * nx + c * ny);
    }
    m.parts.push_back(mesh_part(std::move(piece), {0.8f, 0.8f, 0.0f}));
  }
}

// The stove: a 0.59 x 0.433 body with a dark glass top and four burner rings; the body frame is
// off-centre as in the reference (x -0.353..0.237, y -0.2485..0.1848).
void stove(ObjectModel& m) {
  const double ox = -0.058, oy = -0.03185;
  m.parts.push_back(box_part({0.59, 0.433, 0.05}, {ox, oy, 0.025}, {0.82f, 0.82f, 0.85f}));
  m.parts.push_back(box_part({0.55, 0.40, 0.006}, {ox, oy, 0.053}, {0.12f, 0.12f, 0.14f}));
  const double burners[4][3] = {
      {-0.14, -0.1, 0.07}, {0.14, -0.1, 0.06}, {-0.14, 0.1, 0.06}, {0.14, 0.1, 0.07}};
  for (const auto& b : burners) {
    Mesh ring = make_cylinder(b[2], 0.0067, 20);
    ring.transform({1, 1, 1}, {b[0] + ox, b[1] + oy, 0.056});
    m.parts.push_back(mesh_part(std::move(ring), {0.35f, 0.35f, 0.38f}, /*glows=*/true));
  }
}

// The sink: a 0.59 x 0.354 x 0.054 basin, a base and four rims (concave).
void sink(ObjectModel& m) {
  const std::array<float, 3> white{0.95f, 0.95f, 0.97f};
  m.parts.push_back(box_part({0.59, 0.354, 0.012}, {0, 0, 0.006}, white, true));
  m.parts.push_back(box_part({0.59, 0.03, 0.054}, {0, -0.162, 0.027}, white, true));
  m.parts.push_back(box_part({0.59, 0.03, 0.054}, {0, 0.162, 0.027}, white, true));
  m.parts.push_back(box_part({0.03, 0.294, 0.054}, {-0.28, 0, 0.027}, white, true));
  m.parts.push_back(box_part({0.03, 0.294, 0.054}, {0.28, 0, 0.027}, white, true));
}

}  // namespace

const ObjectInfo& object_info(ObjectId o) {
  RPN_CHECK(o.index >= 0 && o.index < kNumObjects, "kitchen object index {} out of range", o.index);
  return kObjects[o.index];
}

std::span<const std::string_view> kitchen_types() { return kTypes; }

ObjectModel build_model(ObjectId o) {
  ObjectModel m;
  switch (o.index) {
    case 0:  // table: 1.6 x 1.6 x 0.08, top at z = 0 in the body frame
      m.parts.push_back(box_part({1.6, 1.6, 0.08}, {0, 0, -0.04}, {0.93f, 0.79f, 0.68f}));
      break;
    case 1: {  // cabbage: a round head 0.124 x 0.124 x 0.115 with a paler leaf cap
      m.parts.push_back(mesh_part(ellipsoid_at({0.124, 0.124, 0.115}), {0.42f, 0.68f, 0.25f}));
      Mesh leaf = ellipsoid_at({0.09, 0.09, 0.05}, 0.0, 0.0, 0.066);
      m.parts.push_back(mesh_part(std::move(leaf), {0.70f, 0.86f, 0.45f}));
      break;
    }
    case 2: {  // tomato: 0.069 x 0.079 x 0.069, red with a green calyx
      m.parts.push_back(mesh_part(ellipsoid_at({0.069, 0.079, 0.069}), {0.92f, 0.22f, 0.15f}));
      Mesh calyx = make_cylinder(0.012, 0.008, 8);
      calyx.transform({1, 1, 1}, {0, 0, 0.064});
      m.parts.push_back(mesh_part(std::move(calyx), {0.2f, 0.55f, 0.15f}));
      break;
    }
    case 3:  // pumpkin
      pumpkin(m);
      break;
    case 4: {  // pear: 0.0665 x 0.1005 x 0.0657 lying along y, a large and a small lobe
      m.parts.push_back(
          mesh_part(ellipsoid_at({0.0665, 0.065, 0.0657}, 0, -0.0178), {0.78f, 0.82f, 0.3f}));
      m.parts.push_back(
          mesh_part(ellipsoid_at({0.042, 0.05, 0.042}, 0, 0.025, 0.008), {0.72f, 0.8f, 0.28f}));
      break;
    }
    case 5:  // orange: 0.0722 x 0.074 x 0.0714
      m.parts.push_back(mesh_part(ellipsoid_at({0.0722, 0.074, 0.0714}), {1.0f, 0.62f, 0.05f}));
      break;
    case 6:  // banana
      banana(m);
      break;
    case 7:
    case 8:
    case 9: {  // plates: a lathed dish 0.262 across, 0.029 high; colour per copy (1.2)
      static constexpr std::array<float, 3> kPlateRgb[3] = {
          {1.0f, 1.0f, 0.45f}, {0.8f, 1.0f, 0.82f}, {1.0f, 1.0f, 1.0f}};
      Mesh dish = make_lathe(
          {{0.07, 0.0}, {0.085, 0.006}, {0.10, 0.012}, {0.131, 0.029}, {0.122, 0.029}}, 28);
      m.parts.push_back(mesh_part(std::move(dish), kPlateRgb[o.index - 7]));
      break;
    }
    case 10:  // stove
      stove(m);
      break;
    case 11:  // sink
      sink(m);
      break;
    case 12:  // pot: the big dark frying pan
      frying_pan(m, 1.0, {0.3f, 0.3f, 0.3f});
      break;
    case 13:  // pan: the same model x 0.6, light grey
      frying_pan(m, 0.6, {0.67f, 0.70f, 0.74f});
      break;
    case 14:
      m.parts.push_back(
          box_part({0.3, 0.3, 0.01}, {0, 0, 0.005}, {215 / 255.0f, 137 / 255.0f, 136 / 255.0f}));
      break;
    case 15:
      m.parts.push_back(
          box_part({0.3, 0.3, 0.01}, {0, 0, 0.005}, {165 / 255.0f, 195 / 255.0f, 148 / 255.0f}));
      break;
    case 16:
      m.parts.push_back(
          box_part({0.3, 0.3, 0.01}, {0, 0, 0.005}, {111 / 255.0f, 168 / 255.0f, 220 / 255.0f}));
      break;
    case 17:
      m.parts.push_back(box_part({0.3, 0.6, 0.01}, {0, 0, 0.005}, {0.8f, 0.8f, 0.8f}));
      break;
    default:
      RPN_CHECK(false, "no model for kitchen object {}", o.index);
  }
  return m;
}

const symbolic::DomainPtr& kitchen_domain() {
  static const symbolic::DomainPtr domain = [] {
    symbolic::DomainSpec spec;
    spec.name = "kitchen";
    for (auto t : kTypes) spec.types.emplace_back(t);
    for (const auto& o : kObjects)
      spec.objects.push_back({std::string(o.name), std::string(o.type)});
    spec.predicates = {{"Grasped", "grasped", 1},
                       {"Cooked", "cooked", 1},
                       {"Cleaned", "cleaned", 1},
                       {"Activated", "activated", 1},
                       {"On", "on", 2}};
    auto d = symbolic::Domain::create(std::move(spec));
    RPN_CHECK(d.ok(), "kitchen domain: {}", d.ok() ? "" : d.error().message);
    return *d;
  }();
  return domain;
}

}  // namespace rpn::envs::kitchen
