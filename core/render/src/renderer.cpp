#include "avt/render/renderer.h"

#include <epoxy/gl.h>
#include <stb_easy_font.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "avt/render/shaders.h"
#include "gl_program.h"

namespace avt::render {

namespace {

// The version line stays first; the colormap function goes right after it.
std::string WithColormap(const char* source) {
  std::string s(source);
  const size_t line = s.find('\n');
  return s.substr(0, line + 1) + shaders::k_colormap_glsl + s.substr(line + 1);
}

geometry::Mesh UnitSphere() {
  geometry::Mesh m;
  constexpr int kRings = 12, kSegments = 24;
  for (int r = 0; r <= kRings; ++r) {
    const double theta = M_PI * r / kRings;
    for (int s = 0; s <= kSegments; ++s) {
      const double phi = 2.0 * M_PI * s / kSegments;
      const Eigen::Vector3f p(static_cast<float>(std::sin(theta) * std::cos(phi)),
                              static_cast<float>(std::sin(theta) * std::sin(phi)), static_cast<float>(std::cos(theta)));
      m.positions.push_back(p);
      m.normals.push_back(p);
    }
  }
  for (int r = 0; r < kRings; ++r) {
    for (int s = 0; s < kSegments; ++s) {
      const uint32_t a = static_cast<uint32_t>(r * (kSegments + 1) + s), b = a + kSegments + 1;
      m.triangles.push_back({a, b, a + 1});
      m.triangles.push_back({a + 1, b, b + 1});
    }
  }
  return m;
}

// Positions and normals, interleaved (x y z nx ny nz), into `vbo` as attributes 0 and 1 of the
// bound vertex array.
void UploadPositionsNormals(unsigned vbo, const std::vector<float>& data) {
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
}

void SetMatrix(unsigned program, const char* name, const Eigen::Matrix4f& m) {
  glUniformMatrix4fv(glGetUniformLocation(program, name), 1, GL_FALSE, m.data());
}

}  // namespace

const char* CloudPathName(CloudPath path) { return path == CloudPath::kSplat ? "splat" : "points"; }

Renderer::Renderer(bool software) : software_(software), path_(software ? CloudPath::kSplat : CloudPath::kPoints) {
  mesh_program_ = detail::LinkProgram("mesh.vert", shaders::k_mesh_vert, "mesh.frag", shaders::k_mesh_frag);
  points_program_ = detail::LinkProgram("points.vert", shaders::k_points_vert, "points.frag", WithColormap(shaders::k_points_frag));
  overlay_program_ =
      detail::LinkProgram("overlay.vert", shaders::k_overlay_vert, "overlay.frag", WithColormap(shaders::k_overlay_frag));
  splat_program_ = detail::LinkProgram("splat.vert", shaders::k_splat_vert, "splat.frag", WithColormap(shaders::k_splat_frag));
  glGenVertexArrays(1, &splat_vao_);
  sphere_ = AddMesh(UnitSphere());
  glGenVertexArrays(1, &cloud_vao_);
  glGenBuffers(1, &cloud_vbo_);
  glBindVertexArray(cloud_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, cloud_vbo_);
  glBindVertexArray(0);
  glGenVertexArrays(1, &lines_vao_);
  glGenBuffers(1, &lines_vbo_);
  glBindVertexArray(lines_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, lines_vbo_);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
  glVertexAttrib3f(1, 0.0f, 0.0f, 1.0f);
  glGenVertexArrays(1, &overlay_vao_);
  glGenBuffers(1, &overlay_vbo_);
  glBindVertexArray(overlay_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, overlay_vbo_);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, 3 * sizeof(float), reinterpret_cast<void*>(2 * sizeof(float)));
  glBindVertexArray(0);
}

Renderer::~Renderer() {
  for (auto& m : meshes_) {
    glDeleteBuffers(1, &m.vbo);
    glDeleteBuffers(1, &m.ebo);
    glDeleteVertexArrays(1, &m.vao);
  }
  for (auto& m : colored_) {
    const unsigned buffers[] = {m.vbo, m.color_vbo, m.ebo};
    glDeleteBuffers(3, buffers);
    glDeleteVertexArrays(1, &m.vao);
  }
  const unsigned buffers[] = {cloud_vbo_, lines_vbo_, overlay_vbo_};
  glDeleteBuffers(3, buffers);
  const unsigned arrays[] = {cloud_vao_, lines_vao_, overlay_vao_, splat_vao_};
  glDeleteVertexArrays(4, arrays);
  if (splat_texture_ != 0) glDeleteTextures(1, &splat_texture_);
  glDeleteProgram(splat_program_);
  glDeleteProgram(mesh_program_);
  glDeleteProgram(points_program_);
  glDeleteProgram(overlay_program_);
}

