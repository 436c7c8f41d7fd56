// The Phantom Omni / Touch through 3D Systems' OpenHaptics HD API. The SDK is not in Debian: this
// plugin builds only where it is installed (CMakeLists.txt says at configure time when it is not).
//
// The HD scheduler runs its own 1 kHz servo thread; our callback there reads the stylus and renders
// the latest force the host wrote. The host's read_state/write_force exchange with it through
// lock-free latest-value cells (avt::Latest), so neither side waits. HD units are mm, mm/s and
// N/mm; the ABI's are m, m/s and N/m. Button 1 (the stylus's front button) is the deadman.
#include <HD/hd.h>

#include <atomic>
#include <cmath>
#include <cstdio>

#include "avt/base/latest.h"
#include "avt/sdk/sdk.h"

namespace {

struct ServoState {
  double position[3];  // m
  double velocity[3];  // m/s
  double rotation[4];  // w, x, y, z
  double stamp_s;
  uint32_t buttons;
  uint32_t errors;
};

struct Force {
  double f[3];  // N
};

class OpenHapticsStylus final : public avt::sdk::HapticPlugin {
 public:
  using HapticPlugin::HapticPlugin;

  bool Init() override {
    const std::string device = host().String("device", "");  // "" : the default device
    max_force_ = host().Number("max_force", 1.0);
    if (!(max_force_ > 0.0)) return host().Reject("max_force", "must be > 0 N"), false;
    handle_ = hdInitDevice(device.empty() ? HD_DEFAULT_DEVICE : device.c_str());
    const HDErrorInfo error = hdGetError();
    if (HD_DEVICE_ERROR(error)) {
      char text[256];
      std::snprintf(text, sizeof text, "cannot open the haptic device '%s': %s (HD error 0x%x, internal %d)",
                    device.empty() ? "default" : device.c_str(), hdGetErrorString(error.errorCode),
                    error.errorCode, error.internalErrorCode);
      host().Log(AVT_LOG_ERROR, text);
      handle_ = HD_INVALID_HANDLE;
      return false;
    }
    hdMakeCurrentDevice(handle_);
    HDdouble workspace[6] = {0, 0, 0, 0, 0, 0}, stiffness = 0.0, force = 0.0;
    hdGetDoublev(HD_USABLE_WORKSPACE_DIMENSIONS, workspace);  // mm: min x, y, z, max x, y, z
    hdGetDoublev(HD_NOMINAL_MAX_STIFFNESS, &stiffness);       // N/mm
    hdGetDoublev(HD_NOMINAL_MAX_FORCE, &force);               // N
    for (int i = 0; i < 3; ++i) {
      limits_.workspace_min[i] = 1e-3 * workspace[i];
      limits_.workspace_max[i] = 1e-3 * workspace[3 + i];
      limits_.max_force_n[i] = std::fmin(max_force_, force > 0.0 ? force : max_force_);
    }
    limits_.max_stiffness_n_per_m = 1e3 * stiffness;
    const char* model = hdGetString(HD_DEVICE_MODEL_TYPE);
    char text[256];
    std::snprintf(text, sizeof text, "opened %s: max force %.2f N (rendering at most %.2f N), stiffness %.0f N/m",
                  model ? model : "a haptic device", force, limits_.max_force_n[0], limits_.max_stiffness_n_per_m);
    host().Log(AVT_LOG_INFO, text);
    return true;
  }

  ~OpenHapticsStylus() override {
    if (handle_ != HD_INVALID_HANDLE) hdDisableDevice(handle_);
  }

  bool Activate(double /*period_s*/) override {
    force_.Write(Force{{0.0, 0.0, 0.0}});
    hdEnable(HD_FORCE_OUTPUT);
    servo_ = hdScheduleAsynchronous(&OpenHapticsStylus::Servo, this, HD_MAX_SCHEDULER_PRIORITY);
    hdStartScheduler();
    const HDErrorInfo error = hdGetError();
    if (HD_DEVICE_ERROR(error)) {
      char text[256];
      std::snprintf(text, sizeof text, "cannot start the HD scheduler: %s (HD error 0x%x)",
                    hdGetErrorString(error.errorCode), error.errorCode);
      host().Log(AVT_LOG_ERROR, text);
      return false;
    }
    return true;
  }

