// The viewer's scene (services/viewer/scene.h): what the page is sent, from samples
// alone, no DDS: every receiver of several, the error in the drogue frame as drogue minus
// probe, R_C per receiver, the last attempt, and a lost receiver (non-finite state,
// idl/PROTOCOL.md) as nulls rather than numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "scene.h"

namespace msg = aar::msg;

namespace {

msg::Vec3 v(double x, double y, double z) {
  msg::Vec3 r;
  r.x(x);
  r.y(y);
  r.z(z);
  return r;
}

template <class T>
void stamp(T& s, uint32_t k) {
  s.header().run_id(1);
  s.header().step(k);
  s.header().sim_time(k * 0.01);
}

}  // namespace

TEST(ViewerScene, EveryReceiverWithItsErrorInTheDrogueFrame) {
  aar::viewer::Scene scene;
  msg::DrogueState d;
  stamp(d, 7);
  d.drogue_id(1);
  d.position_d(v(0.1, 0.2, -0.3));
  d.position_ned(v(100, 0.2, -3000));
  d.origin_ned(v(99.9, 0, -2999.7));
  d.mount_ned(v(110, 0, -3001));
  d.hose_nodes_ned().push_back(v(105, 0.1, -3000.5));
  d.hose_nodes_ned().push_back(v(100, 0.2, -3000));
  scene.on(d);
  for (uint16_t id : {1, 2}) {
    msg::ReceiverState r;
    stamp(r, 7);
    r.receiver_id(id);
    r.drogue_id(1);
    r.position_ned(v(90, id, -3000));
    r.probe_d(v(-2.0, 0.25 * id, -0.1));
    scene.on(r);
    scene.set_rc(id, 0.2 + 0.1 * id);
  }
  msg::DockingEvent e;
  stamp(e, 6);
  e.receiver_id(2);
  e.attempt(1);
  e.radial_error(0.15);
  e.success(true);
  scene.on(e);
  msg::GuidanceCommand c;
  stamp(c, 7);
  c.receiver_id(2);
  c.attempt(2);
  c.phase(msg::PHASE_APPROACH);
  scene.on(c);

  const auto f = nlohmann::json::parse(scene.frame("live"));
  EXPECT_EQ(f["step"], 7);
  EXPECT_NEAR(f["t"].get<double>(), 0.07, 1e-12);
  EXPECT_TRUE(f["tanker"].is_null());
  ASSERT_EQ(f["drogues"].size(), 1u);
  EXPECT_EQ(f["drogues"][0]["hose"].size(), 2u);
  ASSERT_EQ(f["receivers"].size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const auto& r = f["receivers"][i];
    const double id = r["id"].get<double>();
    EXPECT_NEAR(r["err_d"][0].get<double>(), 0.1 - -2.0, 1e-12);
    EXPECT_NEAR(r["err_d"][1].get<double>(), 0.2 - 0.25 * id, 1e-12);
    EXPECT_NEAR(r["err_d"][2].get<double>(), -0.3 - -0.1, 1e-12);
    EXPECT_NEAR(r["rc"].get<double>(), 0.2 + 0.1 * id, 1e-12);
    EXPECT_FALSE(r["lost"].get<bool>());
  }
  EXPECT_TRUE(f["receivers"][0]["last"].is_null());
  EXPECT_TRUE(f["receivers"][0]["phase"].is_null());
  EXPECT_EQ(f["receivers"][1]["phase"], "approach");
  EXPECT_EQ(f["receivers"][1]["attempt"], 2);
  EXPECT_EQ(f["receivers"][1]["last"]["attempt"], 1);
  EXPECT_TRUE(f["receivers"][1]["last"]["success"].get<bool>());
  // Extra members (the playback state) go into the same object.
  const auto g = nlohmann::json::parse(scene.frame("recording", "\"playback\":{\"head\":1.5}"));
  EXPECT_EQ(g["source"], "recording");
  EXPECT_EQ(g["playback"]["head"], 1.5);
}

TEST(ViewerScene, ALostReceiverIsSentAsNullsAndFlagged) {
  aar::viewer::Scene scene;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  msg::DrogueState d;
  stamp(d, 3);
  d.drogue_id(1);
  scene.on(d);
  msg::ReceiverState r;
  stamp(r, 3);
  r.receiver_id(1);
  r.drogue_id(1);
  r.position_ned(v(nan, nan, nan));
  r.probe_d(v(nan, nan, nan));
  scene.on(r);
  const auto f = nlohmann::json::parse(scene.frame("live"));  // valid JSON: no NaN literal
  const auto& j = f["receivers"][0];
  EXPECT_TRUE(j["lost"].get<bool>());
  EXPECT_TRUE(j["p"][0].is_null());
  EXPECT_TRUE(j["err_d"].is_null());
  scene.clear();
  EXPECT_EQ(nlohmann::json::parse(scene.frame("live"))["receivers"].size(), 0u);
}
