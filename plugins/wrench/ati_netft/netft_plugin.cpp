// org.avteleop.ati.netft: an ATI Net F/T (or any F/T sensor speaking ATI's RDT over UDP) as the
// cell's force/torque sensor. The records arrive on the client's thread (netft.h) at the sensor's
// rate (up to 7 kHz); the host reads the latest one each period. README.md: parameters, the
// sensor's settings, and what to check on a real one.
#include <cmath>
#include <cstdio>
#include <string>

#include "avt/ati/netft.h"
#include "avt/sdk/sdk.h"

namespace {

class NetFt final : public avt::sdk::WrenchPlugin {
 public:
  using WrenchPlugin::WrenchPlugin;

  bool Init() override {
    avt::ati::NetFtClientConfig& c = config_;
    c.sensor_address = host().String("address", "");
    if (c.sensor_address.empty()) {
      host().Reject("address", "is required: the sensor's IPv4 address (its web page shows it)");
      return false;
    }
    const int64_t port = host().Integer("port", 49152), local = host().Integer("local_port", 0);
    if (port < 1 || port > 65535 || local < 0 || local > 65535) {
      host().Reject(port < 1 || port > 65535 ? "port" : "local_port", "must be a UDP port (local_port 0: any)");
      return false;
    }
    c.sensor_port = static_cast<uint16_t>(port);
    c.port = static_cast<uint16_t>(local);
    c.bind_address = host().String("bind", "0.0.0.0");
    c.counts_per_force = host().Number("counts_per_force", 1000000.0);
    c.counts_per_torque = host().Number("counts_per_torque", 1000000.0);
    c.silence_s = host().Number("silence", 0.02);
    c.restart_s = host().Number("restart", 0.5);
    c.rt_priority = static_cast<int>(host().Integer("rt_priority", 70));
    bias_on_start_ = host().Bool("bias_on_start", false);
    connect_timeout_s_ = host().Number("connect_timeout", 2.0);
    if (!(c.counts_per_force > 0.0) || !(c.counts_per_torque > 0.0)) {
      host().Reject(!(c.counts_per_force > 0.0) ? "counts_per_force" : "counts_per_torque",
                    "must be positive: the calibration's counts per N (per N m)");
      return false;
    }
    if (!(c.silence_s > 0.0) || !(c.restart_s > 0.0) || !(connect_timeout_s_ > 0.0) || c.rt_priority < 0 || c.rt_priority > 99) {
      host().Reject(!(c.silence_s > 0.0) ? "silence" : !(c.restart_s > 0.0) ? "restart"
                    : !(connect_timeout_s_ > 0.0)      ? "connect_timeout"
                                                      : "rt_priority",
                    "out of range (silence, restart, connect_timeout > 0; rt_priority 0..99)");
      return false;
    }
    std::string error;
    if (!client_.Open(c, &error)) {
      host().Reject(error.find("address") == 0 ? "address" : "local_port", error.c_str());
      return false;
    }
    return true;
  }

  bool Activate(double) override {
    if (host().Simulated()) {
      host().Log(AVT_LOG_ERROR, "a real sensor needs the wall clock: run with --realtime, `avteleop cell` or the GUI");
      return false;
    }
    client_.Start(&NetFt::HostNow, this);
    if (!client_.WaitForData(connect_timeout_s_)) {
      client_.Stop();
      char message[256];
      std::snprintf(message, sizeof message,
                    "no RDT record from %s:%u within %.1f s: is the sensor on, its address right, and RDT "
                    "enabled on its web page?",
                    config_.sensor_address.c_str(), static_cast<unsigned>(config_.sensor_port), connect_timeout_s_);
      host().Log(AVT_LOG_ERROR, message);
      return false;
    }
    if (bias_on_start_) client_.Bias();
    reported_silent_ = false;
    reported_ = avt::ati::NetFtStats{};
    return true;
  }

