// An off-screen OpenGL context from Mesa's OSMesa (llvmpipe) for the agreement test: an
// RGBA float colour buffer (no 8-bit quantisation on the GL side, GL_CLAMP_FRAGMENT_COLOR's
// default leaves float buffers unclamped), the compatibility profile (fixed-function and
// GLSL in one context), and the few GL 2+ entry points the test needs, fetched through
// OSMesaGetProcAddress (libOSMesa exports the GL 1.x ones).
#pragma once

#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <string>
#include <vector>

#include "cgpipe/core/error.hpp"

namespace cgpipe::osmesa {

#define CGPIPE_GL_FUNCTIONS(X)                                              \
  X(PFNGLCREATESHADERPROC, glCreateShader)                                  \
  X(PFNGLSHADERSOURCEPROC, glShaderSource)                                  \
  X(PFNGLCOMPILESHADERPROC, glCompileShader)                                \
  X(PFNGLGETSHADERIVPROC, glGetShaderiv)                                    \
  X(PFNGLGETSHADERINFOLOGPROC, glGetShaderInfoLog)                          \
  X(PFNGLCREATEPROGRAMPROC, glCreateProgram)                                \
  X(PFNGLATTACHSHADERPROC, glAttachShader)                                  \
  X(PFNGLLINKPROGRAMPROC, glLinkProgram)                                    \
  X(PFNGLGETPROGRAMIVPROC, glGetProgramiv)                                  \
  X(PFNGLGETPROGRAMINFOLOGPROC, glGetProgramInfoLog)                        \
  X(PFNGLUSEPROGRAMPROC, glUseProgram)                                      \
  X(PFNGLDELETEPROGRAMPROC, glDeleteProgram)                                \
  X(PFNGLDELETESHADERPROC, glDeleteShader)                                  \
  X(PFNGLGETUNIFORMLOCATIONPROC, glGetUniformLocation)                      \
  X(PFNGLUNIFORM1IPROC, glUniform1i)                                        \
  X(PFNGLUNIFORM1FPROC, glUniform1f)                                        \
  X(PFNGLUNIFORMMATRIX4FVPROC, glUniformMatrix4fv)                          \
  X(PFNGLACTIVETEXTUREPROC, glActiveTexture)                                \
  X(PFNGLGENFRAMEBUFFERSPROC, glGenFramebuffers)                            \
  X(PFNGLBINDFRAMEBUFFERPROC, glBindFramebuffer)                            \
  X(PFNGLFRAMEBUFFERTEXTURE2DPROC, glFramebufferTexture2D)                  \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, glCheckFramebufferStatus)              \
  X(PFNGLDELETEFRAMEBUFFERSPROC, glDeleteFramebuffers)                      \
  X(PFNGLCLAMPCOLORPROC, glClampColor)

struct GlFunctions {
#define CGPIPE_GL_DECLARE(type, name) type name = nullptr;
  CGPIPE_GL_FUNCTIONS(CGPIPE_GL_DECLARE)
#undef CGPIPE_GL_DECLARE
};

// One context drawing into a width x height RGBA float buffer (row 0 = bottom, OSMesa's
// default Y_UP), with a 32-bit depth buffer request (llvmpipe gives what it has; see
// depth_bits()). Throws cgpipe::Error when OSMesa cannot make it.
class GlContext {
 public:
  GlContext(int width, int height);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  int width() const { return w_; }
  int height() const { return h_; }
  // Makes the context current on its buffer (after a resize too).
  void resize(int width, int height);
  // glFinish, then the buffer: RGBA floats, row 0 = bottom.
  const std::vector<float>& finish();
  const GlFunctions& gl() const { return fn_; }
  std::string renderer() const;  // "GL_RENDERER / GL_VERSION / GLSL version"
  int depth_bits() const;

 private:
  OSMesaContext ctx_ = nullptr;
  std::vector<float> buf_;
  int w_ = 0, h_ = 0;
  GlFunctions fn_;
};

// Compiles and links a vertex + fragment program; cgpipe::Error with the info log on failure.
GLuint build_program(const GlFunctions& gl, const char* vertex_src, const char* fragment_src);

}  // namespace cgpipe::osmesa
