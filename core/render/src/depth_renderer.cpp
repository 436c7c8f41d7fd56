#include "avt/render/depth_renderer.h"

#include <epoxy/gl.h>

#include <stdexcept>
#include <string>

#include "avt/render/shaders.h"
#include "gl_program.h"

namespace avt::render {

DepthRenderer::DepthRenderer(const PinholeIntrinsics& k) : k_(k) {
  program_ = detail::LinkProgram("depth.vert", shaders::k_depth_vert, "depth.frag", shaders::k_depth_frag);
  detail::MakeFramebuffer(k_.width, k_.height, GL_R32F, GL_DEPTH_COMPONENT32F,
                          "depth rendering: the R32F framebuffer is not complete", &fbo_, &color_, &depth_rb_);
}

DepthRenderer::~DepthRenderer() {
  for (auto& m : meshes_) {
    glDeleteBuffers(1, &m.vbo);
    glDeleteBuffers(1, &m.ebo);
    glDeleteVertexArrays(1, &m.vao);
  }
  glDeleteFramebuffers(1, &fbo_);
  glDeleteRenderbuffers(1, &color_);
  glDeleteRenderbuffers(1, &depth_rb_);
  glDeleteProgram(program_);
}

int DepthRenderer::AddMesh(const geometry::Mesh& mesh) {
  GpuMesh g;
  glGenVertexArrays(1, &g.vao);
  glGenBuffers(1, &g.vbo);
  glGenBuffers(1, &g.ebo);
  glBindVertexArray(g.vao);
  glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.positions.size() * sizeof(Eigen::Vector3f)),
               mesh.positions.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Eigen::Vector3f), nullptr);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ebo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.triangles.size() * 3 * sizeof(uint32_t)),
               mesh.triangles.data(), GL_STATIC_DRAW);
  glBindVertexArray(0);
  g.indices = static_cast<int>(mesh.triangles.size() * 3);
  meshes_.push_back(g);
  return static_cast<int>(meshes_.size()) - 1;
}

void DepthRenderer::Render(const std::vector<Instance>& instances, const Eigen::Isometry3d& X_BC,
                           std::vector<float>* depth) {
  const int w = k_.width, h = k_.height;
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, w, h);
  const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  glClearBufferfv(GL_COLOR, 0, zero);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glUseProgram(program_);
  // the pinhole as a GL projection (eye space z backward, y up; pixel rows from the top)
  const double n = k_.min_depth, f = k_.max_depth;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2.0 * k_.fx / w;
  P(0, 2) = 1.0 - 2.0 * (k_.cx + 0.5) / w;
  P(1, 1) = 2.0 * k_.fy / h;
  P(1, 2) = 2.0 * (k_.cy + 0.5) / h - 1.0;
  P(2, 2) = -(f + n) / (f - n);
  P(2, 3) = -2.0 * f * n / (f - n);
  P(3, 2) = -1.0;
  const Eigen::Matrix4f Pf = P.cast<float>();
  const Eigen::Matrix4f C = X_BC.inverse().matrix().cast<float>();
  glUniformMatrix4fv(glGetUniformLocation(program_, "u_projection"), 1, GL_FALSE, Pf.data());
  glUniformMatrix4fv(glGetUniformLocation(program_, "u_camera_from_B"), 1, GL_FALSE, C.data());
  const int u_model = glGetUniformLocation(program_, "u_model");
  for (const auto& in : instances) {
    if (in.mesh < 0 || in.mesh >= static_cast<int>(meshes_.size())) continue;
    const Eigen::Matrix4f M = in.X_B.matrix().cast<float>();
    glUniformMatrix4fv(u_model, 1, GL_FALSE, M.data());
    const GpuMesh& g = meshes_[static_cast<size_t>(in.mesh)];
    glBindVertexArray(g.vao);
    glDrawElements(GL_TRIANGLES, g.indices, GL_UNSIGNED_INT, nullptr);
  }
  glBindVertexArray(0);
  depth->resize(static_cast<size_t>(w) * h);
  rows_.resize(static_cast<size_t>(w) * h);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, w, h, GL_RED, GL_FLOAT, rows_.data());
  for (int y = 0; y < h; ++y) {  // GL's rows bottom to top
    std::copy(rows_.begin() + static_cast<long>(y) * w, rows_.begin() + static_cast<long>(y + 1) * w,
              depth->begin() + static_cast<long>(h - 1 - y) * w);
  }
}

}  // namespace avt::render