int Renderer::AddMesh(const geometry::Mesh& mesh) {
  GpuMesh g;
  std::vector<float> data;
  data.reserve(mesh.positions.size() * 6);
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const Eigen::Vector3f n = mesh.normals.size() == mesh.positions.size() ? mesh.normals[i] : Eigen::Vector3f::UnitZ();
    data.insert(data.end(), {mesh.positions[i].x(), mesh.positions[i].y(), mesh.positions[i].z(), n.x(), n.y(), n.z()});
  }
  glGenVertexArrays(1, &g.vao);
  glGenBuffers(1, &g.vbo);
  glGenBuffers(1, &g.ebo);
  glBindVertexArray(g.vao);
  UploadPositionsNormals(g.vbo, data);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ebo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.triangles.size() * 3 * sizeof(uint32_t)),
               mesh.triangles.data(), GL_STATIC_DRAW);
  glBindVertexArray(0);
  g.indices = static_cast<int>(mesh.triangles.size() * 3);
  meshes_.push_back(g);
  return static_cast<int>(meshes_.size()) - 1;
}

int Renderer::AddColoredMesh(const std::vector<Eigen::Vector3f>& corners, const std::vector<Eigen::Vector3f>& normals) {
  if (corners.size() % 3 != 0 || normals.size() * 3 != corners.size()) {
    throw std::invalid_argument("AddColoredMesh: 3 corners and one normal per triangle");
  }
  GpuColored g;
  g.triangles = normals.size();
  std::vector<float> data;
  data.reserve(corners.size() * 6);
  for (size_t i = 0; i < corners.size(); ++i) {
    const Eigen::Vector3f& n = normals[i / 3];
    data.insert(data.end(), {corners[i].x(), corners[i].y(), corners[i].z(), n.x(), n.y(), n.z()});
  }
  glGenVertexArrays(1, &g.vao);
  glGenBuffers(1, &g.vbo);
  glGenBuffers(1, &g.color_vbo);
  glGenBuffers(1, &g.ebo);
  glBindVertexArray(g.vao);
  UploadPositionsNormals(g.vbo, data);
  glBindBuffer(GL_ARRAY_BUFFER, g.color_vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(corners.size() * 3 * sizeof(float)), nullptr, GL_DYNAMIC_DRAW);
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ebo);
  glBindVertexArray(0);
  colored_.push_back(g);
  return static_cast<int>(colored_.size()) - 1;
}

void Renderer::SetColoredMesh(int mesh, const std::vector<std::array<float, 3>>& rgb, const std::vector<uint8_t>& drawn) {
  GpuColored& g = colored_.at(static_cast<size_t>(mesh));
  if (rgb.size() != g.triangles || drawn.size() != g.triangles) {
    throw std::invalid_argument("SetColoredMesh: one colour and one flag per triangle");
  }
  scratch_.clear();
  index_scratch_.clear();
  for (size_t t = 0; t < g.triangles; ++t) {
    for (int k = 0; k < 3; ++k) scratch_.insert(scratch_.end(), {rgb[t][0], rgb[t][1], rgb[t][2]});
    if (drawn[t]) {
      const auto first = static_cast<uint32_t>(3 * t);
      index_scratch_.insert(index_scratch_.end(), {first, first + 1, first + 2});
    }
  }
  glBindVertexArray(g.vao);
  glBindBuffer(GL_ARRAY_BUFFER, g.color_vbo);
  glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(scratch_.size() * sizeof(float)), scratch_.data());
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ebo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(index_scratch_.size() * sizeof(uint32_t)),
               index_scratch_.data(), GL_DYNAMIC_DRAW);
  glBindVertexArray(0);
  g.indices = static_cast<int>(index_scratch_.size());
}

