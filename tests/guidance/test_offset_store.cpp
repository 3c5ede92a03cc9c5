// The store of learned offsets (services/guidance/offset_store.h): round trip, one entry
// per receiver, refusal of a file that is not a store, and the later-run use: offsets
// learned at one condition start a run at another scaled by Eqs. 20-22.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "initial_value.h"
#include "offset_store.h"

namespace fs = std::filesystem;
using aar::guidance::StoredOffsets;
using Eigen::Vector3d;

namespace {
fs::path temp_file(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("aar_store_" + tag + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d / "learned_offsets.json";
}
}  // namespace

TEST(OffsetStore, SavesAndLoadsOneEntryPerReceiver) {
  const fs::path f = temp_file("rt");
  EXPECT_FALSE(aar::guidance::load_offsets(f, 1).has_value());
  StoredOffsets a;
  a.receiver_id = 1;
  a.strategy = 1;
  a.speed_mps = 120;
  a.density_kgpm3 = 0.909;
  a.r_bow = Vector3d(-0.1, 0.32, -0.37);
  a.r_off = Vector3d(0, 0.01, -0.02);
  a.learned_attempts = 4;
  aar::guidance::save_offsets(f, a);
  StoredOffsets b = a;
  b.receiver_id = 2;
  b.r_bow = Vector3d(0, 0.1, 0.1);
  aar::guidance::save_offsets(f, b);
  a.r_bow.y() = 0.33;  // a later run replaces receiver 1's entry
  aar::guidance::save_offsets(f, a);
  const auto r1 = aar::guidance::load_offsets(f, 1);
  const auto r2 = aar::guidance::load_offsets(f, 2);
  const auto r3 = aar::guidance::load_offsets(f, 3);  // unknown: the last entry
  ASSERT_TRUE(r1 && r2 && r3);
  EXPECT_EQ(r1->r_bow, Vector3d(-0.1, 0.33, -0.37));
  EXPECT_EQ(r1->r_off, a.r_off);
  EXPECT_EQ(r1->learned_attempts, 4);
  EXPECT_EQ(r2->r_bow, b.r_bow);
  EXPECT_EQ(r3->receiver_id, 2);
  fs::remove_all(f.parent_path());
}

TEST(OffsetStore, RefusesAFileThatIsNotAStore) {
  const fs::path f = temp_file("bad");
  std::ofstream(f) << "{\"something\": 1}";
  EXPECT_THROW(aar::guidance::load_offsets(f, 1), std::runtime_error);
  std::ofstream(f) << "not json";
  EXPECT_THROW(aar::guidance::load_offsets(f, 1), std::runtime_error);
  fs::remove_all(f.parent_path());
}

TEST(OffsetStore, LaterRunAtAnotherSpeedStartsFromScaledOffsets) {
  // Learned at 120 m/s equal to the estimator's value for [50, 50, -70] N; a run at
  // 150 m/s (same altitude) starts from the estimator's value there: the lateral offset
  // scales by q (1.5625) over the pendulum's lateral gain l sin(theta0) / (mbar g), which
  // falls with theta0 (Eq. 19).
  const fs::path f = temp_file("later");
  aar::guidance::EstimatorParams ep;
  const aar::guidance::Condition a{120.0, 0.909}, b{150.0, 0.909};
  StoredOffsets s;
  s.receiver_id = 1;
  s.speed_mps = a.speed_mps;
  s.density_kgpm3 = a.density_kgpm3;
  s.r_bow = aar::guidance::initial_bow_offset(ep, a);
  aar::guidance::save_offsets(f, s);
  const auto back = aar::guidance::load_offsets(f, 1);
  ASSERT_TRUE(back);
  const Vector3d rb = aar::guidance::transfer_bow_offset(
      ep, back->r_bow, {back->speed_mps, back->density_kgpm3}, b);
  const Vector3d expect = aar::guidance::initial_bow_offset(ep, b);
  EXPECT_NEAR((rb - expect).norm(), 0.0, 1e-12);
  // independent: Eq. 19's y row, l_h sin(theta0) / (mbar g) F_y, with F_y = 50 q_b/q_a and
  // tan(theta0_b) = tan(20.5 deg) q_a / q_b (Eq. 18: the drag scales with q).
  const double th = std::atan(std::tan(20.5 * M_PI / 180.0) / 1.5625);
  const double mbar = 39.5 + 0.5 * 4.1 * 15.0;
  EXPECT_NEAR(rb.y(), 15.0 * std::sin(th) / (mbar * 9.80665) * 50.0 * 1.5625, 0.005);
  fs::remove_all(f.parent_path());
}
