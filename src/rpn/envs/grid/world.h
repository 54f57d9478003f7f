#pragma once
// The mutable state of one grid-world instance and its step semantics (docs/decisions.md G-13).
//
// Conventions (G-13): cell (x, y), x = column from the left, y = row from the top; cells are
// stored row-major (y * width + x). Agent direction 0 = east (+x), 1 = south (+y), 2 = west,
// 3 = north. Objects are the domain's objects in entity order; object i is entity i.

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

namespace rpn::envs::grid {

// Minigrid object-type indices (G-13), used in features and the grid_state export.
inline constexpr uint8_t kTypeUnseen = 0;
inline constexpr uint8_t kTypeEmpty = 1;
inline constexpr uint8_t kTypeWall = 2;
inline constexpr uint8_t kTypeFloor = 3;
inline constexpr uint8_t kTypeDoor = 4;
inline constexpr uint8_t kTypeKey = 5;
inline constexpr int kNumTypeIndices = 10;

// Minigrid colour indices (red 0, green 1, blue 2, purple 3, yellow 4, grey 5).
inline constexpr int kNumColours = 6;
inline constexpr uint8_t kColourGrey = 5;
// The task / entity colour order [red, green, blue, yellow, purple, grey] (G-13) mapped
// to minigrid colour indices.
inline constexpr std::array<uint8_t, kNumColours> kTaskColourIndex = {0, 1, 2, 4, 3, 5};
// Colour names by task order.
inline constexpr std::array<std::string_view, kNumColours> kTaskColourName = {
    "red", "green", "blue", "yellow", "purple", "grey"};
// Colour names by minigrid colour index.
inline constexpr std::array<std::string_view, kNumColours> kColourName = {
    "red", "green", "blue", "purple", "yellow", "grey"};

// Primitive actions (G-13).
enum Action : int {
  kLeft = 0,
  kRight = 1,
  kForward = 2,
  kPickup = 3,
  kDrop = 4,
  kToggle = 5,
  kDone = 6,
};
inline constexpr int kNumActions = 7;

// Direction vectors by dir 0..3.
inline constexpr std::array<int, 4> kDirDx = {1, 0, -1, 0};
inline constexpr std::array<int, 4> kDirDy = {0, 1, 0, -1};

struct GridObject {
  uint8_t type = kTypeKey;  // kTypeDoor, kTypeKey or kTypeFloor
  uint8_t colour = 0;       // minigrid colour index
  int x = -1, y = -1;       // position; (-1, -1) when carried or missing
  bool is_open = false;     // doors only
  bool is_locked = false;   // doors only; never both open and locked
  bool carried = false;
  bool missing = false;  // a key consumed by unlocking its door: in neither grid nor hand
};

// A cell: wall flag plus the index of the object on it (-1 none). At most one object per cell.
struct Cell {
  bool wall = false;
  int16_t object = -1;
};

struct StepInfo {
  bool stuck = false;  // the fork's `stuck` flag (G-13); informational
};

class GridWorld {
 public:
  GridWorld() = default;
  // An empty grid with a wall ring on the border, agent at (1, 1) facing east.
  GridWorld(int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  int cell_index(int x, int y) const { return y * width_ + x; }
  bool in_bounds(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }
  const Cell& cell(int x, int y) const { return cells_[static_cast<size_t>(cell_index(x, y))]; }

  void set_wall(int x, int y, bool wall);
  // Appends an object (placed at (x, y), or carried/missing when x < 0); returns its index.
  // Precondition: the target cell is free of walls and objects.
  int add_object(const GridObject& object);
  // Moves object i onto (x, y) (removing it from the hand if carried). Precondition: cell free.
  void place_object(int i, int x, int y);
  const std::vector<GridObject>& objects() const { return objects_; }
  const GridObject& object(int i) const { return objects_[static_cast<size_t>(i)]; }
  GridObject& mutable_object(int i) { return objects_[static_cast<size_t>(i)]; }
  int num_objects() const { return static_cast<int>(objects_.size()); }

  // Cell queries.
  bool is_empty(int x, int y) const;   // no wall, no object
  bool can_stand(int x, int y) const;  // empty, a floor tile, or an open door
  int object_at(int x, int y) const { return cell(x, y).object; }

  // Agent pose and hand.
  int agent_x() const { return agent_x_; }
  int agent_y() const { return agent_y_; }
  int agent_dir() const { return agent_dir_; }
  int carrying() const { return carrying_; }  // object index or -1
  void set_agent(int x, int y, int dir);
  // Makes the agent carry object i (taking it off the grid). Precondition: hand empty.
  void give(int i);
  int front_x() const { return agent_x_ + kDirDx[static_cast<size_t>(agent_dir_)]; }
  int front_y() const { return agent_y_ + kDirDy[static_cast<size_t>(agent_dir_)]; }

  // One primitive action with the fork's semantics (G-13), including the deletion of a key
  // that unlocks its door.
  StepInfo step(int action);
  int step_count() const { return step_count_; }

  // A 64-bit hash of the full state (cells, objects, agent), for determinism pins.
  uint64_t hash() const;

 private:
  int width_ = 0, height_ = 0;
  std::vector<Cell> cells_;  // (height x width) row-major
  std::vector<GridObject> objects_;
  int agent_x_ = 1, agent_y_ = 1, agent_dir_ = 0;
  int carrying_ = -1;
  int step_count_ = 0;
};

}  // namespace rpn::envs::grid
