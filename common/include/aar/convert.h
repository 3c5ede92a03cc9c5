#pragma once
// Translation helpers shared by the service nodes: IDL Vec3 <-> Eigen, scenario vectors.
#include <Eigen/Core>
#include <string>

#include "aar.h"
#include "aar/scenario.h"

namespace aar {

inline msg::Vec3 to_msg(const Eigen::Vector3d& v) {
  msg::Vec3 m;
  m.x(v.x());
  m.y(v.y());
  m.z(v.z());
  return m;
}

inline Eigen::Vector3d from_msg(const msg::Vec3& m) { return {m.x(), m.y(), m.z()}; }

/// A Vec3 scenario key as an Eigen vector.
inline Eigen::Vector3d scenario_vec3(const Scenario& sc, const std::string& key) {
  const auto a = sc.vec3(key);
  return {a[0], a[1], a[2]};
}

}  // namespace aar
