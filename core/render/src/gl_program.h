// Shader compilation and linking, with the compiler's log in the error (internal to core/render).
#pragma once

#include <epoxy/gl.h>

#include <stdexcept>
#include <string>

namespace avt::render::detail {

inline unsigned CompileShader(GLenum type, const char* name, const std::string& source) {
  const unsigned shader = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("shaders/") + name + " does not compile: " + log);
  }
  return shader;
}

inline unsigned LinkProgram(const char* vert_name, const std::string& vert, const char* frag_name, const std::string& frag) {
  const unsigned v = CompileShader(GL_VERTEX_SHADER, vert_name, vert);
  const unsigned f = CompileShader(GL_FRAGMENT_SHADER, frag_name, frag);
  const unsigned program = glCreateProgram();
  glAttachShader(program, v);
  glAttachShader(program, f);
  glLinkProgram(program);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("shaders ") + vert_name + " + " + frag_name + " do not link: " + log);
  }
  return program;
}

// A framebuffer of renderbuffers (colour + depth) of the given formats; throws `what` when GL says
// it is not complete. The names go into fbo, color, depth.
inline void MakeFramebuffer(int width, int height, GLenum color_format, GLenum depth_format, const char* what,
                            unsigned* fbo, unsigned* color, unsigned* depth) {
  glGenFramebuffers(1, fbo);
  glGenRenderbuffers(1, color);
  glGenRenderbuffers(1, depth);
  glBindRenderbuffer(GL_RENDERBUFFER, *color);
  glRenderbufferStorage(GL_RENDERBUFFER, color_format, width, height);
  glBindRenderbuffer(GL_RENDERBUFFER, *depth);
  glRenderbufferStorage(GL_RENDERBUFFER, depth_format, width, height);
  glBindFramebuffer(GL_FRAMEBUFFER, *fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, *color);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, *depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) throw std::runtime_error(what);
}

}  // namespace avt::render::detail
