// The OSMesa context of gl_context.hpp.
#include "gl_context.hpp"

namespace cgpipe::osmesa {

GlContext::GlContext(int width, int height) {
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 32, OSMESA_STENCIL_BITS, 0,
                         OSMESA_PROFILE, OSMESA_COMPAT_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                         OSMESA_CONTEXT_MINOR_VERSION, 0, 0};
  ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx_) fail("OSMesa: cannot create a GL 3.0 compatibility context");
  resize(width, height);
#define CGPIPE_GL_LOAD(type, name)                                          \
  fn_.name = reinterpret_cast<type>(OSMesaGetProcAddress(#name));           \
  if (!fn_.name) fail("OSMesa: no entry point {}", #name);
  CGPIPE_GL_FUNCTIONS(CGPIPE_GL_LOAD)
#undef CGPIPE_GL_LOAD
}

GlContext::~GlContext() {
  if (ctx_) OSMesaDestroyContext(ctx_);
}

void GlContext::resize(int width, int height) {
  w_ = width;
  h_ = height;
  buf_.assign(size_t(width) * size_t(height) * 4, 0.0f);
  if (!OSMesaMakeCurrent(ctx_, buf_.data(), GL_FLOAT, width, height))
    fail("OSMesa: cannot bind a {}x{} float buffer", width, height);
}

const std::vector<float>& GlContext::finish() {
  glFinish();
  return buf_;
}

std::string GlContext::renderer() const {
  auto str = [](GLenum e) {
    const GLubyte* s = glGetString(e);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return str(GL_RENDERER) + " / " + str(GL_VERSION) + " / GLSL " + str(GL_SHADING_LANGUAGE_VERSION);
}

int GlContext::depth_bits() const {
  GLint v = 0;
  glGetIntegerv(GL_DEPTH_BITS, &v);
  return v;
}

namespace {
GLuint compile(const GlFunctions& gl, GLenum kind, const char* src) {
  GLuint s = gl.glCreateShader(kind);
  gl.glShaderSource(s, 1, &src, nullptr);
  gl.glCompileShader(s);
  GLint ok = 0;
  gl.glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    gl.glGetShaderInfoLog(s, sizeof log, nullptr, log);
    gl.glDeleteShader(s);
    fail("GLSL compile error: {}", log);
  }
  return s;
}
}  // namespace

GLuint build_program(const GlFunctions& gl, const char* vertex_src, const char* fragment_src) {
  GLuint vs = compile(gl, GL_VERTEX_SHADER, vertex_src);
  GLuint fs = compile(gl, GL_FRAGMENT_SHADER, fragment_src);
  GLuint p = gl.glCreateProgram();
  gl.glAttachShader(p, vs);
  gl.glAttachShader(p, fs);
  gl.glLinkProgram(p);
  gl.glDeleteShader(vs);
  gl.glDeleteShader(fs);
  GLint ok = 0;
  gl.glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    gl.glGetProgramInfoLog(p, sizeof log, nullptr, log);
    gl.glDeleteProgram(p);
    fail("GLSL link error: {}", log);
  }
  return p;
}

}  // namespace cgpipe::osmesa
