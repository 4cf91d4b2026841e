#include "render/gl_backend.hpp"

#include <climits>
#include <algorithm>
#include <cstring>
#include <malloc.h>
#include <stdexcept>
#include <vector>

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>  // includes GL/gl.h and GL/glext.h (core entry points exported by libOSMesa)

namespace breaksim::render {
namespace {

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_color;
layout(location = 3) in vec4 a_edge;
uniform mat4 u_mvp;
uniform vec3 u_light_world;
uniform float u_ambient;
flat out vec3 v_color;
out vec3 v_edge;
void main() {
  gl_Position = u_mvp * vec4(a_position, 1.0);
  float lambert = max(dot(normalize(a_normal), u_light_world), 0.0);
  v_color = a_color.rgb * (u_ambient + (1.0 - u_ambient) * lambert);
  v_edge = a_edge.xyz;
}
)";

// Edge darkening from the edge coordinates: e / fwidth(e) is the distance to the edge in pixels.
const char* kFragmentShader = R"(#version 330 core
flat in vec3 v_color;
in vec3 v_edge;
uniform float u_half_width;
uniform float u_darkening;
out vec4 o_color;
void main() {
  vec3 d = v_edge / max(fwidth(v_edge), vec3(1e-6));
  float dist = min(min(d.x, d.y), d.z);
  float edge = u_half_width > 0.0 ? 1.0 - smoothstep(u_half_width - 0.5, u_half_width + 0.5, dist) : 0.0;
  o_color = vec4(v_color * (1.0 - u_darkening * edge), 1.0);
}
)";

GLuint compile(GLenum type, const char* src) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("renderer: shader compilation failed: ") + log);
  }
  return s;
}

}  // namespace

struct GlRenderer::Impl {
  int width = 0, height = 0;  // output image
  int ss = 1;                 // supersampling factor
  int bw = 0, bh = 0;         // drawing buffer: ss * (width, height)
  OSMesaContext ctx = nullptr;
  std::vector<std::uint8_t> buffer;  // RGBA, bottom-up rows (OpenGL convention)
  GLuint program = 0, vao = 0, vbo = 0;
  GLint u_mvp = -1, u_light = -1, u_ambient = -1, u_half_width = -1, u_darkening = -1;
  std::size_t vbo_capacity = 0;

  void make_current() {
    if (!OSMesaMakeCurrent(ctx, buffer.data(), GL_UNSIGNED_BYTE, bw, bh))
      throw std::runtime_error("renderer: OSMesaMakeCurrent failed");
  }
  // Releases the GL objects and the context (also when the constructor fails half-way).
  ~Impl() {
    if (!ctx) return;
    if (OSMesaMakeCurrent(ctx, buffer.data(), GL_UNSIGNED_BYTE, bw, bh)) {
      if (vbo) glDeleteBuffers(1, &vbo);
      if (vao) glDeleteVertexArrays(1, &vao);
      if (program) glDeleteProgram(program);
    }
    OSMesaDestroyContext(ctx);
  }
};

GlRenderer::GlRenderer(int width, int height, int supersample) : impl_(std::make_unique<Impl>()) {
  if (width < 16 || height < 16 || supersample < 1 || supersample > 4 || width * supersample > 8192 ||
      height * supersample > 8192)
    throw std::invalid_argument("GlRenderer: size must be 16..8192 px (times supersample 1..4)");
  Impl& m = *impl_;
  m.width = width;
  m.height = height;
  m.ss = supersample;
  m.bw = width * supersample;
  m.bh = height * supersample;
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  m.ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!m.ctx) throw std::runtime_error("renderer: OSMesa could not create an OpenGL 3.3 core-profile context");
  m.buffer.resize(4 * static_cast<std::size_t>(m.bw) * m.bh);
  m.make_current();

  const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader), fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
  m.program = glCreateProgram();
  glAttachShader(m.program, vs);
  glAttachShader(m.program, fs);
  glLinkProgram(m.program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(m.program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(m.program, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("renderer: shader link failed: ") + log);
  }
  m.u_mvp = glGetUniformLocation(m.program, "u_mvp");
  m.u_light = glGetUniformLocation(m.program, "u_light_world");
  m.u_ambient = glGetUniformLocation(m.program, "u_ambient");
  m.u_half_width = glGetUniformLocation(m.program, "u_half_width");
  m.u_darkening = glGetUniformLocation(m.program, "u_darkening");

  glGenVertexArrays(1, &m.vao);
  glBindVertexArray(m.vao);
  glGenBuffers(1, &m.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
  const GLsizei stride = sizeof(Vertex);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, position)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, normal)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride, reinterpret_cast<void*>(offsetof(Vertex, color)));
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride, reinterpret_cast<void*>(offsetof(Vertex, edge)));
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);  // faces are CCW seen from outside
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  glViewport(0, 0, m.bw, m.bh);
}

