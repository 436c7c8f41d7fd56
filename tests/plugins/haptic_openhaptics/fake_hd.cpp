// The fake HD library: one simulated Touch (its usable workspace, 3.3 N, 1.02 N/mm) whose state the
// test sets, and a scheduler thread that runs the scheduled callbacks at 1 kHz like the real one.
#include <HD/hd.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

namespace {

std::mutex m;
double position[3] = {0, 0, 0}, velocity[3] = {0, 0, 0}, force[3] = {0, 0, 0};
int buttons = 0;
bool fail_open = false, fail_servo = false, in_frame = false, opened = false;
HDErrorInfo error{HD_SUCCESS, 0, 0};
std::vector<std::pair<HDSchedulerCallback, void*>> callbacks;
std::thread scheduler;
std::atomic<bool> running{false};
std::atomic<unsigned long> ticks{0};

void SetError(HDerror code) {
  error.errorCode = code;
  error.internalErrorCode = static_cast<int>(code) + 1000;
}

}  // namespace

extern "C" {

HHD hdInitDevice(HDstring) {
  std::lock_guard<std::mutex> lock(m);
  if (fail_open) {
    SetError(HD_COMM_ERROR);
    return HD_INVALID_HANDLE;
  }
  opened = true;
  return 1;
}
void hdMakeCurrentDevice(HHD) {}
void hdDisableDevice(HHD) { opened = false; }
void hdBeginFrame(HHD) { in_frame = true; }
void hdEndFrame(HHD) {
  in_frame = false;
  if (fail_servo) SetError(HD_DEVICE_FAULT);
}
HDErrorInfo hdGetError(void) {
  std::lock_guard<std::mutex> lock(m);
  const HDErrorInfo e = error;
  error = HDErrorInfo{HD_SUCCESS, 0, 0};
  return e;
}
HDstring hdGetErrorString(HDerror code) { return code == HD_COMM_ERROR ? "communication error" : "device fault"; }
void hdEnable(HDenum) {}
void hdDisable(HDenum) {}
void hdGetIntegerv(HDenum pname, HDint* params) {
  std::lock_guard<std::mutex> lock(m);
  if (pname == HD_CURRENT_BUTTONS) *params = buttons;
}
void hdGetDoublev(HDenum pname, HDdouble* params) {
  std::lock_guard<std::mutex> lock(m);
  switch (pname) {
    case HD_CURRENT_POSITION: for (int i = 0; i < 3; ++i) params[i] = position[i]; break;
    case HD_CURRENT_VELOCITY: for (int i = 0; i < 3; ++i) params[i] = velocity[i]; break;
    case HD_CURRENT_TRANSFORM:
      for (int i = 0; i < 16; ++i) params[i] = (i % 5 == 0) ? 1.0 : 0.0;  // identity rotation
      for (int i = 0; i < 3; ++i) params[12 + i] = position[i];
      break;
    case HD_USABLE_WORKSPACE_DIMENSIONS: {
      const double w[6] = {-80, -60, -35, 80, 60, 35};
      for (int i = 0; i < 6; ++i) params[i] = w[i];
      break;
    }
    case HD_NOMINAL_MAX_STIFFNESS: *params = 1.02; break;  // N/mm
    case HD_NOMINAL_MAX_FORCE: *params = 3.3; break;       // N
    default: break;
  }
}
HDstring hdGetString(HDenum pname) { return pname == HD_DEVICE_MODEL_TYPE ? "Touch (fake)" : ""; }
void hdSetDoublev(HDenum pname, const HDdouble* params) {
  std::lock_guard<std::mutex> lock(m);
  if (pname == HD_CURRENT_FORCE && in_frame) {
    for (int i = 0; i < 3; ++i) force[i] = params[i];
  }
}
void hdStartScheduler(void) {
  if (running.exchange(true)) return;
  scheduler = std::thread([] {
    auto next = std::chrono::steady_clock::now();
    while (running.load()) {
      next += std::chrono::milliseconds(1);
      std::this_thread::sleep_until(next);
      std::vector<std::pair<HDSchedulerCallback, void*>> now;
      {
        std::lock_guard<std::mutex> lock(m);
        now = callbacks;
      }
      for (auto& [cb, data] : now) cb(data);
      ticks.fetch_add(1);
    }
  });
}
void hdStopScheduler(void) {
  if (!running.exchange(false)) return;
  scheduler.join();
}
HDSchedulerHandle hdScheduleAsynchronous(HDSchedulerCallback cb, void* data, HDushort) {
  std::lock_guard<std::mutex> lock(m);
  callbacks.emplace_back(cb, data);
  return callbacks.size();
}
void hdUnschedule(HDSchedulerHandle h) {
  std::lock_guard<std::mutex> lock(m);
  if (h >= 1 && h <= callbacks.size()) callbacks.erase(callbacks.begin() + static_cast<long>(h - 1));
}

void fake_hd_set_stylus(const double p[3], const double v[3], int b) {
  std::lock_guard<std::mutex> lock(m);
  for (int i = 0; i < 3; ++i) {
    position[i] = p[i];
    velocity[i] = v[i];
  }
  buttons = b;
}
void fake_hd_last_force(double f[3]) {
  std::lock_guard<std::mutex> lock(m);
  for (int i = 0; i < 3; ++i) f[i] = force[i];
}
void fake_hd_fail_open(int fail) { fail_open = fail != 0; }
void fake_hd_fail_servo(int fail) { fail_servo = fail != 0; }
unsigned long fake_hd_servo_ticks(void) { return ticks.load(); }
}
