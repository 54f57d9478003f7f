#include "rpn/envs/kitchen/geometry.h"

#include <map>
#include <numbers>

namespace rpn::envs::kitchen {

namespace {

constexpr double kPi = std::numbers::pi;

void push_vertex(Mesh& m, double x, double y, double z) {
  m.positions.push_back(static_cast<float>(x));
  m.positions.push_back(static_cast<float>(y));
  m.positions.push_back(static_cast<float>(z));
}

void push_tri(Mesh& m, uint32_t a, uint32_t b, uint32_t c) {
  m.indices.push_back(a);
  m.indices.push_back(b);
  m.indices.push_back(c);
}

// Smooth normals: area-weighted sum of the incident face normals, normalised.
void compute_normals(Mesh& m) {
  m.normals.assign(m.positions.size(), 0.0f);
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    const float* a = &m.positions[m.indices[t] * 3];
    const float* b = &m.positions[m.indices[t + 1] * 3];
    const float* c = &m.positions[m.indices[t + 2] * 3];
    const float u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const float v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const float n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                        u[0] * v[1] - u[1] * v[0]};
    for (int k = 0; k < 3; ++k) {
      for (int d = 0; d < 3; ++d) m.normals[m.indices[t + k] * 3 + d] += n[d];
    }
  }
  for (size_t i = 0; i < m.normals.size(); i += 3) {
    const float len = std::sqrt(m.normals[i] * m.normals[i] + m.normals[i + 1] * m.normals[i + 1] +
                                m.normals[i + 2] * m.normals[i + 2]);
    if (len > 0) {
      for (int d = 0; d < 3; ++d) m.normals[i + d] /= len;
    } else {
      m.normals[i + 2] = 1.0f;
    }
  }
}

}  // namespace

bool is_closed_outward(const Mesh& mesh) {
  if (mesh.indices.empty() || mesh.indices.size() % 3 != 0) return false;
  // Weld vertices by exact position.
  std::map<std::array<float, 3>, uint32_t> ids;
  std::vector<uint32_t> weld(static_cast<size_t>(mesh.num_vertices()));
  for (size_t v = 0; v < weld.size(); ++v) {
    const std::array<float, 3> p{mesh.positions[v * 3], mesh.positions[v * 3 + 1],
                                 mesh.positions[v * 3 + 2]};
    weld[v] = ids.emplace(p, static_cast<uint32_t>(ids.size())).first->second;
  }
  std::map<std::pair<uint32_t, uint32_t>, int> edges;  // directed edge -> count
  double volume6 = 0;
  for (size_t t = 0; t < mesh.indices.size(); t += 3) {
    uint32_t w[3];
    for (int k = 0; k < 3; ++k) w[k] = weld[mesh.indices[t + static_cast<size_t>(k)]];
    if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2]) continue;  // degenerate (a pole)
    for (int k = 0; k < 3; ++k) ++edges[{w[k], w[(k + 1) % 3]}];
    const float* a = &mesh.positions[mesh.indices[t] * 3];
    const float* b = &mesh.positions[mesh.indices[t + 1] * 3];
    const float* c = &mesh.positions[mesh.indices[t + 2] * 3];
    volume6 += double(a[0]) * (double(b[1]) * c[2] - double(b[2]) * c[1]) -
               double(a[1]) * (double(b[0]) * c[2] - double(b[2]) * c[0]) +
               double(a[2]) * (double(b[0]) * c[1] - double(b[1]) * c[0]);
  }
  for (const auto& [e, n] : edges) {
    if (n != 1) return false;
    auto r = edges.find({e.second, e.first});
    if (r == edges.end() || r->second != 1) return false;
  }
  return volume6 > 0;
}

void Mesh::append(const Mesh& other) {
  const auto base = static_cast<uint32_t>(num_vertices());
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  normals.insert(normals.end(), other.normals.begin(), other.normals.end());
  for (uint32_t i : other.indices) indices.push_back(base + i);
}

void Mesh::transform(const Vec3& scale, const Vec3& offset) {
  for (size_t i = 0; i < positions.size(); i += 3) {
    positions[i] = static_cast<float>(positions[i] * scale.x + offset.x);
    positions[i + 1] = static_cast<float>(positions[i + 1] * scale.y + offset.y);
    positions[i + 2] = static_cast<float>(positions[i + 2] * scale.z + offset.z);
  }
  // Normals of a non-uniform scale transform by the inverse scale.
  for (size_t i = 0; i < normals.size(); i += 3) {
    const double n[3] = {normals[i] / scale.x, normals[i + 1] / scale.y, normals[i + 2] / scale.z};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int d = 0; d < 3; ++d) normals[i + d] = static_cast<float>(n[d] / len);
  }
}

Mesh make_box(const Vec3& size) {
  Mesh m;
  const double h[3] = {size.x / 2, size.y / 2, size.z / 2};
  // Six faces, four vertices each, flat normals.
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const auto base = static_cast<uint32_t>(m.num_vertices());
      const double corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
      for (const auto& c : corners) {
        double p[3];
        p[axis] = sign * h[axis];
        p[u] = c[0] * h[u] * sign;  // flip winding on the negative face
        p[v] = c[1] * h[v];
        push_vertex(m, p[0], p[1], p[2]);
        float n[3] = {0, 0, 0};
        n[axis] = static_cast<float>(sign);
        m.normals.insert(m.normals.end(), n, n + 3);
      }
      push_tri(m, base, base + 1, base + 2);
      push_tri(m, base, base + 2, base + 3);
    }
  }
  return m;
}