void Renderer::SetCloud(const std::vector<CloudPoint>& points) {
  cloud_.assign(points.begin(), points.end());
  dirty_first_ = 0;
  dirty_end_ = cloud_.size();
}

void Renderer::UpdateCloud(size_t first, const CloudPoint* points, size_t n) {
  if (first > cloud_.size() || n > cloud_.size() - first) {
    throw std::out_of_range("UpdateCloud: points beyond the cloud set by SetCloud");
  }
  std::copy(points, points + n, cloud_.begin() + static_cast<std::ptrdiff_t>(first));
  if (dirty_first_ == dirty_end_) {
    dirty_first_ = first;
    dirty_end_ = first + n;
  } else {
    dirty_first_ = std::min(dirty_first_, first);
    dirty_end_ = std::max(dirty_end_, first + n);
  }
}

int Renderer::cloud_stride() const {
  if (fixed_stride_) return stride_;
  if (!software_ || path_ == CloudPath::kSplat) return 1;
  return static_cast<int>((cloud_.size() + max_software_points_ - 1) / max_software_points_);
}

void Renderer::DrawCloudPoints(const Frame& frame, const Eigen::Matrix4f& vp, const Eigen::Vector3f& eye) {
  glBindVertexArray(cloud_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, cloud_vbo_);
  if (cloud_.size() > cloud_capacity_) {  // grow: the whole cloud
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(cloud_.size() * sizeof(CloudPoint)), cloud_.data(),
                 GL_DYNAMIC_DRAW);
    cloud_capacity_ = cloud_.size();
    uploaded_bytes_ += cloud_.size() * sizeof(CloudPoint);
    glEnableVertexAttribArray(0);
    glEnableVertexAttribArray(1);
  } else if (dirty_end_ > dirty_first_) {  // only what changed since the buffer was last written
    glBufferSubData(GL_ARRAY_BUFFER, static_cast<GLintptr>(dirty_first_ * sizeof(CloudPoint)),
                    static_cast<GLsizeiptr>((dirty_end_ - dirty_first_) * sizeof(CloudPoint)), cloud_.data() + dirty_first_);
    uploaded_bytes_ += (dirty_end_ - dirty_first_) * sizeof(CloudPoint);
  }
  dirty_first_ = dirty_end_ = 0;
  const int stride = cloud_stride();
  glEnable(GL_PROGRAM_POINT_SIZE);
  glUseProgram(points_program_);
  SetMatrix(points_program_, "u_view_projection", vp);
  glUniform3f(glGetUniformLocation(points_program_, "u_eye_B"), eye.x(), eye.y(), eye.z());
  glUniform1i(glGetUniformLocation(points_program_, "u_mode"), static_cast<int>(frame.coloring));
  glUniform2f(glGetUniformLocation(points_program_, "u_range"), frame.range[0], frame.range[1]);
  glUniform1f(glGetUniformLocation(points_program_, "u_point_size"), frame.point_size);
  // decimated by the attributes' stride: every stride-th point
  const GLsizei step = static_cast<GLsizei>(stride * sizeof(CloudPoint));
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, step, nullptr);
  glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, step, reinterpret_cast<void*>(3 * sizeof(float)));
  glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(cloud_.size() / static_cast<size_t>(stride)));
}

