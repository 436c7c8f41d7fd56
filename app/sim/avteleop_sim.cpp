// avteleop-sim: the robot site's devices as they behave on the wire, for a robot site with no
// hardware (and for tests): a KUKA controller running RSI and an ATI Net F/T, each a UDP peer with
// its timing and failure rules, in one process so that the F/T sensor feels the simulated robot's
// tool against the workpiece. docs/DEPLOYMENT.md and the plugins' READMEs say how to use them.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "avt/ati/netft.h"
#include "avt/base/error.h"
#include "avt/config/cell_config.h"
#include "avt/geometry/mesh.h"
#include "avt/kinematics/chain.h"
#include "avt/kinematics/rpy.h"
#include "avt/kuka/rsi_simulator.h"
#include "avt/plugins/pad_contact.h"

namespace {

constexpr const char* kUsage = R"(usage: avteleop-sim [--cell FILE] [--duration S] DEVICE [OPTIONS] [DEVICE [OPTIONS]]

Devices on the wire, each on UDP (loopback by default), until Ctrl-C or --duration:
  rsi     a KUKA robot controller running RSI: sends the state telegram every cycle, applies the
          answers' corrections to a simulated KR6's joints, stops after --timeout late answers
          in a row, as the RSI option does.
            --to ADDR:PORT    the external PC (default 127.0.0.1:49152)
            --bind ADDR:PORT  its own address (default 127.0.0.1:49153)
            --cycle S         0.004 (IPO_FAST, default) or 0.012
            --timeout N       late answers in a row before RSI stops (default 100)
            --exit-on-stop    end when RSI has stopped
  netft   an ATI Net F/T streaming RDT records at its rate to whoever asks.
            --bind ADDR:PORT  its address (default 127.0.0.1:49252; a real one uses port 49152)
            --rate HZ         records per second (default 1000)
            --counts-per-force C, --counts-per-torque C   (default 1000000 each)
            --noise N         N, the force noise's standard deviation (default 0.05)
            --status WORD     a status word in every record (default 0)
  Faults, for either: --drop P --duplicate P --reorder P --garble P (probabilities per packet),
  --silent-after S (the device stops sending), --seed N; rsi also --late P[:S] (a telegram sent
  S late, default 6 ms), --stop-after S (the robot's own stop).

--cell FILE gives the robot (URDF, home position: the simulated KR6 starts there), the workpiece
and the tool (the F/T sensor's load: the polishing pad against the workpiece, as the simulated F/T
plugin models it; without rsi the robot stands at home). Default: the embedded default cell.
)";

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

[[noreturn]] void Usage(const std::string& message) {
  std::fprintf(stderr, "avteleop-sim: %s\n\n%s", message.c_str(), kUsage);
  std::exit(2);
}

double Number(const std::string& option, const std::string& value, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (end == value.c_str() || *end != '\0' || !(v >= lo && v <= hi)) {
    Usage(option + " needs a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], not '" + value + "'");
  }
  return v;
}

void Endpoint(const std::string& option, const std::string& value, std::string* address, uint16_t* port) {
  const auto colon = value.rfind(':');
  if (colon == std::string::npos) Usage(option + " needs ADDR:PORT");
  *address = value.substr(0, colon);
  *port = static_cast<uint16_t>(Number(option, value.substr(colon + 1), 0, 65535));
}

struct Faults {
  double drop = 0, duplicate = 0, reorder = 0, garble = 0, late = 0, late_s = 0.006, silent_after = -1, stop_after = -1;
  uint32_t seed = 1;
};

// options common to both devices; true when taken
bool FaultOption(const std::string& a, std::vector<std::string>& args, size_t& i, Faults* f, bool rsi) {
  auto value = [&] {
    if (i + 1 >= args.size()) Usage(a + " needs a value");
    return args[++i];
  };
  if (a == "--drop") f->drop = Number(a, value(), 0, 1);
  else if (a == "--duplicate") f->duplicate = Number(a, value(), 0, 1);
  else if (a == "--reorder") f->reorder = Number(a, value(), 0, 1);
  else if (a == "--garble") f->garble = Number(a, value(), 0, 1);
  else if (a == "--silent-after") f->silent_after = Number(a, value(), 0, 1e6);
  else if (a == "--seed") f->seed = static_cast<uint32_t>(Number(a, value(), 0, 4294967295.0));
  else if (rsi && a == "--stop-after") f->stop_after = Number(a, value(), 0, 1e6);
  else if (rsi && a == "--late") {
    const std::string v = value();
    const auto colon = v.find(':');
    f->late = Number(a, v.substr(0, colon), 0, 1);
    if (colon != std::string::npos) f->late_s = Number(a, v.substr(colon + 1), 0, 1);
  } else {
    return false;
  }
  return true;
}

constexpr double kDeg = 180.0 / M_PI;

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::fputs(kUsage, args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  std::string cell_file = avt::config::DefaultCellConfigPath().string();
  double duration = -1.0;
  bool rsi = false, netft = false, exit_on_stop = false;
  avt::kuka::RsiSimConfig rc;
  rc.bind_address = "127.0.0.1";
  rc.port = 49153;
  avt::ati::NetFtSimConfig nc;
  nc.port = 49252;
  Faults rf, nf;
  double noise = 0.05;
  std::string device;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&] {
      if (i + 1 >= args.size()) Usage(a + " needs a value");
      return args[++i];
    };
    if (a == "rsi" || a == "netft") {
      device = a;
      (a == "rsi" ? rsi : netft) = true;
    } else if (a == "--cell") {
      cell_file = value();
    } else if (a == "--duration") {
      duration = Number(a, value(), 0, 1e6);
    } else if (device == "rsi" && a == "--to") {
      Endpoint(a, value(), &rc.client_address, &rc.client_port);
    } else if (device == "rsi" && a == "--bind") {
      Endpoint(a, value(), &rc.bind_address, &rc.port);
    } else if (device == "rsi" && a == "--cycle") {
      rc.cycle_s = Number(a, value(), 0.004, 0.012);
      if (rc.cycle_s != 0.004 && rc.cycle_s != 0.012) Usage("--cycle is 0.004 or 0.012");
    } else if (device == "rsi" && a == "--timeout") {
      rc.timeout_count = static_cast<int>(Number(a, value(), 1, 100000));
    } else if (device == "rsi" && a == "--exit-on-stop") {
      exit_on_stop = true;
    } else if (device == "netft" && a == "--bind") {
      Endpoint(a, value(), &nc.bind_address, &nc.port);
    } else if (device == "netft" && a == "--rate") {
      nc.rate_hz = Number(a, value(), 1, 10000);
    } else if (device == "netft" && a == "--counts-per-force") {
      nc.counts_per_force = Number(a, value(), 1, 1e9);
    } else if (device == "netft" && a == "--counts-per-torque") {
      nc.counts_per_torque = Number(a, value(), 1, 1e9);
    } else if (device == "netft" && a == "--noise") {
      noise = Number(a, value(), 0, 100);
    } else if (device == "netft" && a == "--status") {
      nc.status = static_cast<uint32_t>(std::strtoul(value().c_str(), nullptr, 0));
    } else if (!device.empty() && FaultOption(a, args, i, device == "rsi" ? &rf : &nf, device == "rsi")) {
    } else {
      Usage("unknown option '" + a + "'" + (device.empty() ? " (before a device: rsi, netft)" : " for " + device));
    }
  }
  if (!rsi && !netft) Usage("name a device: rsi, netft, or both");

  try {
    const auto cell = avt::config::LoadCellConfig(cell_file);
    const auto tcp = avt::kinematics::Chain::FromUrdfFile(cell.robot.urdf, cell.robot.base_link, cell.robot.tip_link);
    if (tcp.num_joints() != avt::kuka::kAxes) {
      throw avt::ConfigError(cell_file, "robot.tip_link", "the simulated KUKA has 6 axes; this chain has " +
                                                              std::to_string(tcp.num_joints()));
    }
    // the robot: the cell's home, its URDF's limits and speeds, in the controller's degrees
    for (int i = 0; i < avt::kuka::kAxes; ++i) {
      const auto& j = tcp.joint(i);
      rc.initial_deg[i] = (cell.robot.home.empty() ? 0.5 * (j.lower + j.upper) : cell.robot.home[static_cast<size_t>(i)]) * kDeg;
      rc.lower_deg[i] = j.lower * kDeg;
      rc.upper_deg[i] = j.upper * kDeg;
      rc.speed_deg_s[i] = j.velocity * kDeg;
    }
    rc.drop = rf.drop;
    rc.duplicate = rf.duplicate;
    rc.reorder = rf.reorder;
    rc.garble = rf.garble;
    rc.late = rf.late;
    rc.late_s = rf.late_s;
    rc.silent_after_s = rf.silent_after;
    rc.stop_after_s = rf.stop_after;
    rc.seed = rf.seed;
    rc.duration_s = duration;
    rc.exit_on_stop = exit_on_stop;
    nc.drop = nf.drop;
    nc.duplicate = nf.duplicate;
    nc.reorder = nf.reorder;
    nc.garble = nf.garble;
    nc.silent_after_s = nf.silent_after;
    nc.seed = nf.seed;
    nc.duration_s = duration;

    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    std::string error;
    avt::kuka::RsiSimulator rsi_sim;
    avt::ati::NetFtSimulator netft_sim;
    avt::Latest<std::array<double, avt::kuka::kAxes>> joints;  // the robot's, for the F/T sensor
    std::array<double, avt::kuka::kAxes> home{};
    for (int i = 0; i < avt::kuka::kAxes; ++i) home[static_cast<size_t>(i)] = rc.initial_deg[i];
    joints.Write(home);
    if (rsi) {
      if (!rsi_sim.Open(rc, &error)) throw avt::ConfigError("rsi", "--bind", error);
      rsi_sim.OnCycle([&joints](const double* q_deg, double) {
        std::array<double, avt::kuka::kAxes> q;
        std::memcpy(q.data(), q_deg, sizeof(double) * q.size());
        joints.Write(q);
      });
      std::printf("[avteleop-sim] rsi: a KUKA controller on udp %s:%u, telegrams every %.0f ms to %s:%u, RSI stops "
                  "after %d late answers in a row; the KR6 at the cell's home\n",
                  rc.bind_address.c_str(), static_cast<unsigned>(rsi_sim.local_port()), rc.cycle_s * 1e3,
                  rc.client_address.c_str(), static_cast<unsigned>(rc.client_port), rc.timeout_count);
    }
    std::optional<avt::plugins::PadContact> contact;
    if (netft) {
      if (!netft_sim.Open(nc, &error)) throw avt::ConfigError("netft", "--bind", error);
      if (cell.tool && !cell.tool->sensor_link.empty()) {
        auto sensor = avt::kinematics::Chain::FromUrdfFile(cell.robot.urdf, cell.robot.base_link, cell.tool->sensor_link);
        avt::plugins::PadParams pad;  // the default cell's pad (plugins/wrench/sim/README.md)
        pad.pad = 0.0033;
        pad.mass = cell.tool->mass;
        pad.com = Eigen::Vector3d(cell.tool->com[0], cell.tool->com[1], cell.tool->com[2]);
        contact.emplace(tcp, std::move(sensor), avt::geometry::MeshDistance(avt::geometry::LoadMesh(cell.workpiece.mesh)), pad);
        Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();
        const auto& w = cell.workpiece.X_BO;
        X_BW.linear() = avt::kinematics::RotationFromRpy({w.rpy[0], w.rpy[1], w.rpy[2]});
        X_BW.translation() = Eigen::Vector3d(w.xyz[0], w.xyz[1], w.xyz[2]);
        contact->SetWorkpiecePose(X_BW);
      }
      // the load: the pad's contact and the tool's weight when the robot moves, a bias and noise
      // as the simulated F/T plugin has them (the host's compensation removes the bias)
      auto rng = std::make_shared<std::mt19937>(nf.seed);
      auto last = std::make_shared<std::pair<std::array<double, avt::kuka::kAxes>, Eigen::Matrix<double, 6, 1>>>();
      last->first.fill(1e9);
      auto last_t = std::make_shared<double>(0.0);
      netft_sim.SetSource([&, rng, last, last_t, noise](double t, double w[6]) {
        std::array<double, avt::kuka::kAxes> q_deg;
        joints.Read(&q_deg);
        if (contact && q_deg != last->first) {  // the robot moved (a new RSI cycle): the load anew
          avt::kinematics::JointVector q(avt::kuka::kAxes);
          for (int i = 0; i < avt::kuka::kAxes; ++i) q[i] = q_deg[static_cast<size_t>(i)] / kDeg;
          Eigen::Vector3d force, torque;
          contact->Compute(q, std::max(1e-4, t - *last_t), &force, &torque);
          last->second << force, torque;
          last->first = q_deg;
          *last_t = t;
        }
        static const double kBias[6] = {0.8, -0.5, 1.5, 0.02, -0.01, 0.005};
        std::normal_distribution<double> n(0.0, noise);
        for (int i = 0; i < 6; ++i) w[i] = last->second[i] + kBias[i] + (i < 3 ? 1.0 : 0.01) * n(*rng);
      });
      std::printf("[avteleop-sim] netft: a Net F/T on udp %s:%u, %.0f records/s to whoever asks\n", nc.bind_address.c_str(),
                  static_cast<unsigned>(netft_sim.local_port()), nc.rate_hz);
    }
    std::fflush(stdout);
    std::string rsi_end, netft_end;
    std::thread rsi_thread, netft_thread;
    if (rsi) rsi_thread = std::thread([&] {
        rsi_end = rsi_sim.Run(g_stop);
        if (exit_on_stop) g_stop = true;
      });
    if (netft) netft_thread = std::thread([&] { netft_end = netft_sim.Run(g_stop); });
    if (rsi) rsi_thread.join();
    if (netft) netft_thread.join();
    if (rsi) {
      avt::kuka::RsiSimStatus s;
      rsi_sim.Status(&s);
      std::printf("[avteleop-sim] rsi: %s; %llu cycles, %llu answers, %llu late%s%s\n", rsi_end.c_str(),
                  static_cast<unsigned long long>(s.cycles), static_cast<unsigned long long>(s.answers),
                  static_cast<unsigned long long>(s.late_total), s.stopped ? "; the robot stopped: " : "",
                  s.stopped ? s.reason : "");
    }
    if (netft) {
      std::printf("[avteleop-sim] netft: %s; %llu records sent\n", netft_end.c_str(),
                  static_cast<unsigned long long>(netft_sim.records_sent()));
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "avteleop-sim: %s\n", e.what());
    return 1;
  }
}
