#include "rpn/envs/kitchen/renderer.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <malloc.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <numbers>
#include <string>
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#include <fmt/format.h>

#include "rpn/base/check.h"

namespace rpn::envs::kitchen {

namespace {

using Mat4 = std::array<float, 16>;  // column-major, as GL takes it

// Camera of docs/decisions.md K-21: yaw 180 deg, pitch -75 deg, distance 1.5 about the origin;
// vertical FOV 60 deg, aspect 320/240, near 0.01, far 100.
constexpr double kFovY = 60.0 * std::numbers::pi / 180.0;
constexpr double kNear = 0.01, kFar = 100.0;

struct Camera {
  Vec3 eye, forward, right, up;
};

Camera make_camera() {
  const double pitch = -75.0 * std::numbers::pi / 180.0, yaw = std::numbers::pi;
  // R = Rz(yaw) Rx(pitch); eye = R (0, -d, 0); up = R (0, 0, 1).
  auto rot = [&](const Vec3& v) {
    const Vec3 a{v.x, v.y * std::cos(pitch) - v.z * std::sin(pitch),
                 v.y * std::sin(pitch) + v.z * std::cos(pitch)};
    return Vec3{a.x * std::cos(yaw) - a.y * std::sin(yaw),
                a.x * std::sin(yaw) + a.y * std::cos(yaw), a.z};
  };
  Camera c;
  c.eye = rot({0, -1.5, 0});
  const Vec3 up0 = rot({0, 0, 1});
  auto norm = [](Vec3 v) { return v * (1.0 / std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z)); };
  auto cross = [](const Vec3& a, const Vec3& b) {
    return Vec3{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
  };
  c.forward = norm(Vec3{0, 0, 0} - c.eye);
  c.right = norm(cross(c.forward, up0));
  c.up = cross(c.right, c.forward);
  return c;
}

// View-projection matrix (column-major).
Mat4 view_projection() {
  const Camera c = make_camera();
  const double f = 1.0 / std::tan(kFovY / 2), aspect = double(kImageWidth) / kImageHeight;
  // Rows of the view matrix: right, up, -forward; translation -R eye.
  const double v[3][4] = {
      {c.right.x, c.right.y, c.right.z,
       -(c.right.x * c.eye.x + c.right.y * c.eye.y + c.right.z * c.eye.z)},
      {c.up.x, c.up.y, c.up.z, -(c.up.x * c.eye.x + c.up.y * c.eye.y + c.up.z * c.eye.z)},
      {-c.forward.x, -c.forward.y, -c.forward.z,
       c.forward.x * c.eye.x + c.forward.y * c.eye.y + c.forward.z * c.eye.z}};
  double p[4][4] = {};
  p[0][0] = f / aspect;
  p[1][1] = f;
  p[2][2] = (kNear + kFar) / (kNear - kFar);
  p[2][3] = 2 * kFar * kNear / (kNear - kFar);
  p[3][2] = -1;
  double vm[4][4] = {};
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 4; ++k) vm[r][k] = v[r][k];
  }
  vm[3][3] = 1;
  Mat4 out{};
  for (int r = 0; r < 4; ++r) {
    for (int col = 0; col < 4; ++col) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += p[r][k] * vm[k][col];
      out[static_cast<size_t>(col * 4 + r)] = static_cast<float>(s);
    }
  }
  return out;
}

Mat4 model_matrix(const Pose& pose) {
  const float c = static_cast<float>(std::cos(pose.yaw)),
              s = static_cast<float>(std::sin(pose.yaw));
  return {c,
          s,
          0,
          0,
          -s,
          c,
          0,
          0,
          0,
          0,
          1,
          0,
          static_cast<float>(pose.position.x),
          static_cast<float>(pose.position.y),
          static_cast<float>(pose.position.z),
          1};
}

