// org.avteleop.freenect: a Kinect v1 through libfreenect (OpenKinect, Debian's libfreenect-dev),
// the open USB protocol of the paper's registration cameras. A capture thread runs libfreenect's
// event loop; its depth callback converts each raw 11-bit frame to metres into a triple buffer;
// the real-time update takes the newest finished frame without a lock. The same binary replays a
// recorded (or generated) dump through libfreenect's `fakenect` library (README.md).
#include <dlfcn.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <libfreenect.h>

#include "avt/plugins/depth_camera_plugin.h"
#include "avt/sdk/sdk.h"
#include "avt/vision/depth_camera.h"
#include "kinect_raw.h"

namespace {

class FreenectDepth final : public avt::plugins::DepthCameraPlugin {
 public:
  using DepthCameraPlugin::DepthCameraPlugin;

  bool Init() override {
    k_ = avt::vision::KinectV1();
    if (!ReadLookAt(" (its calibration)")) return false;
    device_index_ = static_cast<int>(host().Integer("device", 0));
    if (device_index_ < 0) return host().Reject("device", "must be >= 0 (libfreenect's device index)"), false;
    // fakenect (libfreenect's replay library, same soname) exits the process when FAKENECT_PATH
    // or its INDEX.txt is missing: check first, and fail like a missing device instead
    if (dlsym(RTLD_DEFAULT, "sleep_highres") != nullptr) {
      const char* path = std::getenv("FAKENECT_PATH");
      if (!path || !*path || !std::filesystem::exists(std::filesystem::path(path) / "INDEX.txt")) {
        host().Log(AVT_LOG_ERROR, std::string("libfreenect here is fakenect (the replay library), and FAKENECT_PATH ") +
                                      (path && *path ? "(" + std::string(path) + ") has no INDEX.txt" : "is not set") +
                                      ": set it to a dump folder (README.md)");
        return false;
      }
      replay_ = true;
    }
    for (auto& b : buffers_) b.assign(static_cast<size_t>(k_.width) * k_.height, 0.0f);  // 640 x 480: the 11-bit mode
    return true;
  }

  bool Activate(double /*period_s*/) override {
    if (freenect_init(&context_, nullptr) < 0) {
      host().Log(AVT_LOG_ERROR, "freenect_init failed (libusb)");
      return false;
    }
    freenect_select_subdevices(context_, FREENECT_DEVICE_CAMERA);
    const int count = freenect_num_devices(context_);
    if (device_index_ >= count || freenect_open_device(context_, &device_, device_index_) < 0) {
      host().Log(AVT_LOG_ERROR, "no Kinect v1 at device index " + std::to_string(device_index_) + " (" +
                                    std::to_string(count) + " found)");
      freenect_shutdown(context_);
      context_ = nullptr;
      return false;
    }
    freenect_set_user(device_, this);
    freenect_set_depth_callback(device_, &FreenectDepth::OnDepth);
    if (freenect_set_depth_mode(device_, freenect_find_depth_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_DEPTH_11BIT)) < 0 ||
        freenect_start_depth(device_) < 0) {
      host().Log(AVT_LOG_ERROR, "the Kinect refused the 640x480 11-bit depth mode");
      Close();
      return false;
    }
    running_.store(true);
    failed_.store(false);
    shared_.store(1);
    write_ = 0;
    read_ = 2;
    ResetFrames();
    thread_ = std::thread([this] {
      while (running_.load()) {
        if (freenect_process_events(context_) < 0) {  // unplugged, or the end of a replayed dump
          failed_.store(true);
          break;
        }
      }
    });
    return true;
  }

  void Deactivate() override {
    running_.store(false);
    if (thread_.joinable()) thread_.join();
    Close();
  }

  avt_status_t Update(const avt_update_context_t& context) override {
    // the newest finished frame, if the capture thread finished one since the last update
    if (shared_.load(std::memory_order_acquire) & kNew) {
      read_ = shared_.exchange(read_, std::memory_order_acq_rel) & kIndex;
      Publish(buffers_[static_cast<size_t>(read_)].data(), context.time_s);
    } else if (failed_.load()) {
      // a replay's end is the stream's normal end (ABI 1.3); a device that stops is a fault
      if (replay_) {
        host().Log(AVT_LOG_INFO, "the replayed dump ended (fakenect has no more frames)");
        return AVT_ENDED;
      }
      host().Log(AVT_LOG_ERROR, "the Kinect stopped delivering (freenect_process_events failed: unplugged?)");
      return AVT_ERROR_DEVICE;
    }
    return AVT_OK;
  }

 private:
  static constexpr int kNew = 4, kIndex = 3;

  // libfreenect's thread: raw 11-bit -> m, outside the sensor's range -> 0 (invalid), then publish
  static void OnDepth(freenect_device* device, void* data, uint32_t /*timestamp*/) {
    auto* self = static_cast<FreenectDepth*>(freenect_get_user(device));
    const auto* raw = static_cast<const uint16_t*>(data);
    std::vector<float>& out = self->buffers_[static_cast<size_t>(self->write_)];
    for (size_t i = 0; i < out.size(); ++i) {
      const double z = avt::plugins::kinect::RawToMetres(raw[i] & 0x07FF);
      out[i] = z >= self->k_.min_depth && z <= self->k_.max_depth ? static_cast<float>(z) : 0.0f;
    }
    self->write_ = self->shared_.exchange(self->write_ | kNew, std::memory_order_acq_rel) & kIndex;
  }

  void Close() {
    if (device_) {
      freenect_stop_depth(device_);
      freenect_close_device(device_);
      device_ = nullptr;
    }
    if (context_) {
      freenect_shutdown(context_);
      context_ = nullptr;
    }
  }

  int device_index_ = 0;
  bool replay_ = false;
  freenect_context* context_ = nullptr;
  freenect_device* device_ = nullptr;
  std::thread thread_;
  std::atomic<bool> running_{false}, failed_{false};
  // triple buffer: the capture thread writes buffers_[write_], the update reads buffers_[read_],
  // shared_ holds the third's index and kNew when it is a finished frame not yet taken
  std::vector<float> buffers_[3];
  std::atomic<int> shared_{1};
  int write_ = 0, read_ = 2;
};

const avt_plugin_descriptor_t kFreenect = {
    AVT_ABI_VERSION_INIT,
    "org.avteleop.freenect",
    "Kinect v1 through libfreenect (OpenKinect)",
    "avteleop",
    "1.0.0",
    "640x480 depth at 30 Hz over libfreenect's open USB protocol; replays fakenect dumps.",
    AVT_PLUGIN_KIND_DEPTH,
};

}  // namespace

AVT_SDK_DEFINE_ENTRY({&kFreenect, &avt::sdk::Create<FreenectDepth>});
