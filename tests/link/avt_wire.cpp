// avt-wire: a network cable with a bad day, in user space. This kernel has no `netem`, so delay,
// jitter, reordering and loss between two network namespaces are made here: the program runs in a
// middle namespace holding one end of two veth pairs (A and B) and copies every Ethernet frame
// that arrives on one to the other, each after its own delay (delay ± jitter, uniform; frames
// overtake each other when the jitter says so) unless it is lost (probability `loss`, or while the
// wire is cut). Layer 2, so it is transparent to what runs over it — ARP, DDS discovery, unicast
// and multicast, a robot controller's UDP — and needs root (packet sockets).
//
//   avt-wire --a IF --b IF [--delay S] [--jitter S] [--loss P] [--seed N] [--duration S]
//            [--cut-at S --cut-for S]
//
// Bounded: it exits after --duration seconds (default 600) and holds at most 8192 frames in
// flight. On exit it prints what it carried: frames each way, lost, cut, overtaken.
#include <arpa/inet.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <queue>
#include <random>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double Now() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

int OpenPort(const std::string& name) {
  const int fd = socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
  if (fd < 0) {
    std::perror("avt-wire: socket(AF_PACKET) (needs root)");
    std::exit(1);
  }
  sockaddr_ll addr{};
  addr.sll_family = AF_PACKET;
  addr.sll_protocol = htons(ETH_P_ALL);
  addr.sll_ifindex = static_cast<int>(if_nametoindex(name.c_str()));
  if (addr.sll_ifindex == 0 || bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    std::fprintf(stderr, "avt-wire: no interface '%s' here\n", name.c_str());
    std::exit(1);
  }
  // every frame with its virtio-net header: a veth's frames leave with their checksums still to
  // be filled in (offloaded) and possibly as one large segment; handing the header back with the
  // frame lets the kernel finish both on the way out (without it, UDP arrives with bad checksums)
  const int on = 1;
  if (setsockopt(fd, SOL_PACKET, PACKET_VNET_HDR, &on, sizeof on) != 0) {
    std::perror("avt-wire: PACKET_VNET_HDR");
    std::exit(1);
  }
  return fd;
}

struct Frame {
  double release = 0.0;
  uint64_t order = 0;  // arrival order, to count overtaking
  int to = 0;          // 0: out on A, 1: out on B
  std::vector<unsigned char> bytes;
  bool operator>(const Frame& o) const { return release > o.release; }
};

double Number(const char* s, const char* option) {
  char* end = nullptr;
  const double x = std::strtod(s, &end);
  if (end == s || *end || !(x >= 0.0)) {
    std::fprintf(stderr, "avt-wire: %s needs a number >= 0, not '%s'\n", option, s);
    std::exit(2);
  }
  return x;
}

}  // namespace

int main(int argc, char** argv) {
  std::string a, b;
  double delay = 0.0, jitter = 0.0, loss = 0.0, duration = 600.0, cut_at = -1.0, cut_for = 0.0;
  unsigned seed = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string o = argv[i];
    if (o == "--a") a = argv[i + 1];
    else if (o == "--b") b = argv[i + 1];
    else if (o == "--delay") delay = Number(argv[i + 1], "--delay");
    else if (o == "--jitter") jitter = Number(argv[i + 1], "--jitter");
    else if (o == "--loss") loss = Number(argv[i + 1], "--loss");
    else if (o == "--seed") seed = static_cast<unsigned>(Number(argv[i + 1], "--seed"));
    else if (o == "--duration") duration = Number(argv[i + 1], "--duration");
    else if (o == "--cut-at") cut_at = Number(argv[i + 1], "--cut-at");
    else if (o == "--cut-for") cut_for = Number(argv[i + 1], "--cut-for");
    else {
      std::fprintf(stderr, "avt-wire: unknown option '%s'\n", o.c_str());
      return 2;
    }
  }
  if (a.empty() || b.empty() || jitter > delay || loss > 1.0) {
    std::fprintf(stderr, "usage: avt-wire --a IF --b IF [--delay S] [--jitter S <= delay] [--loss P <= 1] [--seed N] "
                         "[--duration S] [--cut-at S --cut-for S]\n");
    return 2;
  }
  const int fd[2] = {OpenPort(a), OpenPort(b)};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::priority_queue<Frame, std::vector<Frame>, std::greater<Frame>> in_flight;
  uint64_t carried[2] = {0, 0}, lost = 0, cut = 0, overtaken = 0, overflow = 0, order = 0, last_sent = 0;
  const double start = Now();
  unsigned char buffer[65536];
  while (Now() - start < duration) {
    // wait for a frame or for the next release, whichever comes first (to the microsecond: a
    // millisecond poll would spin through the last millisecond before every release)
    double wait = 0.05;
    if (!in_flight.empty()) wait = std::clamp(in_flight.top().release - Now(), 0.0, 0.05);
    timespec timeout{0, static_cast<long>(wait * 1e9)};
    pollfd p[2] = {{fd[0], POLLIN, 0}, {fd[1], POLLIN, 0}};
    ppoll(p, 2, &timeout, nullptr);
    for (int side = 0; side < 2; ++side) {
      if (!(p[side].revents & POLLIN)) continue;
      for (int burst = 0; burst < 256; ++burst) {
        sockaddr_ll from{};
        socklen_t length = sizeof from;
        const ssize_t n = recvfrom(fd[side], buffer, sizeof buffer, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &length);
        if (n <= 0) break;
        if (from.sll_pkttype == PACKET_OUTGOING) continue;  // our own writes, seen again
        const double t = Now() - start;
        if (cut_at >= 0.0 && t >= cut_at && t < cut_at + cut_for) {
          ++cut;
          continue;
        }
        if (unit(rng) < loss) {
          ++lost;
          continue;
        }
        if (in_flight.size() >= 8192) {
          ++overflow;
          continue;
        }
        Frame f;
        f.release = Now() + delay + (jitter > 0.0 ? (2.0 * unit(rng) - 1.0) * jitter : 0.0);
        f.order = ++order;
        f.to = 1 - side;
        f.bytes.assign(buffer, buffer + n);
        in_flight.push(std::move(f));
      }
    }
    while (!in_flight.empty() && in_flight.top().release <= Now()) {
      const Frame& f = in_flight.top();
      if (f.order < last_sent) ++overtaken;
      last_sent = std::max(last_sent, f.order);
      if (send(fd[f.to], f.bytes.data(), f.bytes.size(), 0) > 0) ++carried[f.to];
      in_flight.pop();
    }
  }
  std::printf("avt-wire: %llu frames to %s, %llu to %s, %llu lost, %llu cut, %llu overtaken, %llu over the in-flight cap\n",
              static_cast<unsigned long long>(carried[0]), a.c_str(), static_cast<unsigned long long>(carried[1]),
              b.c_str(), static_cast<unsigned long long>(lost), static_cast<unsigned long long>(cut),
              static_cast<unsigned long long>(overtaken), static_cast<unsigned long long>(overflow));
  return 0;
}
