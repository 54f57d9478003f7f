#pragma once
// The kitchen's OpenGL renderer (docs/decisions.md K-21): surfaceless EGL, a GL 3.3 core context
// (Mesa llvmpipe on CPU), 320x240 RGB with the camera and lighting of K-21, and an object-id pass
// (per pixel, the index of the nearest body, -1 for background) for bounding boxes. EGL and GL stay
// behind the PIMPL.

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "rpn/base/image.h"
#include "rpn/base/result.h"
#include "rpn/envs/kitchen/geometry.h"
#include "rpn/envs/kitchen/objects.h"

namespace rpn::envs::kitchen {

inline constexpr int kImageWidth = 320;
inline constexpr int kImageHeight = 240;

// How a body looks right now (K-19, K-21).
struct BodyLook {
  enum class Tint : uint8_t { kRaw, kCooked, kCleaned } tint = Tint::kRaw;
  bool active = false;  // an active stove glows red, an active sink turns blue
  bool visible = true;
};

struct SceneView {
  std::array<Pose, kNumObjects> poses;
  std::array<BodyLook, kNumObjects> looks;
};

struct Frame {
  Image rgb;                 // (240 x 320 x 3), row 0 at the top
  std::vector<int32_t> ids;  // (240 x 320) body index of the nearest fragment, -1 = background
};

// Camera of K-21: world point -> (col, row) pixel, for tests and fixtures.
std::array<double, 2> project_to_pixel(const Vec3& world);

class Renderer {
 public:
  // Errors (one line) when no EGL display or GL 3.3 core context can be created.
  static Result<std::unique_ptr<Renderer>> create();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // The frame stays valid (and its buffers are reused) until the next render.
  const Frame& render(const SceneView& view);

 private:
  Renderer();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rpn::envs::kitchen