void Renderer::DrawCloudSplat(const Frame& frame, const Eigen::Matrix4f& vp, const Eigen::Vector3f& eye, int width,
                              int height) {
  if (width <= 0 || height <= 0) return;
  if (!splat_) splat_ = std::make_unique<CloudSplat>(splat_threads_);
  SplatView v;
  v.view_projection = vp;
  v.eye_B = eye;
  v.coloring = frame.coloring;
  v.range_min = frame.range[0];
  v.range_max = frame.range[1];
  v.point_size = frame.point_size;
  v.width = width;
  v.height = height;
  const std::vector<uint32_t>& words = splat_->Splat(cloud_.data(), cloud_.size(), v, static_cast<size_t>(cloud_stride()));
  glActiveTexture(GL_TEXTURE0);
  if (splat_texture_ == 0) glGenTextures(1, &splat_texture_);
  glBindTexture(GL_TEXTURE_2D, splat_texture_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  if (width != splat_width_ || height != splat_height_) {
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R32UI, width, height, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, words.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
    splat_width_ = width;
    splat_height_ = height;
  } else {
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, width, height, GL_RED_INTEGER, GL_UNSIGNED_INT, words.data());
  }
  uploaded_bytes_ += words.size() * sizeof(uint32_t);
  glUseProgram(splat_program_);
  glUniform1i(glGetUniformLocation(splat_program_, "u_splat"), 0);
  glBindVertexArray(splat_vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindTexture(GL_TEXTURE_2D, 0);
}

RenderView ViewOf(const Camera& camera, double aspect) {
  RenderView v;
  v.view = camera.View();
  v.projection = camera.Projection(aspect);
  v.eye_B = camera.Eye().cast<float>();
  v.light_B = LightFrom(v.eye_B, camera.target.cast<float>());
  return v;
}

Eigen::Vector3f LightFrom(const Eigen::Vector3f& eye_B, const Eigen::Vector3f& target_B) {
  return (eye_B - target_B + Eigen::Vector3f(0.3f, 0.5f, 1.0f)).normalized();
}

void Renderer::Render(const Frame& frame, const Camera& camera, int width, int height) {
  Render(frame, ViewOf(camera, static_cast<double>(width) / std::max(1, height)), width, height);
}

void Renderer::Render(const Frame& frame, const RenderView& view, int width, int height) {
  uploaded_bytes_ = 0;
  glViewport(0, 0, width, height);
  glClearColor(frame.background[0], frame.background[1], frame.background[2], 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  const Eigen::Matrix4f vp = view.projection * view.view;
  const Eigen::Vector3f& eye = view.eye_B;
  const Eigen::Vector3f& light = view.light_B;

  // meshes and markers
  glUseProgram(mesh_program_);
  SetMatrix(mesh_program_, "u_view_projection", vp);
  glUniform3f(glGetUniformLocation(mesh_program_, "u_light_dir_B"), light.x(), light.y(), light.z());
  const int u_model = glGetUniformLocation(mesh_program_, "u_model");
  const int u_color = glGetUniformLocation(mesh_program_, "u_color");
  const int u_unlit = glGetUniformLocation(mesh_program_, "u_unlit");
  auto draw = [&](int mesh, const Eigen::Matrix4f& model, const Rgba& c, bool unlit) {
    glUniformMatrix4fv(u_model, 1, GL_FALSE, model.data());
    glUniform4f(u_color, c.r, c.g, c.b, c.a);
    glUniform1i(u_unlit, unlit ? 1 : 0);
    const GpuMesh& g = meshes_[static_cast<size_t>(mesh)];
    glBindVertexArray(g.vao);
    glDrawElements(GL_TRIANGLES, g.indices, GL_UNSIGNED_INT, nullptr);
  };
  for (const auto& m : frame.meshes) {
    if (m.mesh < 0 || m.mesh >= static_cast<int>(meshes_.size())) continue;
    draw(m.mesh, m.X_B.matrix().cast<float>(), m.color, m.unlit);
  }
  // the coloured meshes over the surfaces they lie on: pulled towards the eye in depth
  if (!frame.colored.empty()) {
    glUniform1i(glGetUniformLocation(mesh_program_, "u_vertex_color"), 1);
    glUniform1i(u_unlit, 0);
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(-1.0f, -4.0f);
    for (const auto& c : frame.colored) {
      if (c.mesh < 0 || c.mesh >= static_cast<int>(colored_.size())) continue;
      const GpuColored& g = colored_[static_cast<size_t>(c.mesh)];
      if (g.indices == 0) continue;
      glUniformMatrix4fv(u_model, 1, GL_FALSE, c.X_B.matrix().cast<float>().eval().data());
      glBindVertexArray(g.vao);
      glDrawElements(GL_TRIANGLES, g.indices, GL_UNSIGNED_INT, nullptr);
    }
    glDisable(GL_POLYGON_OFFSET_FILL);
    glUniform1i(glGetUniformLocation(mesh_program_, "u_vertex_color"), 0);
  }
  for (const auto& k : frame.markers) {
    Eigen::Affine3d X = Eigen::Translation3d(k.position) * Eigen::Scaling(k.radius);
    draw(sphere_, X.matrix().cast<float>(), k.color, k.unlit);
  }
  // paths on the surface
  if (!frame.paths.empty()) {
    glUniformMatrix4fv(u_model, 1, GL_FALSE, Eigen::Matrix4f::Identity().eval().data());
    glUniform4f(u_color, frame.path_color.r, frame.path_color.g, frame.path_color.b, 1.0f);
    glUniform1i(u_unlit, 1);
    glBindVertexArray(lines_vao_);
    glBindBuffer(GL_ARRAY_BUFFER, lines_vbo_);
    for (const auto& path : frame.paths) {
      scratch_.clear();
      for (const auto& p : path) scratch_.insert(scratch_.end(), {float(p.x()), float(p.y()), float(p.z())});
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(scratch_.size() * sizeof(float)), scratch_.data(),
                   GL_STREAM_DRAW);
      glDrawArrays(GL_LINE_STRIP, 0, static_cast<GLsizei>(path.size()));
    }
  }
  if (frame.show_cloud && !cloud_.empty()) {
    if (path_ == CloudPath::kSplat) {
      DrawCloudSplat(frame, vp, eye, width, height);
    } else {
      DrawCloudPoints(frame, vp, eye);
    }
  }
  if (frame.legend && frame.show_cloud) DrawLegend(frame, width, height);
  if (frame.legend && frame.map_legend.show) DrawMapLegend(frame.map_legend, width, height);
  glBindVertexArray(0);
}

void Renderer::DrawLegend(const Frame& frame, int width, int height) {
  // a vertical bar at the right edge, 16 px wide, half the height, and its two end labels
  scratch_.clear();
  const float x0 = static_cast<float>(width) - 60.0f, x1 = x0 + 16.0f;
  const float y0 = 0.25f * static_cast<float>(height), y1 = 0.75f * static_cast<float>(height);
  scratch_.insert(scratch_.end(), {x0, y0, 0.0f, x1, y0, 0.0f, x1, y1, 1.0f, x0, y0, 0.0f, x1, y1, 1.0f, x0, y1, 1.0f});
  char label[64];
  const char* unit = frame.coloring == CloudColoring::kHeight ? "m (z)" : "m";
  std::snprintf(label, sizeof label, "%.3f %s", frame.range[1], unit);
  AddText(label, x0 - 40.0f, y1 + 18.0f, 1.5f);
  std::snprintf(label, sizeof label, "%.3f", frame.range[0]);
  AddText(label, x0 - 10.0f, y0 - 6.0f, 1.5f);
  AddText(CloudColoringName(frame.coloring), x0 - 30.0f, y1 + 34.0f, 1.5f);
  DrawOverlay(width, height, Rgba{0.92f, 0.92f, 0.92f, 1.0f});
}

void Renderer::DrawMapLegend(const MapLegend& legend, int width, int height) {
  // at the bottom right, under the cloud's legend and clear of the GUI's panel (top left): from
  // the bottom up the coverage line, the title, then a bar (or three swatches) 16 px wide with its
  // labels; the text smaller on a small view
  scratch_.clear();
  const float k = std::clamp(static_cast<float>(height) / 480.0f, 1.0f, 1.5f);
  const float x0 = std::max(10.0f, static_cast<float>(width) - 310.0f * k), x1 = x0 + 16.0f;
  const float footer = 8.0f + 8.0f * k, title = footer + (legend.footer.empty() ? 0.0f : 12.0f * k);
  const float y0 = title + 8.0f * k, y1 = y0 + 0.14f * static_cast<float>(height);
  char label[96];
  if (legend.band) {
    const float h = (y1 - y0) / 3.0f;
    const float t[3] = {0.0f, 0.5f, 1.0f};  // under, within, over, bottom to top
    for (int i = 0; i < 3; ++i) {
      const float a = y0 + h * static_cast<float>(i) + 2.0f, b = a + h - 4.0f;
      scratch_.insert(scratch_.end(), {x0, a, t[i], x1, a, t[i], x1, b, t[i], x0, a, t[i], x1, b, t[i], x0, b, t[i]});
      AddText(legend.band_labels[static_cast<size_t>(i)].c_str(), x1 + 6.0f, 0.5f * (a + b) + 3.5f * k, k);
    }
  } else {
    scratch_.insert(scratch_.end(), {x0, y0, 0.0f, x1, y0, 0.0f, x1, y1, 1.0f, x0, y0, 0.0f, x1, y1, 1.0f, x0, y1, 1.0f});
    std::snprintf(label, sizeof label, "%.2f %s", legend.top, legend.unit.c_str());
    AddText(label, x1 + 6.0f, y1, k);
    AddText("0", x1 + 6.0f, y0 + 7.0f * k, k);
  }
  AddText(legend.title.c_str(), x0, title, k);
  if (!legend.footer.empty()) AddText(legend.footer.c_str(), x0, footer, k);
  DrawOverlay(width, height, Rgba{0.92f, 0.92f, 0.92f, 1.0f});
}

// Text as triangles in scratch_ (value -1: the text colour), pixels from the bottom-left corner.
void Renderer::AddText(const char* s, float x, float y_top, float scale) {
  static char buffer[64000];
  const int quads = stb_easy_font_print(0, 0, const_cast<char*>(s), nullptr, buffer, sizeof buffer);
  for (int q = 0; q < quads; ++q) {
    const float* v = reinterpret_cast<const float*>(buffer + q * 4 * 16);
    auto corner = [&](int i) {
      const float* c = reinterpret_cast<const float*>(reinterpret_cast<const char*>(v) + i * 16);
      scratch_.insert(scratch_.end(), {x + scale * c[0], y_top - scale * c[1], -1.0f});
    };
    corner(0); corner(1); corner(2); corner(0); corner(2); corner(3);
  }
}

void Renderer::DrawOverlay(int width, int height, const Rgba& text_color) {
  glDisable(GL_DEPTH_TEST);
  glUseProgram(overlay_program_);
  glUniform2f(glGetUniformLocation(overlay_program_, "u_viewport"), static_cast<float>(width), static_cast<float>(height));
  glUniform4f(glGetUniformLocation(overlay_program_, "u_text_color"), text_color.r, text_color.g, text_color.b, text_color.a);
  glBindVertexArray(overlay_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, overlay_vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(scratch_.size() * sizeof(float)), scratch_.data(), GL_STREAM_DRAW);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(scratch_.size() / 3));
  glEnable(GL_DEPTH_TEST);
}

