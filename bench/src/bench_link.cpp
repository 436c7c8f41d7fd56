// avteleop-bench link: the two sites' DDS link (core/link) between two processes on loopback,
// beside Cyclone DDS's own ddsperf ping-pong in the same run.
//
// This process is the cell; it starts itself again as the station (`avteleop-bench link-peer`).
// Both read the same clock (CLOCK_MONOTONIC: one machine), so one-way delays are measured
// directly: the sender puts its send time into the message (the station in the command's
// stylus.x, the cell in the status's d — carriers for the benchmark only) and the receiver
// subtracts it from the time its loop took the message.
//   1. transport: both directions at 1 kHz for 12 s, each side polling its link every 0.1 ms
//      (the loop's figure includes that polling; the link's receiver thread's arrival stamp, put
//      on the loop's clock by ReceiveCommand, gives the transport without it);
//   2. stylus -> robot command: the station at 1 kHz (the stylus's rate), the cell's loop at
//      100 Hz (the paper's Ts): the age of the command the period uses, when the period writes
//      the robot's command — what the operator's hand is behind the robot;
//   3. the cameras' cloud: a synthetic 60 000-point cloud at 30 Hz under the default 16 Mbit/s
//      budget for 12 s beside the status at 500 Hz: what reaches the station (Mbit/s, points a
//      cloud) and the statuses' delay meanwhile;
//   4. the transport of 1. again with DDS Security on (credentials made for the run by
//      link::InitCredentials: authenticated, access-controlled, every submessage and payload
//      AES-GCM encrypted), beside 1.: what security adds;
//   5. ddsperf ping/pong (size 12 B) on the same interface: its round trip, halved.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "bench.h"

#ifdef AVT_HAVE_DDS
#include "avt/link/dds_link.h"
#endif

