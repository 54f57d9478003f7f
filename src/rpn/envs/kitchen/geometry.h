#pragma once
// Plain geometry shared by the kitchen's collision world, renderer and controllers: vectors,
// planar-yaw poses, axis-aligned boxes and procedural triangle meshes (K-1). No Bullet, no GL.
// Units: metres and radians; world frame z up, the table top at z = 0.

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace rpn::envs::kitchen {

struct Vec3 {
  double x = 0, y = 0, z = 0;
  Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  bool operator==(const Vec3&) const = default;
};

// A body pose: position of the body frame (m) and a rotation about the world z axis (rad).
// Every kitchen body stays upright (only yaw is ever sampled, K-18).
struct Pose {
  Vec3 position;
  double yaw = 0;
  bool operator==(const Pose&) const = default;
  // Quaternion (qx, qy, qz, qw) of the rotation, as stored in gt_state (K-18).
  std::array<double, 4> quaternion() const {
    return {0.0, 0.0, std::sin(yaw / 2), std::cos(yaw / 2)};
  }
  // Maps a point from the body frame into the world frame.
  Vec3 apply(const Vec3& p) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {position.x + c * p.x - s * p.y, position.y + s * p.x + c * p.y, position.z + p.z};
  }
};

struct Aabb {
  Vec3 lo, hi;
  Vec3 center() const { return (lo + hi) * 0.5; }
  Vec3 extent() const { return hi - lo; }
};

// An indexed triangle mesh with per-vertex normals, counter-clockwise front faces.
struct Mesh {
  std::vector<float> positions;   // (V x 3)
  std::vector<float> normals;     // (V x 3), unit length
  std::vector<uint32_t> indices;  // (T x 3)
  int num_vertices() const { return static_cast<int>(positions.size() / 3); }
  void append(const Mesh& other);
  // Translates then applies the scale, per axis.
  void transform(const Vec3& scale, const Vec3& offset);
};

// True when the mesh is a closed, consistently wound surface with counter-clockwise front faces
// outward: every directed edge (vertices welded by exact position) has exactly one reverse edge
// and the signed volume is positive. Such a surface's back faces are always hidden by its front
// faces, so the renderer may cull them.
bool is_closed_outward(const Mesh& mesh);

// Mesh generators. Each returns a closed surface centred on the origin unless stated.
Mesh make_box(const Vec3& size);                                          // full extents
Mesh make_ellipsoid(const Vec3& size, int slices = 16, int stacks = 10);  // full extents
// A solid of revolution about z: profile points (radius, z) from bottom to top; the bottom and
// top are closed by caps when the end radius is > 0. `rib_depth` > 0 ribs the surface with
// `ribs` lobes (a pumpkin).
Mesh make_lathe(const std::vector<std::array<double, 2>>& profile, int slices = 20, int ribs = 0,
                double rib_depth = 0.0);
// A cylinder of radius r from z = 0 to z = h, `slices` sides.
Mesh make_cylinder(double r, double h, int slices = 16);
// A cylinder of radius r along the segment a -> b.
Mesh make_rod(const Vec3& a, const Vec3& b, double r, int slices = 10);

}  // namespace rpn::envs::kitchen
