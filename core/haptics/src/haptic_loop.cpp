#include "avt/haptics/haptic_loop.h"

#include <pthread.h>
#include <sched.h>

#include <chrono>

namespace avt::haptics {

HapticLoop::HapticLoop(HapticRenderer* renderer, HapticDevice* device, double period_s)
    : renderer_(renderer), device_(device), period_s_(period_s) {}

HapticLoop::~HapticLoop() { Stop(); }

void HapticLoop::SetTool(const ToolSample& tool) {
  ToolWire w{};
  for (int i = 0; i < 3; ++i) {
    w.p[i] = tool.p[i];
    w.v[i] = tool.v[i];
    w.a[i] = tool.a[i];
  }
  w.stamp_s = tool.stamp_s;
  w.valid = tool.valid;
  tool_.Write(w);
}

bool HapticLoop::Stylus(StylusSample* out) const {
  StylusWire w;
  if (!stylus_.Read(&w)) return false;
  out->stylus_B = Eigen::Vector3d(w.stylus_B[0], w.stylus_B[1], w.stylus_B[2]);
  out->force = Eigen::Vector3d(w.force[0], w.force[1], w.force[2]);
  out->stamp_s = w.stamp_s;
  out->tick = w.tick;
  out->buttons = w.buttons;
  out->valid = w.valid;
  out->contact = w.contact;
  return true;
}

void HapticLoop::Start(bool realtime, size_t record_periods) {
  if (running()) return;
  stop_.store(false);
  want_realtime_.store(realtime);
  record_ = record_periods;
  periods_.clear();
  periods_.reserve(record_periods);  // allocated here, on the starting thread, never in the loop
  running_.store(true, std::memory_order_release);
  thread_ = std::thread([this] { Run(); });
}

void HapticLoop::Stop() {
  if (!thread_.joinable()) return;
  stop_.store(true, std::memory_order_release);
  thread_.join();
  running_.store(false, std::memory_order_release);
}

void HapticLoop::Run() {
  if (want_realtime_.load()) {
    sched_param param{};
    param.sched_priority = 80;
    realtime_granted_.store(pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0);
  }
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s_));
  auto next = start;
  auto last = start;
  bool have_last = false;
  ToolSample tool;
  ToolWire tool_wire{};
  HapticCommand command;
  StylusWire out{};
  uint64_t tick = 0;
  while (!stop_.load(std::memory_order_acquire)) {
    next += period;
    std::this_thread::sleep_until(next);
    const auto now = Clock::now();
    if (have_last && periods_.size() < record_) periods_.push_back(std::chrono::duration<double>(now - last).count());
    last = now;
    have_last = true;
    const double t = std::chrono::duration<double>(now - start).count();
    if (tool_.Read(&tool_wire)) {
      tool.p = Eigen::Vector3d(tool_wire.p[0], tool_wire.p[1], tool_wire.p[2]);
      tool.v = Eigen::Vector3d(tool_wire.v[0], tool_wire.v[1], tool_wire.v[2]);
      tool.a = Eigen::Vector3d(tool_wire.a[0], tool_wire.a[1], tool_wire.a[2]);
      tool.stamp_s = tool_wire.stamp_s;
      tool.valid = tool_wire.valid;
    }
    command_.Read(&command);
    if (command.zoom > 0.0 && command.zoom != renderer_->mapping().zoom()) {
      Eigen::Vector3d p, v;
      uint32_t buttons;
      double stamp;
      if (device_->Read(&p, &v, &buttons, &stamp)) renderer_->mapping().SetZoom(command.zoom, p);
    }
    Eigen::Vector3d p, v;
    uint32_t buttons = 0;
    double stamp = 0.0;
    out.tick = tick++;
    if (!device_->Update(t, period_s_) || !device_->Read(&p, &v, &buttons, &stamp)) {
      failures_.fetch_add(1, std::memory_order_relaxed);
      device_->Write(Eigen::Vector3d::Zero());
      out.valid = false;
      out.force[0] = out.force[1] = out.force[2] = 0.0;
    } else {
      const HapticOutput& h = renderer_->Tick(p, v, tool, command.feedback, t, period_s_);
      device_->Write(h.force);
      for (int i = 0; i < 3; ++i) {
        out.stylus_B[i] = h.stylus_B[i];
        out.force[i] = h.force[i];
      }
      out.buttons = buttons;
      out.contact = h.contact;
      out.stamp_s = stamp;
      out.valid = true;
    }
    stylus_.Write(out);
    ticks_.fetch_add(1, std::memory_order_release);
    if (Clock::now() > next + 10 * period) next = Clock::now();  // fell far behind: do not burst
  }
  device_->Write(Eigen::Vector3d::Zero());
}

}  // namespace avt::haptics
