// The FMI 2.0 importer on its own (services/fmu/model, DDS-free), with the example FMU
// (deploy/examples/fmu) and its variants built by tests/fmu/CMakeLists.txt.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "archive.h"
#include "binding.h"
#include "instance.h"
#include "model_description.h"
#include "vision_sensor.h"

using namespace aar::fmu;

namespace {

std::string fmu(const std::string& name) { return std::string(AAR_FMU_DIR) + "/" + name + ".fmu"; }

ModelDescription md_of(const std::string& name) {
  Archive a(fmu(name));
  return parse_model_description(a.read("modelDescription.xml"), name);
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

std::string thrown(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

}  // namespace

TEST(FmuModelDescription, ReadsTheExampleFmu) {
  const ModelDescription md = md_of("aar_sensor_law");
  EXPECT_EQ(md.fmi_version, "2.0");
  EXPECT_TRUE(md.co_simulation);
  EXPECT_FALSE(md.model_exchange);
  EXPECT_EQ(md.model_identifier, "aar_sensor_law");
  EXPECT_FALSE(md.can_be_instantiated_only_once_per_process);
  EXPECT_EQ(md.variables.size(), 6u + 15u + 10u);
  const Variable* v = md.find("probe_x");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->causality, Causality::Input);
  EXPECT_EQ(v->type, VarType::Real);
  EXPECT_EQ(v->unit, "m");
  EXPECT_EQ(v->value_reference, 0u);
  ASSERT_NE(md.find("valid"), nullptr);
  EXPECT_EQ(md.find("valid")->type, VarType::Boolean);
  EXPECT_EQ(md.find("fail_status")->type, VarType::Integer);
  EXPECT_EQ(md.find("rate_hz")->causality, Causality::Parameter);
  EXPECT_EQ(*md.find("rate_hz")->start, "30");
  EXPECT_EQ(md_of("aar_sensor_law_once").can_be_instantiated_only_once_per_process, true);
}

TEST(FmuModelDescription, DeclaredTypeUnitsAndRefusals) {
  const std::string xml =
      "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">"
      "<CoSimulation modelIdentifier=\"m\"/>"
      "<TypeDefinitions><SimpleType name=\"Speed\"><Real unit=\"m/s\"/></SimpleType></TypeDefinitions>"
      "<ModelVariables><ScalarVariable name=\"v\" valueReference=\"4\" causality=\"input\"><Real declaredType=\"Speed\" "
      "start=\"0\"/></ScalarVariable></ModelVariables></fmiModelDescription>";
  const auto md = parse_model_description(xml, "t");
  EXPECT_EQ(md.find("v")->unit, "m/s");
  EXPECT_NE(thrown([] { md_of("aar_sensor_law_fmi3"); }).find("FMI 3.0 FMU; aar-fmu imports FMI 2.0"),
            std::string::npos);
  EXPECT_NE(thrown([] { parse_model_description("<a/>", "x.fmu"); }).find("no <fmiModelDescription>"), std::string::npos);
  EXPECT_NE(thrown([] { parse_model_description("<fmiModelDescription", "x.fmu"); }).find("not well-formed"),
            std::string::npos);
}

TEST(FmuArchive, EntriesAndRefusals) {
  Archive a(fmu("aar_sensor_law"));
  const auto e = a.entries();
  EXPECT_NE(std::find(e.begin(), e.end(), "binaries/linux64/aar_sensor_law.so"), e.end());
  EXPECT_TRUE(a.has("resources/README.txt"));
  EXPECT_NE(thrown([] { Archive x("/nonexistent/x.fmu"); }).find("no such file"), std::string::npos);
  const std::string notzip = testing::TempDir() + "/notzip.fmu";
  std::ofstream(notzip) << "plain text";
  EXPECT_NE(thrown([&] { Archive x(notzip); }).find("not a zip archive"), std::string::npos);
}

TEST(FmuChecks, FmuItself) {
  auto check = [](const std::string& n) {
    Archive a(fmu(n));
    check_fmu(parse_model_description(a.read("modelDescription.xml"), n), n + ".fmu", "receivers[0].sensor.fmu",
              a.entries());
  };
  EXPECT_EQ(thrown([&] { check("aar_sensor_law"); }), "(nothing thrown)");
  EXPECT_EQ(thrown([&] { check("aar_sensor_law_me"); }),
            "key 'receivers[0].sensor.fmu': FMU 'aar_sensor_law_me.fmu' is not a co-simulation FMU (its "
            "modelDescription.xml has only <ModelExchange>): export it for co-simulation (FMI 2.0 CS), with its own "
            "solver");
  EXPECT_NE(thrown([&] { check("aar_sensor_law_nobin"); })
                .find("has no binary for this platform (binaries/linux64/aar_sensor_law.so; its binaries: none)"),
            std::string::npos);
}

TEST(FmuChecks, Bindings) {
  const ModelDescription md = md_of("aar_sensor_law");
  Binding b{"k.inputs.probe_x", "probe_x", Direction::Input, VarType::Real, "m", "ReceiverState[1].probe_d.x", ""};
  EXPECT_EQ(check_binding(md, "f.fmu", b).value_reference, 0u);
  Binding missing = b;
  missing.variable = "probe_w";
  EXPECT_EQ(thrown([&] { check_binding(md, "f.fmu", missing); }),
            "key 'k.inputs.probe_x': FMU 'f.fmu': has no variable 'probe_w' (its inputs: probe_x, probe_y, probe_z, "
            "drogue_x, drogue_y, drogue_z)");
  Binding causality = b;
  causality.variable = "relative_x";
  EXPECT_NE(thrown([&] { check_binding(md, "f.fmu", causality); })
                .find("variable 'relative_x' has causality output, but is mapped as an input"),
            std::string::npos);
  Binding out{"k.outputs.valid", "valid", Direction::Output, VarType::Real, "m", "RelativeMeasurement[1].relative_d.x",
              ""};
  EXPECT_NE(thrown([&] { check_binding(md, "f.fmu", out); })
                .find("variable 'valid' is of type Boolean, but RelativeMeasurement[1].relative_d.x is Real"),
            std::string::npos);
  Binding unit{"k.outputs.measured_time", "measured_time", Direction::Output, VarType::Real, "m",
               "RelativeMeasurement[1].relative_d.x", ""};
  EXPECT_NE(thrown([&] { check_binding(md, "f.fmu", unit); })
                .find("variable 'measured_time' has unit 's', but RelativeMeasurement[1].relative_d.x is in 'm'"),
            std::string::npos);
  Binding par{"k.parameters.rate_hz", "rate_hz", Direction::Parameter, VarType::Real, "", "", "fast"};
  EXPECT_NE(thrown([&] { check_binding(md, "f.fmu", par); }).find("'fast' is not a finite number"), std::string::npos);
  par.value = "25";
  EXPECT_EQ(thrown([&] { check_binding(md, "f.fmu", par); }), "(nothing thrown)");
  Binding ipar{"k.parameters.fail_status", "fail_status", Direction::Parameter, VarType::Real, "", "", "2.5"};
  EXPECT_NE(thrown([&] { check_binding(md, "f.fmu", ipar); }).find("not a 32-bit integer"), std::string::npos);
  Binding notpar{"k.parameters.probe_x", "probe_x", Direction::Parameter, VarType::Real, "", "", "1"};
  EXPECT_NE(thrown([&] { check_binding(md, "f.fmu", notpar); }).find("only a parameter (fixed or tunable)"),
            std::string::npos);
}

TEST(FmuInstance, FileUriPercentEncodes) {
  EXPECT_EQ(file_uri("/tmp/a b/r%s"), "file:///tmp/a%20b/r%25s");
  EXPECT_EQ(file_uri("/x/y_z-1.~"), "file:///x/y_z-1.~");
}

namespace {

struct Out {
  fmi2Boolean valid, fresh;
  double measured_time, rel[3], sigma[3], probe[3], drogue[3];
};

// vr: outputs 10 .. 24 (modelDescription.xml)
Out read_outputs(Instance& in) {
  std::vector<fmi2ValueReference> rv;
  for (unsigned v = 12; v <= 24; ++v) rv.push_back(v);
  std::vector<fmi2Real> r;
  std::vector<fmi2Boolean> b;
  in.get_real(rv, r);
  in.get_boolean({10, 11}, b);
  Out o{};
  o.valid = b[0];
  o.fresh = b[1];
  o.measured_time = r[0];
  for (int i = 0; i < 3; ++i) {
    o.rel[i] = r[1 + i];
    o.sigma[i] = r[4 + i];
    o.probe[i] = r[7 + i];
    o.drogue[i] = r[10 + i];
  }
  return o;
}

}  // namespace

// The example FMU's law against the native sensor model with its noise off: a probe that
// starts out of range (60 m), closes to inside the minimum range, with lateral excursions
// past the field of view, and a drogue that moves. Every output, every step, same bits.
// (No input is exactly -0.0: the native sensor adds sigma * noise = 0 * n, whose sign
// follows its random draw, so it turns a -0.0 into +0.0 or keeps it; the FMU gives +0.0.
// Equal numbers either way; README.md "Bring your own model as an FMU".)
TEST(FmuInstance, ExampleFmuIsTheNativeSensorWithoutNoiseBitForBit) {
  Archive a(fmu("aar_sensor_law"));
  const ModelDescription md = parse_model_description(a.read("modelDescription.xml"), "aar_sensor_law");
  std::vector<std::string> log;
  Instance in(a, md, "aar_sensor_law.fmu", "sensor-1",
              [&](fmi2Status, const std::string& cat, const std::string& m) { log.push_back(cat + ": " + m); });
  EXPECT_EQ(in.resource_uri().rfind("file:///", 0), 0u);
  ASSERT_FALSE(log.empty());
  EXPECT_NE(log[0].find("resources folder /"), std::string::npos) << log[0];
  aar::sensor::SensorParams p;
  p.pixel_sigma = 0.0;
  p.nav_sigma_m = 0.0;
  p.dropout_probability = 0.0;
  p.latency_s = 0.07;
  p.rate_hz = 25.0;
  in.set_real({30, 31}, {25.0, 0.07});
  aar::sensor::VisionSensor native(p);
  const double dt = 0.01;
  const uint32_t steps = 3000;
  in.setup_experiment(0.0, steps * dt);
  in.enter_initialization();
  in.exit_initialization();
  Out o0 = read_outputs(in);
  EXPECT_FALSE(o0.valid);
  int valid = 0, fresh = 0, invalid_after_valid = 0;
  for (uint32_t k = 0; k < steps; ++k) {
    const double t = k * dt;
    const Eigen::Vector3d drogue(0.3 * std::sin(0.7 * t), 0.2 * std::cos(0.5 * t), 0.1 * std::sin(1.3 * t));
    // Lateral sweep of up to +-80 m at long range: out of the 90 deg field of view at times.
    const Eigen::Vector3d probe(-60.0 + 0.021 * k, 80.0 * std::sin(0.2 * t) * std::max(0.01, 1.0 - k / 2000.0),
                                0.5 * std::cos(0.3 * t));
    const auto m = native.update(t, probe, drogue, t + dt);
    in.set_real({0, 1, 2, 3, 4, 5}, {probe.x(), probe.y(), probe.z(), drogue.x(), drogue.y(), drogue.z()});
    in.do_step(t, dt);
    const Out o = read_outputs(in);
    ASSERT_EQ(o.valid != 0, m.valid) << "k " << k;
    ASSERT_EQ(o.fresh != 0, m.fresh) << "k " << k;
    ASSERT_TRUE(same_bits(o.measured_time, m.measured_time)) << "k " << k;
    for (int i = 0; i < 3; ++i) {
      ASSERT_TRUE(same_bits(o.rel[i], m.relative_d[i])) << "k " << k << " axis " << i;
      ASSERT_TRUE(same_bits(o.sigma[i], m.sigma_d[i])) << "k " << k << " axis " << i;
      ASSERT_TRUE(same_bits(o.probe[i], m.probe_d[i])) << "k " << k << " axis " << i;
      ASSERT_TRUE(same_bits(o.drogue[i], m.drogue_d[i])) << "k " << k << " axis " << i;
    }
    valid += m.valid;
    fresh += m.fresh;
    if (k > 0 && !m.valid && valid > 0) ++invalid_after_valid;
  }
  // The trajectory exercises every branch: out of range, in view, out of the field of
  // view, inside the minimum range.
  EXPECT_GT(valid, 500);
  EXPECT_GT(fresh, 200);
  EXPECT_GT(invalid_after_valid, 50);
  in.terminate();
}

TEST(FmuInstance, LostReceiverGivesNoMeasurement) {
  Archive a(fmu("aar_sensor_law"));
  const ModelDescription md = parse_model_description(a.read("modelDescription.xml"), "x");
  Instance in(a, md, "x.fmu", "s", nullptr);
  in.setup_experiment(0, 1);
  in.enter_initialization();
  in.exit_initialization();
  const double nan = std::nan("");
  in.set_real({0, 1, 2, 3, 4, 5}, {nan, nan, nan, 1, 0, 0});
  in.do_step(0.5, 0.01);
  const Out o = read_outputs(in);
  EXPECT_FALSE(o.valid);
  EXPECT_FALSE(o.fresh);
  EXPECT_EQ(o.measured_time, 0.5);
  EXPECT_EQ(o.rel[0], 0.0);
}

TEST(FmuInstance, StepErrorsCarryTheStatus) {
  Archive a(fmu("aar_sensor_law"));
  const ModelDescription md = parse_model_description(a.read("modelDescription.xml"), "x");
  for (int status : {2, 3, 4}) {
    std::vector<std::string> log;
    Instance in(a, md, "x.fmu", "s", [&](fmi2Status st, const std::string&, const std::string& m) {
      if (st >= fmi2Discard) log.push_back(m);
    });
    in.set_real({37}, {0.05});
    in.set_integer({39}, {status});
    in.setup_experiment(0, 1);
    in.enter_initialization();
    in.exit_initialization();
    in.set_real({0, 1, 2, 3, 4, 5}, {-5, 0, 0, 0, 0, 0});
    in.do_step(0.0, 0.01);
    in.do_step(0.01, 0.01);
    in.do_step(0.02, 0.01);
    in.do_step(0.03, 0.01);
    try {
      in.do_step(0.04, 0.01);
      in.do_step(0.05, 0.01);
      FAIL() << "no error";
    } catch (const StatusError& e) {
      EXPECT_EQ(e.status, static_cast<fmi2Status>(status));
      EXPECT_EQ(std::string(e.what()), "FMU 'x.fmu': fmi2DoStep from t = 0.050000 s (step 0.010000 s) returned " +
                                           std::string(status_name(static_cast<fmi2Status>(status))));
    }
    ASSERT_EQ(log.size(), 1u);
    EXPECT_NE(log[0].find("fail_at_t reached"), std::string::npos);
  }
}

TEST(FmuInstance, OncePerProcessIsHonoured) {
  Archive a(fmu("aar_sensor_law_once"));
  const ModelDescription md = parse_model_description(a.read("modelDescription.xml"), "once");
  {
    Instance first(a, md, "once.fmu", "sensor-1", nullptr);
    EXPECT_NE(thrown([&] { Instance second(a, md, "once.fmu", "sensor-2", nullptr); })
                  .find("declares canBeInstantiatedOnlyOncePerProcess and is already instantiated in this process"),
              std::string::npos);
  }
  // Freed: it may be instantiated again.
  EXPECT_EQ(thrown([&] { Instance again(a, md, "once.fmu", "sensor-1", nullptr); }), "(nothing thrown)");
  // Without the flag, two at once.
  Archive b(fmu("aar_sensor_law"));
  const ModelDescription mb = parse_model_description(b.read("modelDescription.xml"), "x");
  Instance x(b, mb, "x.fmu", "s1", nullptr), y(b, mb, "x.fmu", "s2", nullptr);
  EXPECT_NE(x.folder(), y.folder());
}
