// atmosphere.turbulence.bodies, the attribution switch (services/atmosphere/README.md):
// flown in-process (aar-federation, no DDS) with the F-16 at standby and the bow wave off,
// so that the drogue and the receiver do not act on each other. With `drogues` the
// drogue flies exactly as with `all` and the receiver exactly as in still air (level
// none); with `receivers` the reverse. Compared bit for bit on truth-1.csv.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "federation_util.h"

using aar::test::bin;
using aar::test::read_file;
using aar::test::TempDir;

namespace {

// truth-1.csv split into the probe columns (1-3) and the drogue columns (4-6), per row.
struct Columns {
  std::vector<std::string> probe, drogue;
};

Columns fly(TempDir& dir, const std::string& tag, const std::string& turbulence) {
  const auto scen = dir.write(tag + ".yaml", "name: bodies-" + tag +
                                                 "\nseed: 9\nrun: {dt_s: 0.01, duration_s: 6}\n"
                                                 "atmosphere: {turbulence: " +
                                                 turbulence +
                                                 "}\ntanker: {bow_wave: false}\n"
                                                 "receivers:\n  - {id: 1, drogue: 1, model: f16, guidance: {strategy: "
                                                 "2, attempts: 1, start_s: 100}}\n");
  const std::string run = dir.str() + "/" + tag;
  auto p = aar::test::spawn({bin("aar-federation"), "--scenario", scen, "--run-dir", run}, dir.str() + "/" + tag + ".out");
  EXPECT_EQ(p.wait(120), 0) << p.output();
  Columns c;
  std::istringstream in(read_file(run + "/truth-1.csv"));
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (f.size() < 7) continue;
    c.probe.push_back(f[1] + "," + f[2] + "," + f[3]);
    c.drogue.push_back(f[4] + "," + f[5] + "," + f[6]);
  }
  return c;
}

}  // namespace

TEST(TurbulenceBodies, EachSideFliesAsInTheFullFieldOrInStillAir) {
  TempDir dir("turb-bodies");
  const Columns all = fly(dir, "all", "{level: light}");
  const Columns none = fly(dir, "none", "{level: none}");
  const Columns drogues = fly(dir, "drogues", "{level: light, bodies: drogues}");
  const Columns receivers = fly(dir, "receivers", "{level: light, bodies: receivers}");
  ASSERT_GT(all.probe.size(), 500u);
  // The control: turbulence moves both bodies.
  EXPECT_NE(all.drogue, none.drogue);
  EXPECT_NE(all.probe, none.probe);
  EXPECT_EQ(drogues.drogue, all.drogue);
  EXPECT_EQ(drogues.probe, none.probe);
  EXPECT_EQ(receivers.drogue, none.drogue);
  EXPECT_EQ(receivers.probe, all.probe);
}
