// The treatment map's values from the thread that accumulates them (the journal's writer) to the
// one that draws them (the GUI): the newest copy under a mutex. Neither side is a real-time loop;
// the writer publishes at most every `min_period_s` of wall time, and after the first copy only
// the values move (the elements never change).
#pragma once

#include <chrono>
#include <mutex>
#include <optional>

#include "avt/treatment/treatment_map.h"

namespace avt::treatment {

class MapExchange {
 public:
  explicit MapExchange(double min_period_s = 0.1) : min_period_(min_period_s) {}
  // Copies the map's values when they changed and (unless `force`) min_period_s has passed. [the writer]
  void Publish(const TreatmentMap& map, bool force = false);
  // The newest map into *out (the first take copies it whole): true when it changed. [the reader]
  bool TakeIfNewer(std::optional<TreatmentMap>* out) const;

 private:
  double min_period_;
  std::chrono::steady_clock::time_point last_{};
  mutable std::mutex mutex_;
  std::optional<TreatmentMap> shadow_;
};

}  // namespace avt::treatment
