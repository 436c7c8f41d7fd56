// The station of test_dds_link.cpp's cross-process test, a program of its own:
//   test_link_peer DOMAIN [CREDENTIALS]
// (CREDENTIALS: a folder of `avteleop security init`, the station's identity in it) sends operator commands on loopback for at most 8 s, echoing into stylus.z the d of the last
// cell status it received, and ends when the cell sends d = 123 (its last word). Exit 0.
#include <chrono>
#include <cstdlib>
#include <thread>

#include "avt/link/dds_link.h"

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) return 2;
  avt::link::DdsLinkOptions o;
  o.domain = std::atoi(argv[1]);
  o.interface = "lo";
  o.source = "test_link_peer";
  if (argc == 3) o.security = avt::link::CredentialsIn(argv[2], "station");
  avt::link::DdsLink station(avt::link::Role::kStation, o);
  const auto t0 = std::chrono::steady_clock::now();
  const auto since = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  avt::cell::CellFeedback fb;
  double echo = -1.0;
  for (uint64_t k = 1; since() < 8.0; ++k) {
    if (station.ReceiveFeedback(since(), &fb)) echo = fb.d;
    avt::cell::OperatorCommand c;
    c.sequence = k;
    c.stamp_s = since();
    c.stylus_read = c.stylus_finite = true;
    c.stylus_stamp_s = c.stamp_s;
    c.stylus = {0.5, 0.0, echo};
    station.SendCommand(since(), c);
    if (echo == 123.0) return 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return 1;  // the cell never said its last word
}
