#include "avt/treatment/exchange.h"

namespace avt::treatment {

void MapExchange::Publish(const TreatmentMap& map, bool force) {
  const auto now = std::chrono::steady_clock::now();
  if (!force && std::chrono::duration<double>(now - last_).count() < min_period_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (shadow_ && shadow_->version() == map.version()) return;
  last_ = now;
  if (shadow_ && shadow_->size() == map.size()) {
    shadow_->CopyValuesFrom(map);
  } else {
    shadow_.emplace(map);
  }
}

bool MapExchange::TakeIfNewer(std::optional<TreatmentMap>* out) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!shadow_) return false;
  if (*out && (*out)->size() == shadow_->size()) {
    if ((*out)->version() == shadow_->version()) return false;
    (*out)->CopyValuesFrom(*shadow_);
  } else {
    out->emplace(*shadow_);
  }
  return true;
}

}  // namespace avt::treatment
