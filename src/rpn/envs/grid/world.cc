#include "rpn/envs/grid/world.h"

#include "rpn/base/check.h"
#include "rpn/base/hash.h"

namespace rpn::envs::grid {

GridWorld::GridWorld(int width, int height)
    : width_(width), height_(height), cells_(static_cast<size_t>(width * height)) {
  RPN_CHECK(width >= 3 && height >= 3, "grid {}x{} is too small", width, height);
  for (int x = 0; x < width; ++x) {
    set_wall(x, 0, true);
    set_wall(x, height - 1, true);
  }
  for (int y = 0; y < height; ++y) {
    set_wall(0, y, true);
    set_wall(width - 1, y, true);
  }
}

void GridWorld::set_wall(int x, int y, bool wall) {
  RPN_CHECK(in_bounds(x, y), "cell ({}, {}) outside the {}x{} grid", x, y, width_, height_);
  Cell& c = cells_[static_cast<size_t>(cell_index(x, y))];
  RPN_CHECK(!wall || c.object < 0, "wall on occupied cell ({}, {})", x, y);
  c.wall = wall;
}

int GridWorld::add_object(const GridObject& object) {
  const int i = num_objects();
  objects_.push_back(object);
  GridObject& o = objects_.back();
  if (o.x >= 0) {
    const int x = o.x, y = o.y;
    o.x = o.y = -1;
    place_object(i, x, y);
  } else if (o.carried) {
    o.carried = false;
    give(i);
  }
  return i;
}

void GridWorld::place_object(int i, int x, int y) {
  RPN_CHECK(in_bounds(x, y) && is_empty(x, y), "cannot place object {} on ({}, {})", i, x, y);
  GridObject& o = objects_[static_cast<size_t>(i)];
  if (o.x >= 0) cells_[static_cast<size_t>(cell_index(o.x, o.y))].object = -1;
  if (o.carried) {
    o.carried = false;
    carrying_ = -1;
  }
  o.missing = false;
  o.x = x;
  o.y = y;
  cells_[static_cast<size_t>(cell_index(x, y))].object = static_cast<int16_t>(i);
}

bool GridWorld::is_empty(int x, int y) const {
  const Cell& c = cell(x, y);
  return !c.wall && c.object < 0;
}

bool GridWorld::can_stand(int x, int y) const {
  const Cell& c = cell(x, y);
  if (c.wall) return false;
  if (c.object < 0) return true;
  const GridObject& o = objects_[static_cast<size_t>(c.object)];
  return o.type == kTypeFloor || (o.type == kTypeDoor && o.is_open);
}

void GridWorld::set_agent(int x, int y, int dir) {
  RPN_CHECK(in_bounds(x, y) && dir >= 0 && dir < 4, "bad agent pose ({}, {}, {})", x, y, dir);
  agent_x_ = x;
  agent_y_ = y;
  agent_dir_ = dir;
}

void GridWorld::give(int i) {
  RPN_CHECK(carrying_ < 0, "the agent already carries object {}", carrying_);
  GridObject& o = objects_[static_cast<size_t>(i)];
  if (o.x >= 0) cells_[static_cast<size_t>(cell_index(o.x, o.y))].object = -1;
  o.x = o.y = -1;
  o.carried = true;
  o.missing = false;
  carrying_ = i;
}

StepInfo GridWorld::step(int action) {
  RPN_CHECK(action >= 0 && action < kNumActions, "action {} outside [0, {})", action, kNumActions);
  ++step_count_;
  StepInfo info;
  const int fx = front_x(), fy = front_y();
  const bool front_ok = in_bounds(fx, fy);
  switch (action) {
    case kLeft:
      agent_dir_ = (agent_dir_ + 3) % 4;
      break;
    case kRight:
      agent_dir_ = (agent_dir_ + 1) % 4;
      break;
    case kForward:
      // Move onto an empty cell, a floor tile or an open door; otherwise stay (stuck).
      if (front_ok && can_stand(fx, fy)) {
        agent_x_ = fx;
        agent_y_ = fy;
      } else {
        info.stuck = true;
      }
      break;
    case kPickup: {
      // A key in front: taken when the hand is empty; a full hand does nothing and is not stuck.
      const int o = front_ok ? object_at(fx, fy) : -1;
      if (o >= 0 && objects_[static_cast<size_t>(o)].type == kTypeKey) {
        if (carrying_ < 0) give(o);
      } else {
        info.stuck = true;
      }
      break;
    }
    case kDrop:
      if (front_ok && is_empty(fx, fy) && carrying_ >= 0) {
        place_object(carrying_, fx, fy);
      } else {
        info.stuck = true;
      }
      break;
    case kToggle: {
      if (!front_ok || is_empty(fx, fy)) {
        info.stuck = true;
        break;
      }
      const int o = object_at(fx, fy);
      if (o < 0) break;  // a wall: nothing happens
      GridObject& obj = objects_[static_cast<size_t>(o)];
      if (obj.type != kTypeDoor) break;  // keys and floors: nothing happens
      if (obj.is_locked) {
        // The carried key of the door's colour unlocks and opens it in one step and is deleted.
        if (carrying_ >= 0) {
          GridObject& key = objects_[static_cast<size_t>(carrying_)];
          if (key.type == kTypeKey && key.colour == obj.colour) {
            obj.is_locked = false;
            obj.is_open = true;
            key.carried = false;
            key.missing = true;
            carrying_ = -1;
          }
        }
      } else {
        obj.is_open = !obj.is_open;
      }
      break;
    }
    default:  // kDone: nothing happens
      break;
  }
  return info;
}

uint64_t GridWorld::hash() const {
  Hasher h;
  h.add(width_);
  h.add(height_);
  for (const Cell& c : cells_) {
    h.add(static_cast<uint8_t>(c.wall));
    h.add(c.object);
  }
  for (const GridObject& o : objects_) {
    h.add(o.type);
    h.add(o.colour);
    h.add(o.x);
    h.add(o.y);
    h.add(static_cast<uint8_t>(o.is_open));
    h.add(static_cast<uint8_t>(o.is_locked));
    h.add(static_cast<uint8_t>(o.carried));
    h.add(static_cast<uint8_t>(o.missing));
  }
  h.add(agent_x_);
  h.add(agent_y_);
  h.add(agent_dir_);
  h.add(carrying_);
  return h.digest();
}

}  // namespace rpn::envs::grid