  void Deactivate() override {
    force_.Write(Force{{0.0, 0.0, 0.0}});
    hdStopScheduler();
    hdUnschedule(servo_);
    hdDisable(HD_FORCE_OUTPUT);
  }

  void Limits(avt_haptic_limits_t* limits) override {
    *limits = limits_;
    limits->struct_size = sizeof *limits;
  }

  avt_status_t ReadState(avt_haptic_state_t* state) override {
    ServoState s;
    if (!state_.Read(&s)) return AVT_ERROR_NOT_READY;
    if (s.errors != 0) return AVT_ERROR_DEVICE;
    state->struct_size = sizeof *state;
    state->buttons = s.buttons;
    state->stamp_s = s.stamp_s;
    for (int i = 0; i < 3; ++i) {
      state->stylus.position[i] = s.position[i];
      state->velocity[i] = s.velocity[i];
    }
    for (int i = 0; i < 4; ++i) state->stylus.orientation[i] = s.rotation[i];
    return AVT_OK;
  }

  avt_status_t WriteForce(const double force[3]) override {
    Force f{};
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(force[i])) {
        force_.Write(Force{{0.0, 0.0, 0.0}});
        return AVT_ERROR_NOT_FINITE;
      }
      f.f[i] = std::fmax(-limits_.max_force_n[i], std::fmin(limits_.max_force_n[i], force[i]));
    }
    force_.Write(f);
    return AVT_OK;
  }

 private:
  // the HD servo thread, 1 kHz
  static HDCallbackCode HDCALLBACK Servo(void* user) {
    auto* self = static_cast<OpenHapticsStylus*>(user);
    hdBeginFrame(self->handle_);
    HDdouble p[3], v[3], m[16];
    HDint buttons = 0;
    hdGetDoublev(HD_CURRENT_POSITION, p);   // mm
    hdGetDoublev(HD_CURRENT_VELOCITY, v);   // mm/s
    hdGetDoublev(HD_CURRENT_TRANSFORM, m);  // column-major 4 x 4, mm
    hdGetIntegerv(HD_CURRENT_BUTTONS, &buttons);
    Force f{};
    self->force_.Read(&f);
    hdSetDoublev(HD_CURRENT_FORCE, f.f);
    hdEndFrame(self->handle_);
    const HDErrorInfo error = hdGetError();
    ServoState s{};
    for (int i = 0; i < 3; ++i) {
      s.position[i] = 1e-3 * p[i];
      s.velocity[i] = 1e-3 * v[i];
    }
    // the rotation part of the column-major transform, as a quaternion
    const double r00 = m[0], r11 = m[5], r22 = m[10], r21 = m[6], r12 = m[9], r02 = m[8], r20 = m[2], r10 = m[1],
                 r01 = m[4];
    const double w = 0.5 * std::sqrt(std::fmax(0.0, 1.0 + r00 + r11 + r22));
    const double k = w > 1e-9 ? 0.25 / w : 0.0;
    s.rotation[0] = w;
    s.rotation[1] = (r21 - r12) * k;
    s.rotation[2] = (r02 - r20) * k;
    s.rotation[3] = (r10 - r01) * k;
    s.buttons = (buttons & HD_DEVICE_BUTTON_1) ? AVT_HAPTIC_BUTTON_DEADMAN : 0u;
    s.stamp_s = self->host().Now();
    s.errors = HD_DEVICE_ERROR(error) ? 1u : 0u;
    self->state_.Write(s);
    return HD_CALLBACK_CONTINUE;
  }

  HHD handle_ = HD_INVALID_HANDLE;
  HDSchedulerHandle servo_ = 0;
  double max_force_ = 1.0;
  avt_haptic_limits_t limits_{};
  avt::Latest<ServoState> state_;
  avt::Latest<Force> force_;
};

const avt_plugin_descriptor_t kOpenHaptics = {
    AVT_ABI_VERSION_INIT,
    "org.avteleop.openhaptics",
    "Phantom Omni / Touch (OpenHaptics HD API)",
    "avteleop",
    "1.0.0",
    "3D Systems' Touch-class styli through the HD API; button 1 is the deadman.",
    AVT_PLUGIN_KIND_HAPTIC,
};

}  // namespace

AVT_SDK_DEFINE_ENTRY({&kOpenHaptics, &avt::sdk::Create<OpenHapticsStylus>});