// Shading of K-21, per vertex (Gouraud: the fragment stage only writes, which is what
// llvmpipe spends its time on): 0.6 c + 0.35 max(0, n.L) c + 0.05 spec c, L = normalize(-50, 30,
// 100); two-sided (normals face the camera). Tints: cooked -> brown (COOK_COLOR, keeping some of
// the part's brightness), cleaned -> halfway to white and drawn with alpha 0.6 over the scene,
// active -> the glowing parts take the glow colour (emissive for the stove).
constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
layout(location = 3) in float a_glow;
layout(location = 4) in int a_body;  // body index
uniform mat4 u_model[18];
uniform mat4 u_view_proj;
uniform int u_tint[18];    // 0 raw, 1 cooked, 2 cleaned
uniform int u_active[18];  // 1 when the body is activated
uniform int u_stove;       // the stove's body index: glows red, emissive; others blue
uniform vec3 u_eye;
out vec4 v_color;
flat out int v_id;
void main() {
  mat4 model = u_model[a_body];
  int tint = u_tint[a_body];
  bool stove = a_body == u_stove;
  vec3 glow_color = stove ? vec3(0.95, 0.12, 0.05) : vec3(0.0, 0.0, 0.8);
  v_id = a_body;
  vec4 w = model * vec4(a_pos, 1.0);
  gl_Position = u_view_proj * w;
  vec3 c = a_color;
  float alpha = 1.0;
  if (tint == 1) {
    float luma = dot(a_color, vec3(0.299, 0.587, 0.114));
    c = vec3(0.396, 0.263, 0.129) * (0.7 + 0.3 * luma);
  } else if (tint == 2) {
    c = mix(c, vec3(1.0), 0.5);
    alpha = 0.6;
  }
  bool glowing = u_active[a_body] == 1 && a_glow > 0.5;
  if (glowing) c = glow_color;
  vec3 n = normalize(mat3(model) * a_normal);
  if (dot(n, u_eye - w.xyz) < 0.0) n = -n;
  vec3 L = normalize(vec3(-50.0, 30.0, 100.0));
  float diffuse = max(0.0, dot(n, L));
  vec3 r = reflect(-L, n);
  float spec = pow(max(0.0, r.z), 2.0);
  vec3 shaded = min(vec3(1.0), 0.6 * c + (0.35 * diffuse + 0.05 * spec) * c);
  if (glowing && stove) shaded = c;
  v_color = vec4(shaded, alpha);
}
)";

constexpr const char* kFragmentShader = R"(#version 330 core
in vec4 v_color;
flat in int v_id;
layout(location = 0) out vec4 o_color;
void main() {
  // RGB is the colour; alpha carries the body index + 1 (0 = background) for the id pass.
  o_color = vec4(v_color.rgb, float(v_id + 1) / 255.0);
}
)";

// One process-wide EGL display (surfaceless Mesa), initialised on first use.
struct Display {
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string error;
};

Display& shared_display() {
  static Display d;
  static std::once_flag once;
  std::call_once(once, [] {
    // llvmpipe rasterises in the calling thread: rates are per core, workers scale by process.
    setenv("LP_NUM_THREADS", "0", 0);
    // llvmpipe allocates its per-frame bins with large mallocs; above glibc's mmap threshold each
    // is a fresh, zeroed mapping (page faults on every frame, about half the frame time). Keep
    // them on the heap.
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_platform_display == nullptr) {
      d.error = "EGL: eglGetPlatformDisplayEXT is not available";
      return;
    }
    EGLDisplay disp =
        get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (disp == EGL_NO_DISPLAY || eglInitialize(disp, &major, &minor) == EGL_FALSE) {
      d.error = fmt::format("EGL: no surfaceless display (error 0x{:x})", eglGetError());
      return;
    }
    d.display = disp;
  });
  return d;
}

GLuint compile(GLenum type, const char* src, std::string& log) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char buf[2048];
    glGetShaderInfoLog(s, sizeof(buf), nullptr, buf);
    log = buf;
  }
  return s;
}

}  // namespace

std::array<double, 2> project_to_pixel(const Vec3& w) {
  static const Mat4 vp = view_projection();
  const double x = vp[0] * w.x + vp[4] * w.y + vp[8] * w.z + vp[12];
  const double y = vp[1] * w.x + vp[5] * w.y + vp[9] * w.z + vp[13];
  const double h = vp[3] * w.x + vp[7] * w.y + vp[11] * w.z + vp[15];
  return {(x / h + 1) * kImageWidth / 2, (1 - y / h) * kImageHeight / 2};
}

