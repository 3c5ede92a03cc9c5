#pragma once
// Store of learned ILC offsets (paper section 3.4: "the learning result r_dr,bow in a
// specific refueling condition can be extended to any other refueling conditions through
// Eqs. (20)-(22)"). A JSON file:
//   {"format": "aarsim-learned-offsets-1",
//    "entries": [{"receiver_id": 1, "drogue_id": 1, "strategy": 2, "speed_mps": 120,
//                 "density_kgpm3": 0.909, "altitude_m": 3000, "r_bow": [x, y, z],
//                 "r_off": [x, y, z], "learned_attempts": 4, "run": "name"}]}
// one entry per receiver id (the latest save replaces it). Read-modify-write happens under
// an exclusive flock() on "<file>.lock", so several guidance processes of one run can
// share the file.
#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace aar::guidance {

struct StoredOffsets {
  uint16_t receiver_id = 0;
  uint16_t drogue_id = 0;
  int strategy = 0;
  double speed_mps = 0.0;        // condition the offsets were learned at
  double density_kgpm3 = 0.0;
  double altitude_m = 0.0;
  Eigen::Vector3d r_bow = Eigen::Vector3d::Zero();  // [m] drogue frame
  Eigen::Vector3d r_off = Eigen::Vector3d::Zero();  // [m] drogue frame
  int learned_attempts = 0;
  std::string run;
};

/// The entry of `receiver_id`, else the last entry of the file, else nullopt (also when
/// the file does not exist). Throws std::runtime_error naming the file when it is not a
/// store.
std::optional<StoredOffsets> load_offsets(const std::filesystem::path& file, uint16_t receiver_id);

/// Insert or replace the entry of e.receiver_id. Throws std::runtime_error on I/O errors.
void save_offsets(const std::filesystem::path& file, const StoredOffsets& e);

}  // namespace aar::guidance
