#include "rpn/envs/grid/features.h"

#include <algorithm>
#include <cmath>

#include "rpn/base/check.h"

namespace rpn::envs::grid {

void symbolic_state(const GridWorld& world, std::vector<uint8_t>* out) {
  const int n = world.num_objects();
  out->assign(static_cast<size_t>(n) * 5, 0);
  for (int i = 0; i < n; ++i) {
    const GridObject& o = world.object(i);
    uint8_t* row = out->data() + static_cast<size_t>(i) * 5;
    if (o.missing) {
      row[4] = 1;
      continue;
    }
    row[0] = o.is_locked ? 1 : 0;
    row[1] = o.is_open ? 1 : 0;
    row[2] = (o.x >= 0 && o.x == world.agent_x() && o.y == world.agent_y()) ? 1 : 0;
    row[3] = o.carried ? 1 : 0;
  }
}

EgoOffset ego_offset(const GridWorld& world, int x, int y) {
  const int dx = x - world.agent_x();
  const int dy = y - world.agent_y();
  switch (world.agent_dir()) {
    case 0:
      return {-dy, dx};
    case 1:
      return {dx, dy};
    case 2:
      return {dy, -dx};
    default:
      return {-dx, -dy};
  }
}

void feature_rows(const GridWorld& world, int max_fov, std::vector<uint8_t>* out) {
  const int n = world.num_objects();
  const int f = 10 + 6 + 3 + 4 * max_fov + 2;
  out->assign(static_cast<size_t>(n) * static_cast<size_t>(f), 0);
  for (int i = 0; i < n; ++i) {
    const GridObject& o = world.object(i);
    if (o.missing) continue;  // all-zero row
    uint8_t* row = out->data() + static_cast<size_t>(i) * static_cast<size_t>(f);
    row[o.type] = 1;
    row[10 + o.colour] = 1;
    row[16] = o.is_open ? 1 : 0;
    row[17] = o.is_locked ? 1 : 0;
    if (o.carried) {
      row[18] = 1;
      continue;
    }
    const EgoOffset e = ego_offset(world, o.x, o.y);
    RPN_CHECK(std::abs(e.left) <= max_fov && std::abs(e.forward) <= max_fov,
              "object {} offset ({}, {}) beyond MAX_FOV {}", i, e.left, e.forward, max_fov);
    row[19 + max_fov + e.left] = 1;
    row[20 + 3 * max_fov + e.forward] = 1;
  }
}

std::vector<uint8_t> grid_encoding(const GridWorld& world) {
  const int w = world.width(), h = world.height();
  std::vector<uint8_t> out(static_cast<size_t>(w) * h * 3, 0);
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y) {
      uint8_t* v = &out[(static_cast<size_t>(x) * h + y) * 3];
      const Cell& c = world.cell(x, y);
      if (c.wall) {
        v[0] = kTypeWall;
        v[1] = kColourGrey;
      } else if (c.object >= 0) {
        const GridObject& o = world.object(c.object);
        v[0] = o.type;
        v[1] = o.colour;
        if (o.type == kTypeDoor) v[2] = o.is_open ? 0 : (o.is_locked ? 2 : 1);
      } else {
        v[0] = kTypeEmpty;
      }
    }
  }
  uint8_t* a = &out[(static_cast<size_t>(world.agent_x()) * h + world.agent_y()) * 3];
  a[0] = 255;
  a[1] = static_cast<uint8_t>(world.agent_dir());
  a[2] = 0;
  return out;
}

std::string render_ascii(const GridWorld& world) {
  static constexpr char kInitial[kNumColours] = {'R', 'G', 'B', 'P', 'Y', 'G'};
  static constexpr const char* kAgent[4] = {">>", "VV", "<<", "^^"};
  std::string s;
  s.reserve(static_cast<size_t>(world.height()) * (2 * world.width() + 1));
  for (int y = 0; y < world.height(); ++y) {
    for (int x = 0; x < world.width(); ++x) {
      if (x == world.agent_x() && y == world.agent_y()) {
        s += kAgent[world.agent_dir()];
        continue;
      }
      const Cell& c = world.cell(x, y);
      if (c.wall) {
        s += "WG";
        continue;
      }
      if (c.object < 0) {
        s += "  ";
        continue;
      }
      const GridObject& o = world.object(c.object);
      const char ci = kInitial[o.colour];
      if (o.type == kTypeDoor) {
        if (o.is_open) {
          s += "__";
        } else {
          s += o.is_locked ? 'L' : 'D';
          s += ci;
        }
      } else {
        s += o.type == kTypeKey ? 'K' : 'F';
        s += ci;
      }
    }
    s += '\n';
  }
  return s;
}