GlRenderer::~GlRenderer() = default;

int GlRenderer::width() const { return impl_->width; }
int GlRenderer::height() const { return impl_->height; }

std::string GlRenderer::description() const {
  impl_->make_current();
  const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const char* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(r ? r : "?") + " / " + (v ? v : "?");
}

void GlRenderer::draw(const RenderScene& sc) {
  Impl& m = *impl_;
  if (sc.width != m.width || sc.height != m.height || sc.supersample != m.ss)
    throw std::invalid_argument("GlRenderer: scene size or supersampling differs from the renderer's");
  m.make_current();
  glClearColor(sc.background.r / 255.f, sc.background.g / 255.f, sc.background.b / 255.f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  const std::size_t n = sc.triangle_count() * 3;
  if (n > 0) {
    glUseProgram(m.program);
    glBindVertexArray(m.vao);
    glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
    const std::size_t bytes = n * sizeof(Vertex);
    if (bytes > m.vbo_capacity) {
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), nullptr, GL_STREAM_DRAW);
      m.vbo_capacity = bytes;
    }
    glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(bytes), sc.vertices.data());
    const Eigen::Matrix4f mvp = (sc.camera.projection * sc.camera.view).cast<float>();  // column-major
    glUniformMatrix4fv(m.u_mvp, 1, GL_FALSE, mvp.data());
    const Eigen::Vector3f L = sc.light.direction_world.normalized().cast<float>();
    glUniform3f(m.u_light, L.x(), L.y(), L.z());
    glUniform1f(m.u_ambient, static_cast<float>(sc.light.ambient));
    glUniform1f(m.u_half_width, static_cast<float>(sc.edge_width * m.ss / 2));
    glUniform1f(m.u_darkening, static_cast<float>(sc.edge_darkening));
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(n));
  }
  glFinish();
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) throw std::runtime_error("renderer: OpenGL error " + std::to_string(err));
}

Image GlRenderer::render(const RenderScene& sc) {
  draw(sc);
  const Impl& m = *impl_;
  Image img(m.width, m.height);
  // The OSMesa buffer is bottom-up: row 0 is the bottom of the image. With supersampling, each
  // output pixel is the mean of an ss x ss block.
  const int ss = m.ss, n = ss * ss;
  for (int y = 0; y < m.height; ++y) {
    std::uint8_t* dst = &img.pixels[3 * static_cast<std::size_t>(y) * m.width];
    if (ss == 1) {
      const std::uint8_t* src = &m.buffer[4 * static_cast<std::size_t>(m.height - 1 - y) * m.width];
      for (int x = 0; x < m.width; ++x) {
        dst[3 * x] = src[4 * x];
        dst[3 * x + 1] = src[4 * x + 1];
        dst[3 * x + 2] = src[4 * x + 2];
      }
      continue;
    }
    for (int x = 0; x < m.width; ++x) {
      unsigned sum[3] = {0, 0, 0};
      for (int j = 0; j < ss; ++j) {
        const std::uint8_t* src = &m.buffer[4 * (static_cast<std::size_t>(m.bh - 1 - (y * ss + j)) * m.bw + x * ss)];
        for (int i = 0; i < ss; ++i)
          for (int c = 0; c < 3; ++c) sum[c] += src[4 * i + c];
      }
      for (int c = 0; c < 3; ++c) dst[3 * x + c] = static_cast<std::uint8_t>((sum[c] + n / 2) / n);
    }
  }
  draw_overlay(img, sc.overlay);
  return img;
}

void retain_freed_memory(std::size_t bytes) {
  mallopt(M_TRIM_THRESHOLD, static_cast<int>(std::min<std::size_t>(bytes, INT_MAX)));
  // Blocks up to 256 MB (vertex buffers, images) from the heap too, not from fresh mmaps.
  mallopt(M_MMAP_THRESHOLD, static_cast<int>(std::min<std::size_t>(bytes, std::size_t(256) << 20)));
}

void draw_overlay(Image& img, const Overlay& o) {
  for (const OverlayRect& r : o.rects) img.fill_rect(r.x, r.y, r.w, r.h, r.color);
  for (const OverlayText& t : o.texts) draw_text(img, t.x, t.y, t.text, t.color, t.scale);
}

}  // namespace breaksim::render
