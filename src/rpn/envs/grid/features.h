#pragma once
// What the grid world looks like to the symbolic layer, the networks and other tools:
//   symbolic state (G-16)         (N x 5) 0/1: [is_locked, is_open, on, holding, missing]
//   feature rows (G-16)           (N x F) 0/1, F = 69 (DoorKey) / 101 (RoomGoal)
//   grid encoding (G-9)           (W x H x 3) minigrid (type, colour, state), agent (255, dir, 0)
//   ASCII and RGB renders (G-11); rule IDs: docs/decisions.md.

#include <cstdint>
#include <string>
#include <vector>

#include "rpn/base/image.h"
#include "rpn/envs/grid/world.h"

namespace rpn::envs::grid {

// (N x 5) written to out (resized). `on` fires when the agent stands on the object's cell (also
// an open door); a missing object has only `missing` set.
void symbolic_state(const GridWorld& world, std::vector<uint8_t>* out);

// (N x F) feature rows written to out (resized to N * F), F = 10 + 6 + 3 + 4 * max_fov + 2:
// type one-hot (10), colour one-hot (6), is_open, is_locked, held, then one-hots of the object's
// offset in the agent's frame: L (cells to the agent's left) at 19 + max_fov + L and Fw (cells
// ahead) at 20 + 3 * max_fov + Fw. Held objects have no position bits; missing ones are all 0.
void feature_rows(const GridWorld& world, int max_fov, std::vector<uint8_t>* out);

// The object's offset (L, Fw) in the agent's frame (G-16).
struct EgoOffset {
  int left = 0;
  int forward = 0;
};
EgoOffset ego_offset(const GridWorld& world, int x, int y);

// (W x H x 3), indexed [x][y][channel]: (type, colour, state) with the minigrid indices; an empty
// cell is (1, 0, 0), a wall (2, 5, 0); door state 0 open / 1 closed / 2 locked; the agent's cell
// is overwritten by (255, dir, 0).
std::vector<uint8_t> grid_encoding(const GridWorld& world);

// Two characters per cell, rows separated by '\n' (G-11): "WG" wall, "D"/"L" + colour
// initial a closed / locked door, "__" an open door, "K"+c key, "F"+c floor, ">>" "VV" "<<" "^^"
// the agent by direction, "  " empty.
std::string render_ascii(const GridWorld& world);

// RGB picture with `cell_px` pixels per cell: grey walls; doors in their colour (closed: outlined
// with a handle, locked: filled with a dark keyhole, open: outline only); keys; floor tiles as
// tinted squares; the agent as a red triangle pointing its direction.
Image render_rgb(const GridWorld& world, int cell_px = 24);

}  // namespace rpn::envs::grid
