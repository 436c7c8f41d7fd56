// org.avteleop.pcd: a depth camera that replays recorded frames — organized PCD files as
// `avteleop run --record-clouds` writes them (avt::pcd: one point per pixel in the optical frame,
// the camera's pose as the VIEWPOINT) — one per update, in file-name order. For re-running vision
// on what a real cell saw, and for tests. Every file is read and checked at init (the update only
// hands out the next frame: no I/O, no allocation on the real-time path).
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "avt/pcd/pcd_io.h"
#include "avt/plugins/depth_camera_plugin.h"
#include "avt/sdk/sdk.h"
#include "avt/vision/depth_camera.h"

namespace {

class PcdDepth final : public avt::plugins::DepthCameraPlugin {
 public:
  using DepthCameraPlugin::DepthCameraPlugin;

  bool Init() override {
    std::string model;
    if (!ReadModel(&model, " (the intrinsics of the recorded camera)")) return false;
    const std::string folder = host().Path("folder", "");
    if (folder.empty() || !std::filesystem::is_directory(folder)) {
      return host().Reject("folder", "must name a folder of .pcd frames (avteleop run --record-clouds DIR writes DIR/<camera>/)"), false;
    }
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(folder)) {
      if (entry.path().extension() == ".pcd") files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) return host().Reject("folder", ("has no .pcd files: " + folder).c_str()), false;
    loop_ = host().Bool("loop", false);
    try {
      for (const auto& file : files) {
        avt::pcd::DepthFrameFile frame = avt::pcd::ReadDepthFrame(file);
        if (frame.width != k_.width || frame.height != k_.height) {
          host().Log(AVT_LOG_ERROR, file.string() + ": " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                                        " points, the " + model + " has " + std::to_string(k_.width) + "x" +
                                        std::to_string(k_.height) + " pixels");
          return false;
        }
        if (frames_.empty()) X_BC_ = frame.X_BC;
        frames_.push_back(std::move(frame.depth));
      }
    } catch (const std::exception& e) {
      host().Log(AVT_LOG_ERROR, e.what());
      return false;
    }
    return true;
  }

  bool Activate(double /*period_s*/) override {
    next_ = 0;
    ResetFrames();
    return true;
  }

  avt_status_t Update(const avt_update_context_t& context) override {
    if (next_ >= frames_.size()) {
      if (!loop_) {  // the normal end of a replay (ABI 1.3): the host ends the instance, no fault
        if (!ended_) host().Log(AVT_LOG_INFO, "the recording ended (set loop = true to replay it again)");
        ended_ = true;
        return AVT_ENDED;
      }
      next_ = 0;
    }
    Publish(frames_[next_++].data(), context.time_s);
    return AVT_OK;
  }

 private:
  std::vector<std::vector<float>> frames_;
  size_t next_ = 0;
  bool loop_ = false, ended_ = false;  // ended_: said once
};

const avt_plugin_descriptor_t kPcd = {
    AVT_ABI_VERSION_INIT,
    "org.avteleop.pcd",
    "Recorded depth frames (PCD) as a depth camera",
    "avteleop",
    "1.0.0",
    "Replays organized PCD frames (avteleop run --record-clouds) one per update.",
    AVT_PLUGIN_KIND_DEPTH,
};

}  // namespace

AVT_SDK_DEFINE_ENTRY({&kPcd, &avt::sdk::Create<PcdDepth>});