void Renderer::DrawPanel(const std::vector<PanelLine>& lines, int width, int height, const Rgba& background) {
  glViewport(0, 0, width, height);
  glClearColor(background.r, background.g, background.b, background.a);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_BLEND);
  float y = static_cast<float>(height) - 10.0f;
  for (const PanelLine& line : lines) {  // one draw per line: each its own colour
    scratch_.clear();
    AddText(line.text.c_str(), 12.0f, y, line.scale);
    DrawOverlay(width, height, line.color);
    y -= 10.0f * line.scale;
  }
  glBindVertexArray(0);
}

OffscreenTarget::OffscreenTarget(int width, int height) : width_(width), height_(height) {
  detail::MakeFramebuffer(width, height, GL_RGBA8, GL_DEPTH_COMPONENT24,
                          "offscreen rendering: the framebuffer is not complete", &fbo_, &color_, &depth_);
}

OffscreenTarget::~OffscreenTarget() {
  glDeleteFramebuffers(1, &fbo_);
  glDeleteRenderbuffers(1, &color_);
  glDeleteRenderbuffers(1, &depth_);
}

void OffscreenTarget::Bind() { glBindFramebuffer(GL_FRAMEBUFFER, fbo_); }

Image ReadFramebuffer(int width, int height) {
  Image image;
  image.width = width;
  image.height = height;
  image.rgba.resize(static_cast<size_t>(width) * height * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
  // GL's rows go bottom to top
  const size_t row = static_cast<size_t>(width) * 4;
  std::vector<uint8_t> tmp(row);
  for (int y = 0; y < height / 2; ++y) {
    uint8_t* a = &image.rgba[static_cast<size_t>(y) * row];
    uint8_t* b = &image.rgba[static_cast<size_t>(height - 1 - y) * row];
    std::copy(a, a + row, tmp.begin());
    std::copy(b, b + row, a);
    std::copy(tmp.begin(), tmp.end(), b);
  }
  return image;
}

Image OffscreenTarget::Read() const {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  return ReadFramebuffer(width_, height_);
}

}  // namespace avt::render