namespace {

struct Rgb {
  uint8_t r, g, b;
};

// Minigrid's palette by colour index.
constexpr Rgb kPalette[kNumColours] = {{255, 0, 0},    {0, 255, 0},   {0, 0, 255},
                                       {112, 39, 195}, {255, 255, 0}, {100, 100, 100}};

void fill(Image& img, int x0, int y0, int x1, int y1, Rgb c) {
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, img.width);
  y1 = std::min(y1, img.height);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      uint8_t* p = img.at(x, y);
      p[0] = c.r;
      p[1] = c.g;
      p[2] = c.b;
    }
  }
}

void outline(Image& img, int x0, int y0, int x1, int y1, int t, Rgb c) {
  fill(img, x0, y0, x1, y0 + t, c);
  fill(img, x0, y1 - t, x1, y1, c);
  fill(img, x0, y0, x0 + t, y1, c);
  fill(img, x1 - t, y0, x1, y1, c);
}

Rgb scale(Rgb c, double f) {
  return {static_cast<uint8_t>(c.r * f), static_cast<uint8_t>(c.g * f),
          static_cast<uint8_t>(c.b * f)};
}

}  // namespace

Image render_rgb(const GridWorld& world, int cell_px) {
  RPN_CHECK(cell_px >= 8, "cell_px {} < 8", cell_px);
  const int px = cell_px;
  Image img(world.width() * px, world.height() * px);
  const Rgb grid_line{40, 40, 40};
  for (int y = 0; y < world.height(); ++y) {
    for (int x = 0; x < world.width(); ++x) {
      const int x0 = x * px, y0 = y * px, x1 = x0 + px, y1 = y0 + px;
      const Cell& c = world.cell(x, y);
      if (c.wall) {
        fill(img, x0, y0, x1, y1, {100, 100, 100});
        continue;
      }
      outline(img, x0, y0, x1, y1, 1, grid_line);
      if (c.object < 0) continue;
      const GridObject& o = world.object(c.object);
      const Rgb col = kPalette[o.colour];
      const int m = px / 8;  // margin
      if (o.type == kTypeFloor) {
        fill(img, x0 + 1, y0 + 1, x1 - 1, y1 - 1, scale(col, 0.5));
      } else if (o.type == kTypeDoor) {
        if (o.is_open) {
          // Open: a thin frame along the cell border.
          outline(img, x0 + 1, y0 + 1, x1 - 1, y1 - 1, std::max(1, px / 12), col);
        } else if (o.is_locked) {
          // Locked: solid, with a dark keyhole.
          fill(img, x0 + 1, y0 + 1, x1 - 1, y1 - 1, col);
          fill(img, x0 + px / 2 - m / 2 - 1, y0 + px / 3, x0 + px / 2 + m / 2 + 1, y0 + 2 * px / 3,
               {0, 0, 0});
        } else {
          // Closed: outlined panel with a handle.
          fill(img, x0 + 1, y0 + 1, x1 - 1, y1 - 1, {0, 0, 0});
          outline(img, x0 + 1, y0 + 1, x1 - 1, y1 - 1, std::max(1, px / 12), col);
          outline(img, x0 + 2 * m, y0 + 2 * m, x1 - 2 * m, y1 - 2 * m, 1, col);
          fill(img, x1 - 3 * m, y0 + px / 2 - 1, x1 - 2 * m, y0 + px / 2 + 1, col);
        }
      } else {
        // Key: a ring (bow) on top and a shaft with a bit.
        const int cx = x0 + px / 2;
        outline(img, cx - 2 * m, y0 + m, cx + 2 * m, y0 + 4 * m, std::max(1, m / 2), col);
        fill(img, cx - m / 2, y0 + 4 * m, cx + m / 2 + 1, y1 - m, col);
        fill(img, cx, y1 - 3 * m, cx + 2 * m, y1 - 2 * m, col);
        fill(img, cx, y1 - 2 * m, cx + 2 * m, y1 - m, col);
      }
    }
  }
  // Agent: a red triangle pointing along its direction.
  const int ax = world.agent_x() * px, ay = world.agent_y() * px;
  const int dir = world.agent_dir();
  for (int v = 0; v < px; ++v) {
    for (int u = 0; u < px; ++u) {
      // (fu, fv) in the agent frame: fu along the heading in [0, 1), fv across in [-0.5, 0.5).
      const double cu = (u + 0.5) / px, cv = (v + 0.5) / px;
      double along = 0, across = 0;
      switch (dir) {
        case 0:
          along = cu;
          across = cv - 0.5;
          break;
        case 1:
          along = cv;
          across = cu - 0.5;
          break;
        case 2:
          along = 1 - cu;
          across = cv - 0.5;
          break;
        default:
          along = 1 - cv;
          across = cu - 0.5;
          break;
      }
      // Triangle with base at along = 0.15 (width 0.7) and tip at along = 0.85.
      if (along < 0.15 || along > 0.85) continue;
      const double half = 0.35 * (0.85 - along) / 0.7;
      if (std::abs(across) <= half) {
        uint8_t* p = img.at(ax + u, ay + v);
        p[0] = 255;
        p[1] = 0;
        p[2] = 0;
      }
    }
  }
  return img;
}

}  // namespace rpn::envs::grid
