// The augmented-virtuality scene in OpenGL 3.3 core (paper Section 3.2, Fig. 2): the meshes of
// the robot, the workpiece and the cell; the live point cloud coloured by a colormap (by depth, by
// height, or by distance to the modelled surfaces) with its legend; the state indicator on the
// end-effector; the stylus proxy; goal marks and paths on the workpiece. One renderer for every
// output: it draws into whatever framebuffer is bound (a window's, an OffscreenTarget's, a
// headset's swapchain image).
//
// The cloud is kept on the CPU and drawn one of two ways (CloudPath). On a GPU as GL points from
// one persistent buffer, which grows only when the cloud does and takes only the points that
// changed. On a software renderer (llvmpipe), where a point's vertex work costs ~0.3 µs, every
// point is splatted into the view on the CPU (CloudSplat) and resolved in one full-screen pass
// against the meshes' depth; the GL points path stays, decimated to every `stride`-th point.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "avt/geometry/mesh.h"
#include "avt/render/camera.h"
#include "avt/render/cloud_splat.h"
#include "avt/render/colormap.h"
#include "avt/render/image.h"

namespace avt::render {

struct Rgba {
  float r = 0.7f, g = 0.7f, b = 0.7f, a = 1.0f;
};
inline Rgba FromBytes(uint8_t r, uint8_t g, uint8_t b) { return {r / 255.0f, g / 255.0f, b / 255.0f, 1.0f}; }

struct CloudPoint {
  float x, y, z;    // m, B
  float distance;   // m to the modelled surfaces (for CloudColoring::kDistanceToModel)
};

// How the cloud is drawn (Renderer::set_cloud_path).
enum class CloudPath {
  kPoints,  // GL_POINTS from the GPU buffer, every cloud_stride()-th point
  kSplat,   // every point splatted on the CPU (CloudSplat), one full-screen pass
};
const char* CloudPathName(CloudPath path);  // "points", "splat"

struct MeshInstance {
  int mesh = -1;  // a handle from AddMesh
  Eigen::Isometry3d X_B = Eigen::Isometry3d::Identity();
  Rgba color;
  bool unlit = false;  // the exact colour, no shading (indicator, marks)
};

// A mesh whose triangles each have a colour of their own, drawn on top of a surface it lies on
// (polygon offset): the treatment map on the workpiece. Only the triangles marked drawn are.
struct ColoredMeshInstance {
  int mesh = -1;  // a handle from AddColoredMesh
  Eigen::Isometry3d X_B = Eigen::Isometry3d::Identity();
};

// A second legend, at the left edge: the treatment map's (a colormap bar over [0, top], or the
// target band's three colours with their labels).
struct MapLegend {
  bool show = false;
  std::string title;              // "force x time (N s)"
  bool band = false;
  float top = 1.0f;               // the bar's top value (bar mode)
  std::string unit;
  std::array<std::string, 3> band_labels;  // under, within, over (band mode)
  std::string footer;             // a line under it (the coverage)
};

struct Marker {  // a sphere
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double radius = 0.01;
  Rgba color;
  bool unlit = true;
};

struct Frame {
  std::vector<MeshInstance> meshes;
  std::vector<ColoredMeshInstance> colored;  // after `meshes`, over them
  MapLegend map_legend;
  std::vector<Marker> markers;
  std::vector<std::vector<Eigen::Vector3d>> paths;  // polylines, B
  Rgba path_color = FromBytes(255, 230, 0);
  bool show_cloud = true;
  CloudColoring coloring = CloudColoring::kDistanceToModel;
  std::array<float, 2> range{0.0f, 0.05f};  // m: the colormap's ends
  bool legend = true;
  float point_size = 2.0f;
  std::array<float, 3> background{0.16f, 0.18f, 0.21f};
};

// What one render looks through: a desktop camera (ViewOf) or one eye of a headset.
struct RenderView {
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();        // B -> the eye (may carry a uniform scale: the headset's zoom)
  Eigen::Matrix4f projection = Eigen::Matrix4f::Identity();  // the eye -> GL clip space
  Eigen::Vector3f eye_B = Eigen::Vector3f::Zero();           // the eye in B (the cloud's depth colouring)
  Eigen::Vector3f light_B = Eigen::Vector3f::UnitZ();        // towards the light, B, unit
};
RenderView ViewOf(const Camera& camera, double aspect);
// The light every view uses: from behind the eye, above it and to one side, towards `target_B`.
Eigen::Vector3f LightFrom(const Eigen::Vector3f& eye_B, const Eigen::Vector3f& target_B);

// A line of text of a 2-D panel (the headset's status panel), in its colour.
struct PanelLine {
  std::string text;
  Rgba color{0.92f, 0.92f, 0.92f, 1.0f};
  float scale = 2.0f;  // stb_easy_font's 6x7 px glyphs times this
};

class Renderer {
 public:
  // Needs a current GL 3.3 core context; compiles the shaders (throws std::runtime_error with the
  // compiler's log). software: the cloud splatted on the CPU by default (cloud_path()), its GL
  // points decimated (cloud_stride()).
  explicit Renderer(bool software);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  int AddMesh(const geometry::Mesh& mesh);
  // A triangle soup: triangle t is corners[3t .. 3t+2], its normal normals[t] (mesh frame).
  int AddColoredMesh(const std::vector<Eigen::Vector3f>& corners, const std::vector<Eigen::Vector3f>& normals);
  // Triangle t's colour is rgb[t]; it is drawn when drawn[t] != 0. Uploads the colours and the
  // index list of the drawn triangles.
  void SetColoredMesh(int mesh, const std::vector<std::array<float, 3>>& rgb, const std::vector<uint8_t>& drawn);
  size_t colored_drawn(int mesh) const { return static_cast<size_t>(colored_[static_cast<size_t>(mesh)].indices / 3); }
  // The whole cloud (kept on the CPU; the GPU buffer, when the points path draws, grows only
  // when the cloud does).
  void SetCloud(const std::vector<CloudPoint>& points);
  // Points [first, first + n) changed (one camera's part of the fused cloud): only they are
  // uploaded by the next render on the points path.
  void UpdateCloud(size_t first, const CloudPoint* points, size_t n);
  size_t cloud_size() const { return cloud_.size(); }
  const std::vector<CloudPoint>& cloud() const { return cloud_; }
  // The default: kSplat on software GL, kPoints on a GPU.
  void set_cloud_path(CloudPath path) { path_ = path; }
  // The splat's threads (0: the hardware's, at most 4); before the splat path's first render.
  void set_splat_threads(int threads) { splat_threads_ = threads; }
  CloudPath cloud_path() const { return path_; }
  // Every stride-th point is drawn (either path). Default: 1, but on the points path on software
  // GL the smallest stride that keeps the drawn cloud under max_software_points.
  void set_cloud_stride(int stride) { stride_ = stride < 1 ? 1 : stride; fixed_stride_ = true; }
  int cloud_stride() const;
  // The software budget of the points path (points drawn per render) when no stride is fixed: a
  // headset draws every frame twice, at up to 90 Hz, so it asks for less (app::XrPresenter).
  void set_max_software_points(size_t points) { max_software_points_ = points < 1 ? 1 : points; }
  static constexpr size_t kMaxSoftwarePoints = 70000;  // ~30 FPS at 1280x720 on llvmpipe, 2 cores (docs/BENCHMARKS.md)