namespace avt::bench {

namespace {

using Clock = std::chrono::steady_clock;
double Now() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

struct Stats {
  size_t n = 0;
  double p50 = 0, p99 = 0, max = 0;
};
Stats Summarise(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.n = v.size();
  s.p50 = v[v.size() / 2];
  s.p99 = v[std::min(v.size() - 1, v.size() * 99 / 100)];
  s.max = v.back();
  return s;
}
void Print(const char* what, const Stats& s) {
  std::printf("  %-44s %6zu samples   p50 %7.1f us   p99 %7.1f us   max %8.1f us\n", what, s.n, s.p50 * 1e6, s.p99 * 1e6,
              s.max * 1e6);
}

constexpr int kDomain = 77;

#ifdef AVT_HAVE_DDS
// `credentials`: a folder of link::InitCredentials (empty: a plain link)
link::DdsLinkOptions Options(const std::string& credentials, link::Role role) {
  link::DdsLinkOptions o;
  o.domain = kDomain;
  o.interface = "lo";
  o.source = "avteleop-bench link";
  o.joint_names = {"a1", "a2", "a3", "a4", "a5", "a6"};
  if (!credentials.empty()) o.security = link::CredentialsIn(credentials, role == link::Role::kCell ? "cell" : "station");
  return o;
}
#endif

}  // namespace

// The station: commands at 1 kHz for `seconds`, the cell's statuses' delays measured; prints them
// as one line for the cell to read.
int BenchLinkPeer(double seconds, const char* credentials) {
#ifdef AVT_HAVE_DDS
  link::DdsLink station(link::Role::kStation, Options(credentials ? credentials : "", link::Role::kStation));
  const double start = Now();
  while (!station.peer_present() && Now() - start < 10.0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::vector<double> delays;
  delays.reserve(static_cast<size_t>(seconds * 1000.0 * 1.2));
  cell::CellFeedback fb;
  std::vector<float> cloud;
  uint64_t clouds = 0, cloud_points = 0;
  double first_cloud = 0.0, last_cloud = 0.0;
  uint64_t k = 0;
  const double t0 = Now();
  double next_send = t0;
  while (Now() - t0 < seconds) {
    const double now = Now();
    if (now >= next_send) {
      cell::OperatorCommand c;
      c.sequence = ++k;
      c.stamp_s = c.stylus_stamp_s = now;
      c.stylus_read = c.stylus_finite = true;
      c.stylus = {Now(), 0.0, 0.0};  // the send time
      station.SendCommand(now, c);
      next_send += 0.001;
    }
    if (station.ReceiveFeedback(now, &fb) && fb.d > 0.0) delays.push_back(Now() - fb.d);
    if (station.TakeCloud(&cloud)) {
      if (clouds == 0) first_cloud = Now();
      last_cloud = Now();
      ++clouds;
      cloud_points += cloud.size() / 4;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  const Stats s = Summarise(delays);
  const double span = last_cloud - first_cloud;
  std::printf("peer %zu %.9f %.9f %.9f %llu %llu %.6f\n", s.n, s.p50, s.p99, s.max, static_cast<unsigned long long>(clouds),
              static_cast<unsigned long long>(cloud_points), span);
  return 0;
#else
  (void)seconds;
  (void)credentials;
  return 2;
#endif
}

int BenchLink(const char* self) {
#ifndef AVT_HAVE_DDS
  (void)self;
  std::printf("avteleop-bench link: this build has no Cyclone DDS (cyclonedds-dev): nothing to measure\n");
  return 2;
#else
  std::printf("avteleop-bench link: the DDS link between two processes on loopback (interface lo, domain %d)\n", kDomain);
  // the secured phase's credentials, made for this run
  char folder[] = "/tmp/avteleop-bench-link-XXXXXX";
  if (!mkdtemp(folder)) {
    std::printf("cannot make a temporary folder for the credentials\n");
    return 1;
  }
  const std::string credentials = std::string(folder) + "/credentials";
  link::InitCredentials(credentials, link::CredentialOptions{});
  Stats plain_arrivals, plain_back;
  for (int phase = 0; phase < 4; ++phase) {
    const double seconds = phase == 1 ? 30.0 : 12.0;
    const bool secured = phase == 3;
    const std::string command = std::string(self) + " link-peer " + std::to_string(seconds + 1.0) +
                                (secured ? " " + credentials : std::string());
    FILE* peer = popen(command.c_str(), "r");
    if (!peer) {
      std::printf("cannot start the station process: %s\n", command.c_str());
      return 1;
    }
    std::vector<double> delays, arrivals;
    {
      link::DdsLink cell(link::Role::kCell, Options(secured ? credentials : "", link::Role::kCell));
      const double start = Now();
      while (!cell.peer_present() && Now() - start < 10.0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      if (!cell.peer_present()) {
        std::printf("the station process did not appear within 10 s\n");
        pclose(peer);
        return 1;
      }
      cell::OperatorCommand got;
      cell::CellFeedback f;
      f.tool.valid = true;
      uint64_t k = 0;
      const double t0 = Now();
      double next = t0;
      const double period = phase == 0 || phase == 3 ? 0.001 : (phase == 1 ? 0.01 : 0.002);
      std::atomic<bool> cloud_quit{false};
      std::thread cloud_thread;
      if (phase == 2) {  // a cloud of 60 000 points on a 1 m x 0.6 m patch at 30 Hz
        cloud_thread = std::thread([&] {
          std::vector<float> xyzd(60000 * 4);
          for (size_t i = 0; i < 60000; ++i) {
            xyzd[4 * i] = 0.3f + static_cast<float>(i % 300) / 300.0f;
            xyzd[4 * i + 1] = -0.3f + static_cast<float>(i / 300) / 333.0f;
            xyzd[4 * i + 2] = 0.27f;
            xyzd[4 * i + 3] = 0.001f;
          }
          auto next_cloud = Clock::now();
          while (!cloud_quit.load()) {
            cell.PublishCloud(xyzd.data(), 60000, 30.0);
            next_cloud += std::chrono::microseconds(33333);
            std::this_thread::sleep_until(next_cloud);
          }
        });
      }
      while (Now() - t0 < seconds) {
        if (phase != 1) {
          const double now = Now();
          if (now >= next) {
            f.sequence = ++k;
            f.stamp_s = f.tool.stamp_s = now;
            f.d = Now();  // the send time
            cell.SendFeedback(now, f);
            next += period;
          }
          if (cell.ReceiveCommand(now, &got)) {
            delays.push_back(Now() - got.stylus.x());
            arrivals.push_back(got.stamp_s - got.stylus.x());  // stamp_s: when the receiver thread took it
          }
          std::this_thread::sleep_for(std::chrono::microseconds(100));
        } else {  // the control loop: one period every 10 ms; the robot's command is written now
          std::this_thread::sleep_until(Clock::time_point(std::chrono::duration_cast<Clock::duration>(
              std::chrono::duration<double>(next))));
          const double now = Now();
          if (cell.ReceiveCommand(now, &got)) delays.push_back(now - got.stylus.x());
          f.sequence = ++k;
          f.d = 0.0;  // no delay measured this phase at the station
          cell.SendFeedback(now, f);
          next += period;
        }
      }
      cloud_quit.store(true);
      if (cloud_thread.joinable()) cloud_thread.join();
    }
    char line[256] = {};
    Stats back;
    unsigned long long clouds = 0, cloud_points = 0;
    double span = 0.0;
    while (std::fgets(line, sizeof line, peer)) {
      std::sscanf(line, "peer %zu %lf %lf %lf %llu %llu %lf", &back.n, &back.p50, &back.p99, &back.max, &clouds,
                  &cloud_points, &span);
    }
    pclose(peer);
    if (phase == 0) {
      std::printf("transport (both directions at 1 kHz, 12 s, the receiver polling every 0.1 ms):\n");
      plain_arrivals = Summarise(arrivals);
      plain_back = back;
      Print("station -> cell, taken by the link's thread", plain_arrivals);
      Print("station -> cell, taken by the polling loop", Summarise(delays));
      Print("cell -> station, taken by the polling loop", back);
    } else if (phase == 3) {
      std::printf("the same with DDS Security on (PKI-DH, access control, AES-GCM on every submessage and payload):\n");
      const Stats secured_arrivals = Summarise(arrivals);
      Print("station -> cell, taken by the link's thread", secured_arrivals);
      Print("station -> cell, taken by the polling loop", Summarise(delays));
      Print("cell -> station, taken by the polling loop", back);
      std::printf("  %-44s p50 %+7.1f us   p99 %+7.1f us (station -> cell, the link's thread; cell -> station: p50 "
                  "%+.1f us, p99 %+.1f us)\n",
                  "security adds", (secured_arrivals.p50 - plain_arrivals.p50) * 1e6,
                  (secured_arrivals.p99 - plain_arrivals.p99) * 1e6, (back.p50 - plain_back.p50) * 1e6,
                  (back.p99 - plain_back.p99) * 1e6);
    } else if (phase == 1) {
      std::printf("stylus -> robot command (stylus at 1 kHz, the cell's loop at 100 Hz, 30 s):\n");
      Print("age of the command a period writes", Summarise(delays));
    } else {
      std::printf("the cameras' cloud (60 000 points at 30 Hz, budget 16 Mbit/s) beside the status at 500 Hz, 12 s:\n");
      const double rate = span > 0.0 && clouds > 1 ? static_cast<double>(clouds - 1) / span : 0.0;
      const double per = clouds ? static_cast<double>(cloud_points) / static_cast<double>(clouds) : 0.0;
      std::printf("  %-44s %6llu clouds    %.1f clouds/s, %.0f points each: %.1f Mbit/s of points (8 B each)\n",
                  "received whole at the station", clouds, rate, per, per * 8.0 * 8.0 * rate * 1e-6);
      Print("cell -> station status meanwhile", back);
    }
  }

  std::filesystem::remove_all(folder);

  // ddsperf on the same interface, in the same run
  const char* uri =
      "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
      "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
      "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";
  setenv("CYCLONEDDS_URI", uri, 1);
  std::system("(timeout 9 ddsperf -D 7 -i 78 pong >/dev/null 2>&1 &)");
  FILE* ping = popen("timeout 9 ddsperf -D 6 -i 78 ping 2>&1", "r");
  double p50 = -1, p99 = -1, max = -1;
  if (ping) {
    char line[512];
    while (std::fgets(line, sizeof line, ping)) {
      const char* m = std::strstr(line, " 50% ");
      const char* q = std::strstr(line, " 99% ");
      const char* x = std::strstr(line, " max ");
      if (m && q && x) {
        p50 = std::atof(m + 5);
        p99 = std::atof(q + 5);
        max = std::atof(x + 5);
      }
    }
    pclose(ping);
  }
  if (p50 < 0) {
    std::printf("ddsperf: no result (is cyclonedds-tools installed?)\n");
  } else {
    std::printf("ddsperf ping/pong, 12 B, same interface (its last 1 s interval; round trip halved):\n");
    std::printf("  %-44s %14s   p50 %7.1f us   p99 %7.1f us   max %8.1f us\n", "one way (round trip / 2)", "", p50 / 2,
                p99 / 2, max / 2);
  }
  return 0;
#endif
}

}  // namespace avt::bench