struct Renderer::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  GLuint fbo = 0, color_rb = 0, depth_rb = 0, program = 0;
  // All bodies in one vertex and index buffer (the vertex's body index selects its uniforms), so
  // a frame is a few multi-draws without state changes between bodies (llvmpipe revalidates
  // its state on every uniform change).
  GLuint vao = 0, vbo = 0, ebo = 0;
  // Per body: its indices start at index_first; the first `closed_count` are closed,
  // outward-wound parts (drawn with back-face culling in the opaque pass), the rest two-sided.
  std::array<GLsizei, kNumObjects> index_first{}, index_count{}, closed_count{};
  GLint loc_model = -1, loc_view_proj = -1, loc_tint = -1, loc_active = -1, loc_stove = -1,
        loc_eye = -1;
  std::vector<uint8_t> rgba;  // (240 x 320 x 4) read-back, bottom row first
  Frame frame;                // the last render

  void make_current() {
    if (eglGetCurrentContext() != context) {
      RPN_CHECK(eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) == EGL_TRUE,
                "EGL: eglMakeCurrent failed (0x{:x})", eglGetError());
    }
  }

  Status init() {
    Display& d = shared_display();
    if (d.display == EGL_NO_DISPLAY) return Error{d.error};
    display = d.display;
    if (eglBindAPI(EGL_OPENGL_API) == EGL_FALSE)
      return Error{"EGL: desktop OpenGL is not available"};
    const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                              3,
                              EGL_CONTEXT_MINOR_VERSION,
                              3,
                              EGL_CONTEXT_OPENGL_PROFILE_MASK,
                              EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                              EGL_NONE};
    context = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attribs);
    if (context == EGL_NO_CONTEXT) {
      return Error{
          fmt::format("EGL: cannot create an OpenGL 3.3 core context (0x{:x})", eglGetError())};
    }
    make_current();
    RPN_RETURN_IF_ERROR(make_framebuffer());
    RPN_RETURN_IF_ERROR(make_program());
    upload_meshes();
    rgba.resize(static_cast<size_t>(kImageWidth) * kImageHeight * 4);
    if (glGetError() != GL_NO_ERROR) return Error{"OpenGL: error while creating the renderer"};
    return ok_status();
  }

  // Offscreen target: RGBA8 (colour, body index + 1 in alpha) and 24-bit depth; one attachment
  // keeps llvmpipe's clears and read-back to one buffer.
  Status make_framebuffer() {
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    auto rb = [](GLenum format) {
      GLuint r = 0;
      glGenRenderbuffers(1, &r);
      glBindRenderbuffer(GL_RENDERBUFFER, r);
      glRenderbufferStorage(GL_RENDERBUFFER, format, kImageWidth, kImageHeight);
      return r;
    };
    color_rb = rb(GL_RGBA8);
    depth_rb = rb(GL_DEPTH_COMPONENT24);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
    const GLenum bufs[1] = {GL_COLOR_ATTACHMENT0};
    glDrawBuffers(1, bufs);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      return Error{"OpenGL: the offscreen framebuffer is incomplete"};
    }
    return ok_status();
  }

  // The shader program and its uniforms' locations.
  Status make_program() {
    std::string log;
    GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader, log);
    GLuint fs = compile(GL_FRAGMENT_SHADER, kFragmentShader, log);
    if (!log.empty()) return Error{"OpenGL: shader compilation failed: " + log};
    program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint linked = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &linked);
    if (!linked) return Error{"OpenGL: shader link failed"};
    loc_model = glGetUniformLocation(program, "u_model");
    loc_view_proj = glGetUniformLocation(program, "u_view_proj");
    loc_tint = glGetUniformLocation(program, "u_tint");
    loc_active = glGetUniformLocation(program, "u_active");
    loc_stove = glGetUniformLocation(program, "u_stove");
    loc_eye = glGetUniformLocation(program, "u_eye");
    return ok_status();
  }

  // Every body's meshes in one interleaved buffer: position, normal, colour, glow flag (floats)
  // and body index; closed parts' indices first (index_first, closed_count, index_count).
  void upload_meshes() {
    struct Vertex {
      float v[10];
      int32_t body;
    };
    static_assert(sizeof(Vertex) == 44);
    std::vector<Vertex> verts;
    std::vector<uint32_t> all_idx;
    for (int i = 0; i < kNumObjects; ++i) {
      const ObjectModel model = build_model(ObjectId{i});
      std::vector<uint32_t> idx, open_idx;
      for (const auto& part : model.parts) {
        const bool closed = is_closed_outward(part.mesh);
        const auto base = static_cast<uint32_t>(verts.size());
        for (int v = 0; v < part.mesh.num_vertices(); ++v) {
          Vertex vx{};
          for (int k = 0; k < 3; ++k) {
            vx.v[k] = part.mesh.positions[static_cast<size_t>(v * 3 + k)];
            vx.v[3 + k] = part.mesh.normals[static_cast<size_t>(v * 3 + k)];
            vx.v[6 + k] = part.rgb[static_cast<size_t>(k)];
          }
          vx.v[9] = part.glows ? 1.0f : 0.0f;
          vx.body = i;
          verts.push_back(vx);
        }
        for (uint32_t t : part.mesh.indices) (closed ? idx : open_idx).push_back(base + t);
      }
      const auto u = static_cast<size_t>(i);
      index_first[u] = static_cast<GLsizei>(all_idx.size());
      closed_count[u] = static_cast<GLsizei>(idx.size());
      index_count[u] = static_cast<GLsizei>(idx.size() + open_idx.size());
      all_idx.insert(all_idx.end(), idx.begin(), idx.end());
      all_idx.insert(all_idx.end(), open_idx.begin(), open_idx.end());
    }
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(Vertex)),
                 verts.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &ebo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                 static_cast<GLsizeiptr>(all_idx.size() * sizeof(uint32_t)), all_idx.data(),
                 GL_STATIC_DRAW);
    const GLsizei stride = sizeof(Vertex);
    const int sizes[4] = {3, 3, 3, 1};
    size_t offset = 0;
    for (GLuint a = 0; a < 4; ++a) {
      glEnableVertexAttribArray(a);
      glVertexAttribPointer(a, sizes[a], GL_FLOAT, GL_FALSE, stride,
                            reinterpret_cast<const void*>(offset * sizeof(float)));
      offset += static_cast<size_t>(sizes[a]);
    }
    glEnableVertexAttribArray(4);
    glVertexAttribIPointer(4, 1, GL_INT, stride, reinterpret_cast<const void*>(10 * sizeof(float)));
    glBindVertexArray(0);
  }

  ~Impl() {
    if (context == EGL_NO_CONTEXT) return;
    make_current();
    glDeleteVertexArrays(1, &vao);
    glDeleteBuffers(1, &vbo);
    glDeleteBuffers(1, &ebo);
    glDeleteProgram(program);
    glDeleteRenderbuffers(1, &color_rb);
    glDeleteRenderbuffers(1, &depth_rb);
    glDeleteFramebuffers(1, &fbo);
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display, context);
  }

  // Index ranges of one multi-draw.
  struct Ranges {
    std::vector<GLsizei> count;
    std::vector<const void*> first;
    void clear() {
      count.clear();
      first.clear();
    }
    void add(GLsizei first_index, GLsizei n) {
      if (n == 0) return;
      count.push_back(n);
      first.push_back(
          reinterpret_cast<const void*>(static_cast<size_t>(first_index) * sizeof(uint32_t)));
    }
    void draw() const {
      if (count.empty()) return;
      glMultiDrawElements(GL_TRIANGLES, count.data(), GL_UNSIGNED_INT, first.data(),
                          static_cast<GLsizei>(count.size()));
    }
  };
  Ranges culled, two_sided, blended;

  void render(const SceneView& view, Frame& f) {
    make_current();
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, kImageWidth, kImageHeight);
    const GLfloat white_no_body[4] = {1, 1, 1, 0};
    glClearBufferfv(GL_COLOR, 0, white_no_body);
    glClear(GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
    glUseProgram(program);
    static const Mat4 vp = view_projection();
    glUniformMatrix4fv(loc_view_proj, 1, GL_FALSE, vp.data());
    const Camera cam = make_camera();
    glUniform3f(loc_eye, static_cast<float>(cam.eye.x), static_cast<float>(cam.eye.y),
                static_cast<float>(cam.eye.z));
    std::array<float, 16 * kNumObjects> models{};
    std::array<GLint, kNumObjects> tints{}, actives{};
    for (size_t u = 0; u < kNumObjects; ++u) {
      const Mat4 m = model_matrix(view.poses[u]);
      std::copy(m.begin(), m.end(), models.begin() + static_cast<std::ptrdiff_t>(u * 16));
      tints[u] = static_cast<GLint>(view.looks[u].tint);
      actives[u] = view.looks[u].active ? 1 : 0;
    }
    glUniformMatrix4fv(loc_model, kNumObjects, GL_FALSE, models.data());
    glUniform1iv(loc_tint, kNumObjects, tints.data());
    glUniform1iv(loc_active, kNumObjects, actives.data());
    glUniform1i(loc_stove, kStove.index);
    glBindVertexArray(vao);
    // Opaque bodies first, then the cleaned (semi-transparent) ones blended over them with a
    // constant alpha of 0.6; the alpha channel (the id) is replaced, never blended. Back faces
    // of closed parts are culled in the opaque pass only (they are always behind the same
    // part's front faces); a blended body keeps both layers.
    // The table last: the depth test then rejects its hidden fragments before shading.
    culled.clear();
    two_sided.clear();
    blended.clear();
    for (int k = 1; k <= kNumObjects; ++k) {
      const auto u = static_cast<size_t>(k % kNumObjects);
      const auto& look = view.looks[u];
      if (!look.visible || look.tint == BodyLook::Tint::kCleaned) continue;
      culled.add(index_first[u], closed_count[u]);
      two_sided.add(index_first[u] + closed_count[u], index_count[u] - closed_count[u]);
    }
    for (size_t u = 0; u < kNumObjects; ++u) {
      const auto& look = view.looks[u];
      if (look.visible && look.tint == BodyLook::Tint::kCleaned) {
        blended.add(index_first[u], index_count[u]);
      }
    }
    glDisable(GL_BLEND);
    glEnable(GL_CULL_FACE);
    culled.draw();
    glDisable(GL_CULL_FACE);
    two_sided.draw();
    glEnable(GL_BLEND);
    glBlendColor(0, 0, 0, 0.6f);
    glBlendFuncSeparate(GL_CONSTANT_ALPHA, GL_ONE_MINUS_CONSTANT_ALPHA, GL_ONE, GL_ZERO);
    blended.draw();
    glDisable(GL_BLEND);
    glBindVertexArray(0);

    // Read back, flipping to row 0 at the top.
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, kImageWidth, kImageHeight, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    const GLenum err = glGetError();
    RPN_CHECK(err == GL_NO_ERROR, "OpenGL error 0x{:x} while rendering", err);
    if (f.rgb.width != kImageWidth || f.rgb.height != kImageHeight) {
      f.rgb = Image(kImageWidth, kImageHeight);
    }
    f.ids.resize(static_cast<size_t>(kImageWidth) * kImageHeight);
    const uint8_t* __restrict in = rgba.data();
    uint8_t* __restrict out = f.rgb.rgb.data();
    int32_t* __restrict out_ids = f.ids.data();
    // Each pixel is copied as 4 bytes (RGBA) whose alpha byte the next pixel overwrites; only
    // the image's last pixel is copied byte by byte (its 4th byte would fall past the end).
    const size_t num_pixels = static_cast<size_t>(kImageWidth) * kImageHeight;
    for (int y = 0; y < kImageHeight; ++y) {
      const size_t src = static_cast<size_t>(kImageHeight - 1 - y) * kImageWidth;
      const size_t dst = static_cast<size_t>(y) * kImageWidth;
      for (int x = 0; x < kImageWidth; ++x) {
        const uint8_t* p = in + (src + x) * 4;
        uint8_t* q = out + (dst + x) * 3;
        if (dst + x + 1 < num_pixels) {
          std::memcpy(q, p, 4);
        } else {
          q[0] = p[0];
          q[1] = p[1];
          q[2] = p[2];
        }
        out_ids[dst + x] = static_cast<int32_t>(p[3]) - 1;
      }
    }
    // Release the context so the env may move to another thread (rpn generate's workers).
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;

Result<std::unique_ptr<Renderer>> Renderer::create() {
  std::unique_ptr<Renderer> r(new Renderer());
  auto st = r->impl_->init();
  if (!st.ok()) return st.error();
  return r;
}

const Frame& Renderer::render(const SceneView& view) {
  impl_->render(view, impl_->frame);
  return impl_->frame;
}

}  // namespace rpn::envs::kitchen