  void Render(const Frame& frame, const Camera& camera, int width, int height);
  void Render(const Frame& frame, const RenderView& view, int width, int height);
  // Clears the bound framebuffer to `background` (alpha kept: the headset blends the panel) and
  // writes the lines top to bottom from the top-left corner.
  void DrawPanel(const std::vector<PanelLine>& lines, int width, int height, const Rgba& background);
  // Bytes of the cloud uploaded to the GPU by the last Render: the changed points (points path) or
  // the splatted view (splat path: 4 bytes a pixel).
  size_t uploaded_bytes() const { return uploaded_bytes_; }

 private:
  struct GpuMesh {
    unsigned vao = 0, vbo = 0, ebo = 0;
    int indices = 0;
  };
  struct GpuColored {
    unsigned vao = 0, vbo = 0, color_vbo = 0, ebo = 0;
    size_t triangles = 0;
    int indices = 0;
  };
  void DrawLegend(const Frame& frame, int width, int height);
  void DrawMapLegend(const MapLegend& legend, int width, int height);
  void AddText(const char* text, float x, float y_top, float scale);
  void DrawOverlay(int width, int height, const Rgba& text_color);
  void DrawCloudPoints(const Frame& frame, const Eigen::Matrix4f& view_projection, const Eigen::Vector3f& eye_B);
  void DrawCloudSplat(const Frame& frame, const Eigen::Matrix4f& view_projection, const Eigen::Vector3f& eye_B,
                      int width, int height);

  bool software_;
  CloudPath path_;
  bool fixed_stride_ = false;
  int stride_ = 1;
  size_t max_software_points_ = kMaxSoftwarePoints;
  unsigned mesh_program_ = 0, points_program_ = 0, overlay_program_ = 0, splat_program_ = 0;
  std::vector<GpuMesh> meshes_;
  std::vector<GpuColored> colored_;
  std::vector<uint32_t> index_scratch_;
  int sphere_ = -1;
  std::vector<CloudPoint> cloud_;
  size_t dirty_first_ = 0, dirty_end_ = 0;  // the points the GPU buffer lacks
  unsigned cloud_vao_ = 0, cloud_vbo_ = 0;
  size_t cloud_capacity_ = 0, uploaded_bytes_ = 0;
  std::unique_ptr<CloudSplat> splat_;  // made on the splat path's first render
  int splat_threads_ = 0;
  unsigned splat_texture_ = 0, splat_vao_ = 0;
  int splat_width_ = 0, splat_height_ = 0;
  unsigned lines_vao_ = 0, lines_vbo_ = 0;
  unsigned overlay_vao_ = 0, overlay_vbo_ = 0;
  std::vector<float> scratch_;
};

// A framebuffer of its own (RGBA8 colour + 24-bit depth) to render into and read back.
class OffscreenTarget {
 public:
  OffscreenTarget(int width, int height);
  ~OffscreenTarget();
  OffscreenTarget(const OffscreenTarget&) = delete;
  OffscreenTarget& operator=(const OffscreenTarget&) = delete;
  void Bind();
  Image Read() const;  // rows top to bottom
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_, height_;
  unsigned fbo_ = 0, color_ = 0, depth_ = 0;
};

// Reads back the currently bound framebuffer (a window's back buffer, before the swap).
Image ReadFramebuffer(int width, int height);

}  // namespace avt::render
