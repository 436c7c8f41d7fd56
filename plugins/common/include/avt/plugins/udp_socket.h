// A UDP socket for the device drivers of this tree and their simulators: numeric IPv4 addresses
// only (a device network has fixed addresses, and name resolution has no place on a real-time
// path), a receive with a sub-millisecond timeout that reports a datagram larger than the buffer
// instead of cutting it, no allocation after Bind.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

namespace avt::plugins {

inline bool ParseIpv4(const std::string& address, uint16_t port, sockaddr_in* out) {
  std::memset(out, 0, sizeof *out);
  out->sin_family = AF_INET;
  out->sin_port = htons(port);
  return inet_pton(AF_INET, address.c_str(), &out->sin_addr) == 1;
}

inline bool SameEndpoint(const sockaddr_in& a, const sockaddr_in& b) {
  return a.sin_addr.s_addr == b.sin_addr.s_addr && a.sin_port == b.sin_port;
}

inline std::string ToString(const sockaddr_in& a) {
  char text[INET_ADDRSTRLEN] = "?";
  inet_ntop(AF_INET, &a.sin_addr, text, sizeof text);
  return std::string(text) + ":" + std::to_string(ntohs(a.sin_port));
}

class UdpSocket {
 public:
  UdpSocket() = default;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  ~UdpSocket() { Close(); }

  // Bind to address:port (port 0: any free one). false with *error saying why.
  bool Bind(const std::string& address, uint16_t port, std::string* error) {
    Close();
    sockaddr_in local;
    if (!ParseIpv4(address, port, &local)) {
      *error = "'" + address + "' is not a numeric IPv4 address";
      return false;
    }
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) {
      *error = std::string("socket: ") + std::strerror(errno);
      return false;
    }
    const int on = 1;  // the kernel's arrival time of each datagram (Receive's kernel_time_s)
    ::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
      *error = "cannot bind udp " + address + ":" + std::to_string(port) + ": " + std::strerror(errno);
      Close();
      return false;
    }
    return true;
  }

  void Close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

  bool open() const { return fd_ >= 0; }

  uint16_t local_port() const {
    sockaddr_in local{};
    socklen_t length = sizeof local;
    if (fd_ < 0 || ::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &length) != 0) return 0;
    return ntohs(local.sin_port);
  }

  // A datagram waits to be read (a zero-timeout poll: safe from another thread than the reader's,
  // no allocation).
  bool Readable() const {
    if (fd_ < 0) return false;
    pollfd p{fd_, POLLIN, 0};
    return ::poll(&p, 1, 0) > 0 && (p.revents & POLLIN);
  }

  // Waits up to timeout_s for one datagram. Returns its size (which may exceed capacity: then
  // only capacity bytes were stored and the caller refuses it), 0 on timeout, -1 on an error, -2
  // for an empty datagram.
  // kernel_time_s (optional): when the kernel took the datagram in, CLOCK_REALTIME (compare with
  // RealtimeNow()): a receiving thread that was not scheduled at once still measures from there.
  long Receive(char* buffer, size_t capacity, double timeout_s, sockaddr_in* from, double* kernel_time_s = nullptr) {
    pollfd p{fd_, POLLIN, 0};
    timespec wait{};
    const double t = std::max(0.0, timeout_s);
    wait.tv_sec = static_cast<time_t>(t);
    wait.tv_nsec = static_cast<long>((t - static_cast<double>(wait.tv_sec)) * 1e9);
    const int ready = ::ppoll(&p, 1, &wait, nullptr);
    if (ready <= 0) return ready == 0 || errno == EINTR ? 0 : -1;
    iovec io{buffer, capacity};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
    msghdr m{};
    m.msg_name = from;
    m.msg_namelen = sizeof *from;
    m.msg_iov = &io;
    m.msg_iovlen = 1;
    m.msg_control = control;
    m.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &m, MSG_TRUNC);
    if (n < 0) return errno == EAGAIN || errno == EINTR ? 0 : -1;
    if (kernel_time_s) {
      *kernel_time_s = RealtimeNow();
      for (cmsghdr* c = CMSG_FIRSTHDR(&m); c; c = CMSG_NXTHDR(&m, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
          timespec stamp;
          std::memcpy(&stamp, CMSG_DATA(c), sizeof stamp);
          *kernel_time_s = static_cast<double>(stamp.tv_sec) + 1e-9 * static_cast<double>(stamp.tv_nsec);
        }
      }
    }
    return n == 0 ? -2 : static_cast<long>(n);  // -2: an empty datagram
  }

  static double RealtimeNow() {
    timespec t;
    clock_gettime(CLOCK_REALTIME, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }

  // Receive's kernel_time_s on the caller's monotonic clock, given that clock's now: the
  // datagram's age (never negative) taken off now
  static double ArrivalOnMonotonic(double kernel_time_s, double monotonic_now_s) {
    return monotonic_now_s - std::max(0.0, RealtimeNow() - kernel_time_s);
  }

  bool SendTo(const char* data, size_t size, const sockaddr_in& to) {
    return ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) == static_cast<ssize_t>(size);
  }

 private:
  int fd_ = -1;
};

}  // namespace avt::plugins
