// The AV scene in the headset: both eyes of every frame the runtime asks for, the status panel as
// a quad layer, the desktop window mirroring the left eye (docs/XR.md).
//
// The cell is placed in the operator's space by an xr::CellPlacement: the workpiece's centre before
// the operator's chest, life size at zoom 1, scaled about that point by the zoom (the same zoom
// that scales the stylus's motion down). It is recentred before the head on the first tracked
// frame and whenever asked (the GUI's recenter key).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "avt/app/cell_run.h"
#include "avt/render/image.h"
#include "avt/render/renderer.h"
#include "avt/xr/headset.h"
#include "avt/xr/view.h"

namespace avt::app {

// One eye's render of the cell: B -> LOCAL (X_LB: the placement, scaled) -> the eye, and its
// projection; the light as a desktop camera's, towards the placement's anchor.
render::RenderView EyeRenderView(const xr::EyeView& eye, const Eigen::Affine3d& X_LB, const Eigen::Vector3d& anchor_B);

// The status panel's lines: the supervisor's state in its colour, why it stopped, d / phi_d / force,
// the deadman, the zoom, how to abort.
std::vector<render::PanelLine> StatusPanel(const CellFrameState& state, double zoom, bool deadman);

struct XrFrameResult {
  bool submitted = false;  // xrEndFrame was called
  bool rendered = false;   // with the projection layer drawn
  xr::FrameTiming timing;
  std::array<render::RenderView, 2> eyes;  // what each eye was drawn with (tests check the images against it)
  std::array<int, 2> size{0, 0};           // px per eye
};

class XrPresenter {
 public:
  // On software GL (llvmpipe) the cloud drawn in each eye: measured, 20 000 points per eye cost
  // ~22 ms per stereo frame at 128 x 128 on 2 cores, none 11 ms (docs/BENCHMARKS.md).
  static constexpr size_t kMaxSoftwarePointsPerEye = 5000;

  // headset, renderer: owned by the caller, their GL context current on this (the render) thread.
  XrPresenter(xr::Headset* headset, render::Renderer* renderer, const Eigen::Vector3d& anchor_B);

  // One turn of the frame loop: the events (the life cycle), then — while the session runs — the
  // runtime's pacing (xrWaitFrame blocks), both eyes and the panel, xrEndFrame. mirror_w/h > 0:
  // the left eye also goes into the default framebuffer (the desktop window) at that size.
  // capture: the two eye images as submitted (read back before release). Throws xr::XrError.
  XrFrameResult Frame(const render::Frame& frame, const std::vector<render::PanelLine>& panel, int mirror_w = 0,
                      int mirror_h = 0, std::array<render::Image, 2>* capture = nullptr);

  void SetZoom(double zoom) { placement_.zoom = zoom; }
  void Recenter() { recenter_ = true; }
  const xr::CellPlacement& placement() const { return placement_; }

 private:
  xr::Headset* headset_;
  render::Renderer* renderer_;
  xr::CellPlacement placement_;
  bool recenter_ = true;
  Eigen::Isometry3d X_L_panel_ = Eigen::Isometry3d::Identity();
};

}  // namespace avt::app