  void Deactivate() override {
    client_.Stop();
    const auto s = client_.stats();
    char message[320];
    std::snprintf(message, sizeof message,
                  "Net F/T: %llu records, %llu lost in %llu gaps, %llu repeated or late, %llu malformed, %llu from "
                  "another sender, %llu with a status, %llu requests, longest silence %.3f ms",
                  static_cast<unsigned long long>(s.records), static_cast<unsigned long long>(s.lost),
                  static_cast<unsigned long long>(s.gaps), static_cast<unsigned long long>(s.repeated),
                  static_cast<unsigned long long>(s.malformed), static_cast<unsigned long long>(s.foreign),
                  static_cast<unsigned long long>(s.bad_status), static_cast<unsigned long long>(s.requests),
                  s.max_silence_s * 1e3);
    host().Log(AVT_LOG_INFO, message);
  }

  // what the thread found, reported from the host's thread (no allocation)
  avt_status_t Update(const avt_update_context_t&) override {
    const bool silent = client_.Silent(avt::ati::NetFtClient::WallNow());
    if (silent != reported_silent_) {
      reported_silent_ = silent;
      std::snprintf(message_, sizeof message_,
                    silent ? "the Net F/T stopped streaming (no record for %.0f ms): asking it again every %.1f s"
                           : "the Net F/T streams again",
                    config_.silence_s * 1e3, config_.restart_s);
      host().Log(silent ? AVT_LOG_ERROR : AVT_LOG_WARNING, message_);
    }
    const auto s = client_.stats();
    if (s.gaps != reported_.gaps || s.malformed != reported_.malformed || s.bad_status != reported_.bad_status) {
      avt::ati::NetFtSample sample;
      const bool have = client_.ReadSample(&sample);
      std::snprintf(message_, sizeof message_,
                    "Net F/T: %llu record(s) lost, %llu malformed, %llu with status 0x%08x since the last report",
                    static_cast<unsigned long long>(s.lost - reported_.lost),
                    static_cast<unsigned long long>(s.malformed - reported_.malformed),
                    static_cast<unsigned long long>(s.bad_status - reported_.bad_status), have ? sample.status : 0u);
      host().Log(AVT_LOG_WARNING, message_);
      reported_ = s;
    }
    return AVT_OK;
  }

  avt_status_t Read(avt_wrench_sample_t* out) override {
    avt::ati::NetFtSample s;
    if (!client_.ReadSample(&s)) return AVT_ERROR_NOT_READY;
    out->struct_size = sizeof(avt_wrench_sample_t);
    const bool silent = client_.Silent(avt::ati::NetFtClient::WallNow());
    out->flags = !silent && s.status == 0 ? AVT_WRENCH_VALID : 0u;
    if (s.status & 0x00010000u) out->flags |= AVT_WRENCH_SATURATED;
    out->stamp_s = s.stamp_s;
    out->sequence = s.sequence;
    for (int i = 0; i < 3; ++i) {
      out->force[i] = s.force[i];
      out->torque[i] = s.torque[i];
    }
    return AVT_OK;
  }

 private:
  static double HostNow(void* self) { return static_cast<NetFt*>(self)->host().Now(); }

  avt::ati::NetFtClientConfig config_;
  avt::ati::NetFtClient client_;
  bool bias_on_start_ = false, reported_silent_ = false;
  double connect_timeout_s_ = 2.0;
  avt::ati::NetFtStats reported_;
  char message_[256];
};

const avt_plugin_descriptor_t kNetFt = {
    AVT_ABI_VERSION_INIT,
    "org.avteleop.ati.netft",
    "ATI Net F/T over RDT (UDP)",
    "avteleop",
    "1.0.0",
    "An ATI Net F/T: RDT real-time streaming, counts per unit from the calibration, gaps and silence reported.",
    AVT_PLUGIN_KIND_WRENCH,
};

}  // namespace

AVT_SDK_DEFINE_ENTRY({&kNetFt, &avt::sdk::Create<NetFt>});
