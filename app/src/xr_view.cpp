#include "avt/app/xr.h"

#include <epoxy/gl.h>

#include <cstdio>

#include "avt/safety/supervisor.h"

namespace avt::app {

render::RenderView EyeRenderView(const xr::EyeView& eye, const Eigen::Affine3d& X_LB, const Eigen::Vector3d& anchor_B) {
  render::RenderView v;
  v.view = (eye.X_LE.inverse() * X_LB).matrix().cast<float>();
  v.projection = eye.projection;
  v.eye_B = (X_LB.inverse() * eye.X_LE.translation()).cast<float>();
  v.light_B = render::LightFrom(v.eye_B, anchor_B.cast<float>());
  return v;
}

std::vector<render::PanelLine> StatusPanel(const CellFrameState& s, double zoom, bool deadman) {
  std::vector<render::PanelLine> lines;
  const auto state = static_cast<safety::State>(s.indicator);
  const safety::Rgb c = safety::StateColor(state);
  char text[160];
  std::snprintf(text, sizeof text, "state: %s", safety::StateName(state));
  lines.push_back({text, render::FromBytes(c.r, c.g, c.b), 3.0f});
  if (s.reason && s.reason[0]) lines.push_back({std::string("stopped: ") + s.reason, render::FromBytes(255, 120, 90)});
  if (s.intrusion) lines.push_back({"INTRUSION: something unmodelled in the workspace", render::FromBytes(230, 30, 30)});
  std::snprintf(text, sizeof text, "t %.1f s  d %.1f mm  phi_d %.1f mm  force %.1f N", s.t, 1e3 * s.d, 1e3 * s.phi_d, s.force);
  lines.push_back({text});
  std::snprintf(text, sizeof text, "deadman %s   zoom %.2f", deadman ? "HELD" : "open", zoom);
  lines.push_back({text});
  lines.push_back({"ABORT: esc (keyboard)   recenter: c", render::FromBytes(255, 90, 90)});
  return lines;
}

XrPresenter::XrPresenter(xr::Headset* headset, render::Renderer* renderer, const Eigen::Vector3d& anchor_B)
    : headset_(headset), renderer_(renderer) {
  placement_.anchor_B = anchor_B;
  // the headset's eyes keep the GL points, decimated to their budget: two views of every point a
  // frame at 90 Hz is beyond the splat on 2 cores (docs/XR.md); `--cloud-path` after this overrides
  renderer_->set_cloud_path(render::CloudPath::kPoints);
  renderer_->set_max_software_points(kMaxSoftwarePointsPerEye);
}

XrFrameResult XrPresenter::Frame(const render::Frame& frame, const std::vector<render::PanelLine>& panel, int mirror_w,
                                 int mirror_h, std::array<render::Image, 2>* capture) {
  XrFrameResult r;
  headset_->PollEvents();
  if (!headset_->WaitFrame(&r.timing)) return r;
  r.submitted = true;
  const bool draw = r.timing.should_render;
  if (draw && r.timing.views_valid && recenter_) {
    placement_.Recenter(r.timing.X_L_head);
    // the panel: below and to the left of the cell, tilted up towards the head
    const Eigen::AngleAxisd heading(placement_.heading, Eigen::Vector3d::UnitY());
    X_L_panel_ = Eigen::Isometry3d::Identity();
    X_L_panel_.translation() = r.timing.X_L_head.translation() + heading * Eigen::Vector3d(-0.32, -0.28, -0.55);
    X_L_panel_.linear() = (heading * Eigen::AngleAxisd(0.45, Eigen::Vector3d::UnitY()) *
                           Eigen::AngleAxisd(-0.35, Eigen::Vector3d::UnitX())).toRotationMatrix();
    recenter_ = false;
  }
  r.size = {headset_->eye_width(), headset_->eye_height()};
  if (draw) {
    const Eigen::Affine3d X_LB = placement_.X_LB();
    for (int eye = 0; eye < 2; ++eye) {
      r.eyes[static_cast<size_t>(eye)] = EyeRenderView(r.timing.views[static_cast<size_t>(eye)], X_LB, placement_.anchor_B);
      headset_->AcquireEye(eye);
      renderer_->Render(frame, r.eyes[static_cast<size_t>(eye)], r.size[0], r.size[1]);
      if (capture) (*capture)[static_cast<size_t>(eye)] = render::ReadFramebuffer(r.size[0], r.size[1]);
      if (eye == 0 && mirror_w > 0 && mirror_h > 0) {  // the desktop's mirror, before the image goes back
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
        // the eye's square image fitted into the window, centred
        const int side = std::min(mirror_w, mirror_h), x0 = (mirror_w - side) / 2, y0 = (mirror_h - side) / 2;
        glClearColor(0.05f, 0.05f, 0.05f, 1.0f);
        glClear(GL_COLOR_BUFFER_BIT);
        glBlitFramebuffer(0, 0, r.size[0], r.size[1], x0, y0, x0 + side, y0 + side, GL_COLOR_BUFFER_BIT, GL_LINEAR);
      }
      headset_->ReleaseEye(eye);
    }
  }
  const bool with_panel = draw && !panel.empty();
  if (with_panel) {
    const int w = headset_->panel_width(), h = headset_->panel_height();
    headset_->AcquirePanel();
    renderer_->DrawPanel(panel, w, h, render::Rgba{0.08f, 0.09f, 0.11f, 0.85f});
    headset_->ReleasePanel();
    headset_->SetPanelPose(X_L_panel_, 0.40, 0.40 * h / std::max(1, w));
  }
  headset_->EndFrame(draw, with_panel);
  r.rendered = draw;
  return r;
}

}  // namespace avt::app
