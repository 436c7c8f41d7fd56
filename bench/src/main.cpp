// avteleop-bench: prints the performance figures of docs/BENCHMARKS.md.
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "bench.h"

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "kinematics") == 0) return avt::bench::BenchKinematics();
  if (argc == 2 && std::strcmp(argv[1], "controller") == 0) return avt::bench::BenchController();
  if (argc == 2 && std::strcmp(argv[1], "distance") == 0) return avt::bench::BenchDistance();
  if (argc == 2 && std::strcmp(argv[1], "haptics") == 0) return avt::bench::BenchHaptics();
  if (argc == 2 && std::strcmp(argv[1], "render") == 0) return avt::bench::BenchRender();
  if (argc == 3 && std::strcmp(argv[1], "render") == 0 && std::strcmp(argv[2], "--xr") == 0) return avt::bench::BenchRenderXr();
  if (argc == 2 && std::strcmp(argv[1], "registration") == 0) return avt::bench::BenchRegistration(true);
  if (argc == 2 && std::strcmp(argv[1], "cell") == 0) return avt::bench::BenchCell();
  if (argc >= 3 && std::strcmp(argv[1], "cell") == 0 && std::strcmp(argv[2], "--vision") == 0) {
    // cell --vision [SECONDS [CAMERA_HZ [DISPLAY_STRIDE]]]: the vision cell on the wall clock, rendered as the GUI does
    return avt::bench::BenchCellVision(argc >= 4 ? std::atof(argv[3]) : 60.0, argc >= 5 ? std::atof(argv[4]) : 0.0,
                                       argc >= 6 ? std::atoi(argv[5]) : -1);
  }
  if (argc == 2 && std::strcmp(argv[1], "link") == 0) return avt::bench::BenchLink(argv[0]);
  if ((argc == 2 || argc == 3) && std::strcmp(argv[1], "rsi") == 0) {
    return avt::bench::BenchRsi(argc == 3 ? std::atol(argv[2]) : 50000);
  }
  if (argc == 2 && std::strcmp(argv[1], "record") == 0) return avt::bench::BenchRecord();
  if (argc == 2 && std::strcmp(argv[1], "treatment") == 0) return avt::bench::BenchTreatment();
  if ((argc == 2 || argc == 3) && std::strcmp(argv[1], "wakeup") == 0) {
    return avt::bench::BenchWakeup(argc == 3 ? std::atof(argv[2]) : 60.0);
  }
  if ((argc == 3 || argc == 4) && std::strcmp(argv[1], "link-peer") == 0) {
    return avt::bench::BenchLinkPeer(std::atof(argv[2]), argc == 4 ? argv[3] : nullptr);
  }
  if (argc == 3 && std::strcmp(argv[1], "registration") == 0 && std::strcmp(argv[2], "--ours") == 0) {
    return avt::bench::BenchRegistration(false);
  }
  std::fprintf(stderr, "usage: avteleop-bench kinematics|controller|distance|haptics|render [--xr]|registration [--ours]|cell [--vision [SECONDS [CAMERA_HZ [DISPLAY_STRIDE]]]]|link|rsi [CYCLES]|wakeup [SECONDS]|record|treatment\n");
  return 2;
}
