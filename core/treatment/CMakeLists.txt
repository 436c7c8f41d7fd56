# avt::treatment: the treatment map — what the pad has polished, how long, how often, how hard
# (docs/TREATMENT.md). Off the control loop.
avt_add_module(treatment
  SOURCES src/treatment_map.cpp src/exchange.cpp
  PUBLIC_DEPS avt::geometry avt::base Eigen3::Eigen)
