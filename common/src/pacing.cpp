#include "aar/pacing.h"

#include <algorithm>
#include <cmath>

namespace aar {

int64_t Pacer::due_step(double now_s) const {
  if (!on() || !started_ || now_s < t0_) return -1;
  // The estimate, then corrected against due_s() itself so that the two always agree
  // (due_s(k) <= now_s < due_s(k + 1)) whatever the rounding.
  auto k = static_cast<int64_t>(std::floor((now_s - t0_) * pace_ / dt_));
  while (k > 0 && due_s(k) > now_s) --k;
  while (due_s(k + 1) <= now_s) ++k;
  return k;
}

void Pacer::grantable(int64_t from_excl, int64_t to_incl, double now_s) {
  if (!on() || !started_) return;
  for (int64_t k = from_excl + 1; k <= to_incl; ++k) {
    const double late = now_s - due_s(k);
    if (late <= 0) break;  // due times grow with k: the rest are on time
    ++overruns_;
    if (first_late_step_ < 0) {
      first_late_step_ = k;
      first_late_s_ = late;
    }
    worst_late_s_ = std::max(worst_late_s_, late);
  }
}

}  // namespace aar