Mesh make_ellipsoid(const Vec3& size, int slices, int stacks) {
  std::vector<std::array<double, 2>> profile;
  for (int i = 0; i <= stacks; ++i) {
    const double phi = -kPi / 2 + kPi * i / stacks;
    profile.push_back({std::cos(phi) * 0.5, std::sin(phi) * 0.5});
  }
  profile.front()[0] = 0.0;
  profile.back()[0] = 0.0;
  Mesh m = make_lathe(profile, slices);
  m.transform(size, {0, 0, 0});
  return m;
}

Mesh make_lathe(const std::vector<std::array<double, 2>>& profile, int slices, int ribs,
                double rib_depth) {
  Mesh m;
  const int rings = static_cast<int>(profile.size());
  // Vertex (ring i, slice j) at index i * slices + j.
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < slices; ++j) {
      const double a = 2 * kPi * j / slices;
      double r = profile[static_cast<size_t>(i)][0];
      if (ribs > 0) r *= 1.0 - rib_depth * (0.5 - 0.5 * std::cos(ribs * a));
      push_vertex(m, r * std::cos(a), r * std::sin(a), profile[static_cast<size_t>(i)][1]);
    }
  }
  for (int i = 0; i + 1 < rings; ++i) {
    for (int j = 0; j < slices; ++j) {
      const auto a = static_cast<uint32_t>(i * slices + j);
      const auto b = static_cast<uint32_t>(i * slices + (j + 1) % slices);
      const auto c = static_cast<uint32_t>((i + 1) * slices + (j + 1) % slices);
      const auto d = static_cast<uint32_t>((i + 1) * slices + j);
      push_tri(m, a, b, c);
      push_tri(m, a, c, d);
    }
  }
  // Caps: a centre vertex joined to the end ring.
  auto cap = [&](int ring, bool top) {
    if (profile[static_cast<size_t>(ring)][0] <= 0) return;
    const auto centre = static_cast<uint32_t>(m.num_vertices());
    push_vertex(m, 0, 0, profile[static_cast<size_t>(ring)][1]);
    for (int j = 0; j < slices; ++j) {
      const auto a = static_cast<uint32_t>(ring * slices + j);
      const auto b = static_cast<uint32_t>(ring * slices + (j + 1) % slices);
      if (top) {
        push_tri(m, centre, a, b);
      } else {
        push_tri(m, centre, b, a);
      }
    }
  };
  cap(0, false);
  cap(rings - 1, true);
  compute_normals(m);
  return m;
}

Mesh make_cylinder(double r, double h, int slices) {
  // Separate side and caps so the rim stays sharp.
  Mesh side = make_lathe({{r, 0}, {r, h}}, slices);
  side.indices.resize(static_cast<size_t>(slices) * 6);  // drop the caps of the lathe
  side.positions.resize(static_cast<size_t>(slices) * 2 * 3);
  side.normals.resize(side.positions.size());
  for (size_t i = 0; i < side.normals.size(); i += 3) {
    const double len = std::hypot(side.positions[i], side.positions[i + 1]);
    side.normals[i] = static_cast<float>(side.positions[i] / len);
    side.normals[i + 1] = static_cast<float>(side.positions[i + 1] / len);
    side.normals[i + 2] = 0.0f;
  }
  for (int top = 0; top <= 1; ++top) {
    Mesh cap;
    const double z = top ? h : 0.0;
    push_vertex(cap, 0, 0, z);
    for (int j = 0; j < slices; ++j) {
      const double a = 2 * kPi * j / slices;
      push_vertex(cap, r * std::cos(a), r * std::sin(a), z);
    }
    for (int j = 0; j < slices; ++j) {
      const auto a = static_cast<uint32_t>(1 + j), b = static_cast<uint32_t>(1 + (j + 1) % slices);
      if (top) {
        push_tri(cap, 0, a, b);
      } else {
        push_tri(cap, 0, b, a);
      }
    }
    cap.normals.assign(cap.positions.size(), 0.0f);
    for (size_t i = 2; i < cap.normals.size(); i += 3) cap.normals[i] = top ? 1.0f : -1.0f;
    side.append(cap);
  }
  return side;
}

Mesh make_rod(const Vec3& a, const Vec3& b, double r, int slices) {
  Mesh m = make_cylinder(r, 1.0, slices);
  const Vec3 d = b - a;
  const double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  // Orthonormal frame (u, v, w) with w along the rod.
  const Vec3 w = d * (1.0 / len);
  const Vec3 helper = std::abs(w.z) < 0.9 ? Vec3{0, 0, 1} : Vec3{1, 0, 0};
  Vec3 u{helper.y * w.z - helper.z * w.y, helper.z * w.x - helper.x * w.z,
         helper.x * w.y - helper.y * w.x};
  const double ul = std::sqrt(u.x * u.x + u.y * u.y + u.z * u.z);
  u = u * (1.0 / ul);
  const Vec3 v{w.y * u.z - w.z * u.y, w.z * u.x - w.x * u.z, w.x * u.y - w.y * u.x};
  for (size_t i = 0; i < m.positions.size(); i += 3) {
    const double px = m.positions[i], py = m.positions[i + 1], pz = m.positions[i + 2] * len;
    const Vec3 p = a + u * px + v * py + w * pz;
    m.positions[i] = static_cast<float>(p.x);
    m.positions[i + 1] = static_cast<float>(p.y);
    m.positions[i + 2] = static_cast<float>(p.z);
    const double nx = m.normals[i], ny = m.normals[i + 1], nz = m.normals[i + 2];
    const Vec3 n = u * nx + v * ny + w * nz;
    m.normals[i] = static_cast<float>(n.x);
    m.normals[i + 1] = static_cast<float>(n.y);
    m.normals[i + 2] = static_cast<float>(n.z);
  }
  return m;
}

}  // namespace rpn::envs::kitchen
