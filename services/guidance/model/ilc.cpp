#include "ilc.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace aar::guidance {

void validate(const IlcParams& p, const std::string& where) {
  if (p.strategy < 1 || p.strategy > 3) {
    std::ostringstream os;
    os << where << ".strategy = " << p.strategy << ": must be 1 (Eq. 7), 2 (Eq. 13) or 3 (Eq. 16)";
    throw std::invalid_argument(os.str());
  }
  for (int i = 0; i < 3; ++i) {
    const double k = p.kp[i];
    if (!(k > 0.0 && k <= 1.0)) {
      std::ostringstream os;
      os << where << ".kp[" << i << "] = " << k
         << ": the learning gains must satisfy 0 < k_p <= 1 (paper Eqs. 9 and 15) for the "
            "attempts to converge; choose a value in (0, 1], e.g. 0.5";
      throw std::invalid_argument(os.str());
    }
  }
  if (p.strategy == 3 && !(p.xa_m > 0.0 && std::isfinite(p.xa_m))) {
    std::ostringstream os;
    os << where << ".xa_m = " << p.xa_m
       << ": Strategy 3 needs a switch distance x_a > 0 (Eq. 16; the paper recommends about 1 m)";
    throw std::invalid_argument(os.str());
  }
}

IlcLaw::IlcLaw(const IlcParams& p, const Eigen::Vector3d& r_bow0, const Eigen::Vector3d& r_off0,
               const std::string& where)
    : p_(p), r_bow_(r_bow0), r_off_(r_off0) {
  validate(p, where);
  if (!r_bow0.allFinite() || !r_off0.allFinite())
    throw std::invalid_argument(where + ": initial learning terms are not finite");
}

IlcLaw::Aim IlcLaw::aim(double dx, const Eigen::Vector3d& p_eq, const Eigen::Vector3d& p_dr) const {
  switch (p_.strategy) {
    case 1:
      return {p_eq + r_bow_, false};
    case 2:
      return {p_dr + r_off_, true};
    default:
      if (dx > p_.xa_m) return {p_eq + r_bow_, false};
      return {p_dr + r_off_, true};
  }
}

void IlcLaw::learn(const Eigen::Vector3d& dp_T) {
  if (!dp_T.allFinite())
    throw std::invalid_argument("ILC learning: terminal error is not finite; refused");
  const Eigen::Vector3d step = p_.kp.cwiseProduct(dp_T);
  if (p_.strategy == 1 || p_.strategy == 3) r_bow_ += step;  // Eq. 8
  if (p_.strategy == 2 || p_.strategy == 3) r_off_ += step;  // Eq. 14
  ++updates_;
}

}  // namespace aar::guidance
