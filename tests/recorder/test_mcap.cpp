// The MCAP writer against an independent reader (Foxglove's @mcap/core and
// @foxglove/omgidl-serialization under Node.js, decoding from the embedded schema).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "federation_util.h"
#include "js_util.h"
#include "mcap.h"
#include "mcap_tool_util.h"
#include "record_types.h"

namespace {

using aar::recorder::mcap::Writer;
using aar::recorder::CdrCodec;

// TestSignal of participant p stamped k, at t = k * 0.01 s, of run 7.
aar::msg::TestSignal test_signal(uint32_t k, uint16_t p, int64_t value, double real_value) {
  aar::msg::TestSignal s;
  s.header().run_id(7);
  s.header().step(k);
  s.header().sim_time(k * 0.01);
  s.participant(p);
  s.value(value);
  s.real_value(real_value);
  return s;
}

struct Written {
  uint64_t messages = 0;
  std::vector<std::pair<uint64_t, uint64_t>> closed;  // (file bytes, messages) after each chunk
};

// 500 steps of two TestSignal keys and one GuidanceCommand, small chunks.
Written write_sample_file(const std::string& path, uint64_t chunk_bytes = 4096) {
  aar::recorder::mcap::WriterOptions o;
  o.chunk_bytes = chunk_bytes;
  Writer w(path, o);
  w.add_metadata("aarsim", {{"scenario", "unit"}, {"dt_s", "0.01"}});
  w.add_attachment("scenario.yaml", "application/yaml", "name: unit\n", 0);
  const uint16_t s1 = w.add_schema("aar::msg::TestSignal", "omgidl", aar::recorder::idl_text());
  const uint16_t s2 = w.add_schema("aar::msg::GuidanceCommand", "omgidl", aar::recorder::idl_text());
  const uint16_t c1 = w.add_channel(s1, "aar/TestSignal", "cdr");
  const uint16_t c2 = w.add_channel(s2, "aar/GuidanceCommand", "cdr");
  CdrCodec<aar::msg::TestSignal> ts;
  CdrCodec<aar::msg::GuidanceCommand> gc;
  Written out;
  uint32_t chunks = 0;
  auto note = [&] {
    ++out.messages;
    if (w.stats().chunks != chunks) {
      chunks = w.stats().chunks;
      // The message just written opened the next chunk when the previous one closed
      // before it, but here a chunk closes after the message that fills it.
      out.closed.emplace_back(w.stats().file_bytes, out.messages);
    }
  };
  for (uint32_t k = 0; k < 500; ++k) {
    const double t = k * 0.01;
    const uint64_t ns = aar::recorder::sim_time_ns(t);
    for (uint16_t p = 1; p <= 2; ++p) {
      const auto& pl = ts.encode(test_signal(k, p, 1000LL * k + p, 0.5 * k + p));
      w.write_message(c1, ns, ns, pl.data, pl.length);
      note();
    }
    aar::msg::GuidanceCommand g;
    g.header().run_id(7);
    g.header().step(k);
    g.header().sim_time(t);
    g.receiver_id(1);
    g.probe_reference_d().x(0.1 * k);
    g.probe_reference_d().y(-1.0 * k);
    g.probe_reference_d().z(3.5);
    g.phase(static_cast<aar::msg::GuidancePhase>(k % 6));
    g.attempt(k / 10);
    const auto& pl = gc.encode(g);
    w.write_message(c2, ns, ns, pl.data, pl.length);
    note();
  }
  w.close();
  return out;
}

TEST(Crc32, CheckValueOfTheIeeePolynomial) {
  // The standard check value of CRC-32/ISO-HDLC (zlib's crc32): "123456789" -> 0xCBF43926.
  EXPECT_EQ(aar::recorder::mcap::crc32("123456789", 9), 0xCBF43926u);
  EXPECT_EQ(aar::recorder::mcap::crc32("", 0), 0u);
}

TEST(McapWriter, IndependentIndexedReaderDecodesEveryMessageFromTheEmbeddedSchema) {
  aar::test::TempDir dir("mcap-indexed");
  const std::string f = (dir.path() / "a.mcap").string();
  const Written w = write_sample_file(f);
  ASSERT_GE(w.closed.size(), 5u) << "expected several chunks of 4 KiB";
  const auto r = aar::test::run_js_reader("indexed", f);
  EXPECT_EQ(r["messages"], 1500);
  EXPECT_EQ(r["decode_failures"], 0);
  EXPECT_EQ(r["log_time_mismatches"], 0);
  EXPECT_EQ(r["out_of_order"], 0);
  EXPECT_EQ(r["data_section_crc_ok"], true);
  // Chunks closed by size, plus the last one close() wrote.
  EXPECT_EQ(r["chunk_count"], w.closed.size() + (w.closed.back().second < w.messages ? 1u : 0u));
  EXPECT_EQ(r["statistics"]["message_count"], 1500);
  EXPECT_EQ(r["statistics"]["channel_message_counts"]["aar/TestSignal"], 1000);
  EXPECT_EQ(r["statistics"]["channel_message_counts"]["aar/GuidanceCommand"], 500);
  EXPECT_EQ(r["statistics"]["start_ns"], "0");
  EXPECT_EQ(r["statistics"]["end_ns"], "4990000000");
  const auto& ch = r["channels"]["aar/TestSignal"];
  EXPECT_EQ(ch["schema_name"], "aar::msg::TestSignal");
  EXPECT_EQ(ch["schema_encoding"], "omgidl");
  EXPECT_EQ(ch["message_encoding"], "cdr");
  EXPECT_EQ(r["channels"]["aar/GuidanceCommand"]["schema_name"], "aar::msg::GuidanceCommand");
  EXPECT_EQ(r["attachments"][0], "scenario.yaml");
  EXPECT_EQ(r["attachment_sizes"]["scenario.yaml"], 11);
  EXPECT_EQ(r["metadata"][0], "aarsim");
  // Decoded values equal the written ones exactly (doubles survive JSON round trip).
  const auto& sig = r["fields"]["aar/TestSignal"];
  ASSERT_EQ(sig.size(), 1000u);
  for (const auto& row : sig) {
    const int64_t k = row[0], p = row[1];
    EXPECT_EQ(row[2].get<int64_t>(), 1000 * k + p);
    EXPECT_EQ(row[3].get<double>(), 0.5 * k + p);
  }
  const auto& gcmd = r["fields"]["aar/GuidanceCommand"];
  ASSERT_EQ(gcmd.size(), 500u);
  for (const auto& row : gcmd) {
    const int64_t k = row[0];
    EXPECT_EQ(row[2].get<double>(), 0.1 * k);
    EXPECT_EQ(row[3].get<double>(), -1.0 * k);
    EXPECT_EQ(row[4].get<double>(), 3.5);
    EXPECT_EQ(row[5].get<int64_t>(), k % 6);
    EXPECT_EQ(row[6].get<int64_t>(), k / 10);
  }
  // Seek by time: the reader's range [t0, t1] holds exactly the steps inside it.
  const uint64_t t0 = std::stoull(r["range"]["start_ns"].get<std::string>());
  const uint64_t t1 = std::stoull(r["range"]["end_ns"].get<std::string>());
  uint64_t steps = 0;
  for (uint32_t k = 0; k < 500; ++k) {
    const uint64_t ns = aar::recorder::sim_time_ns(k * 0.01);
    steps += ns >= t0 && ns <= t1;
  }
  EXPECT_GT(steps, 100u);
  EXPECT_EQ(r["range"]["counts"]["aar/TestSignal"], 2 * steps);
  EXPECT_EQ(r["range"]["counts"]["aar/GuidanceCommand"], steps);
}

TEST(McapWriter, OwnScanningReaderRoundTrip) {
  aar::test::TempDir dir("mcap-own");
  const std::string f = (dir.path() / "a.mcap").string();
  write_sample_file(f);
  const auto s = aar::recorder::mcap::scan_file(f);
  EXPECT_TRUE(s.complete) << s.stopped;
  EXPECT_EQ(s.messages.size(), 1500u);
  ASSERT_EQ(s.attachments.size(), 1u);
  EXPECT_EQ(s.attachments[0].data, "name: unit\n");
  EXPECT_EQ(s.metadata.at("aarsim").at("dt_s"), "0.01");
  CdrCodec<aar::msg::GuidanceCommand> gc;
  aar::msg::GuidanceCommand g;
  size_t n = 0;
  for (const auto& m : s.messages) {
    if (s.channels.at(m.channel_id).topic != "aar/GuidanceCommand") continue;
    ASSERT_TRUE(gc.decode(m.data.data(), m.data.size(), g));
    EXPECT_EQ(g.probe_reference_d().x(), 0.1 * g.header().step());
    ++n;
  }
  EXPECT_EQ(n, 500u);
}

TEST(McapWriter, TruncatedFileKeepsEveryClosedChunkForAStreamingReader) {
  aar::test::TempDir dir("mcap-cut");
  const std::string f = (dir.path() / "a.mcap").string();
  const Written w = write_sample_file(f);
  ASSERT_GE(w.closed.size(), 5u);
  std::ifstream in(f, std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  struct Cut {
    uint64_t bytes;
    uint64_t expect_messages;
  };
  std::vector<Cut> cuts = {
      {w.closed[0].first - 1, w.closed[0].second},         // chunk 1 whole, its indexes cut
      {w.closed[1].first, w.closed[1].second},             // exactly after chunk 2 and its indexes
      {w.closed[2].first + 37, w.closed[2].second},        // a few bytes into chunk 4
      {w.closed[3].first + 2000, w.closed[3].second},      // the middle of chunk 5
      {all.size() - 3, w.messages},                        // only the trailing magic damaged
  };
  for (const auto& c : cuts) {
    const std::string cf = (dir.path() / ("cut-" + std::to_string(c.bytes) + ".mcap")).string();
    std::ofstream(cf, std::ios::binary) << all.substr(0, c.bytes);
    const auto r = aar::test::run_js_reader("stream", cf);
    EXPECT_EQ(r["messages"].get<uint64_t>(), c.expect_messages) << "cut at " << c.bytes;
    EXPECT_EQ(r["decode_failures"], 0);
    EXPECT_TRUE(r["error"].is_null()) << r["error"];
    const auto s = aar::recorder::mcap::scan_file(cf);
    EXPECT_EQ(s.messages.size(), c.expect_messages) << "own reader, cut at " << c.bytes;
    EXPECT_FALSE(s.complete);
  }
}

TEST(McapWriter, RefusesAnUnwritablePathWithTheReason) {
  try {
    Writer w("/nonexistent-dir/x.mcap");
    FAIL() << "expected McapError";
  } catch (const aar::recorder::mcap::McapError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.mcap"), std::string::npos) << e.what();
  }
}

}  // namespace

// ---- aar-mcap (the product's reader as a tool) ------------------------------------------

namespace {

// 100 steps of TestSignal (two keys) and GuidanceCommand, and a DockingEvent every 25
// steps whose note needs CSV quoting and one of whose doubles is NaN.
void write_tool_file(const std::string& path) {
  Writer w(path, {});
  w.add_metadata("aarsim", {{"scenario", "unit"}, {"dt_s", "0.01"}});
  w.add_attachment("scenario.yaml", "application/yaml", "name: unit\n", 0);
  const uint16_t c1 = w.add_channel(w.add_schema("aar::msg::TestSignal", "omgidl", aar::recorder::idl_text()),
                                    "aar/TestSignal", "cdr");
  const uint16_t c2 = w.add_channel(w.add_schema("aar::msg::GuidanceCommand", "omgidl", aar::recorder::idl_text()),
                                    "aar/GuidanceCommand", "cdr");
  const uint16_t c3 = w.add_channel(w.add_schema("aar::msg::DockingEvent", "omgidl", aar::recorder::idl_text()),
                                    "aar/DockingEvent", "cdr");
  CdrCodec<aar::msg::TestSignal> ts;
  CdrCodec<aar::msg::GuidanceCommand> gc;
  CdrCodec<aar::msg::DockingEvent> de;
  for (uint32_t k = 0; k < 100; ++k) {
    const double t = k * 0.01;
    const uint64_t ns = aar::recorder::sim_time_ns(t);
    for (uint16_t p = 1; p <= 2; ++p) {
      const auto& pl = ts.encode(test_signal(k, p, -1000LL * k - p, 0.1 * k + p));
      w.write_message(c1, ns, ns, pl.data, pl.length);
    }
    aar::msg::GuidanceCommand g;
    g.header().step(k);
    g.header().sim_time(t);
    g.receiver_id(1);
    g.probe_reference_d().x(1.0 / (k + 1));
    g.probe_velocity_reference_d().z(-2.5e-7 * k);
    g.phase(static_cast<aar::msg::GuidancePhase>(k % 6));
    g.attempt(k / 10);
    const auto& pl = gc.encode(g);
    w.write_message(c2, ns, ns, pl.data, pl.length);
    if (k % 25 == 24) {
      aar::msg::DockingEvent e;
      e.header().step(k);
      e.header().sim_time(t);
      e.receiver_id(1);
      e.attempt(k / 25 + 1);
      e.strategy(2);
      e.terminal_time(k == 49 ? std::nan("") : t);
      e.radial_error(0.01 * k);
      e.success(k == 74);
      e.note(k == 99 ? "aborted, \"too far\"" : "");
      const auto& pe = de.encode(e);
      w.write_message(c3, ns, ns, pe.data, pe.length);
    }
  }
  w.close();
}

std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') cell += '"', ++i;
    else if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) out.push_back(cell), cell.clear();
    else cell += c;
  }
  out.push_back(cell);
  return out;
}

std::vector<std::vector<std::string>> read_csv_file(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(f, line);) rows.push_back(csv_cells(line));
  return rows;
}

}  // namespace

TEST(McapTool, ExportJsonEqualsTheIndependentDecoderOnEveryField) {
  aar::test::TempDir dir("mcap-tool-json");
  const std::string f = (dir.path() / "a.mcap").string();
  write_tool_file(f);
  const auto n = aar::test::expect_export_equals_independent_decode(f);
  EXPECT_EQ(n.at("aar/TestSignal"), 200);
  EXPECT_EQ(n.at("aar/GuidanceCommand"), 100);
  EXPECT_EQ(n.at("aar/DockingEvent"), 4);
}

TEST(McapTool, ExportCsvWritesEveryFieldOfEverySampleExactly) {
  aar::test::TempDir dir("mcap-tool-csv");
  const std::string f = (dir.path() / "a.mcap").string();
  write_tool_file(f);
  int code = -1;
  const std::string out = aar::test::aar_mcap("export '" + f + "' --csv '" + (dir.path() / "csv").string() + "' 2>&1", &code);
  ASSERT_EQ(code, 0) << out;

  const auto ts = read_csv_file(dir.path() / "csv" / "aar_TestSignal.csv");
  ASSERT_EQ(ts.size(), 201u);
  EXPECT_EQ(ts[0], (std::vector<std::string>{"log_time_ns", "header.run_id", "header.step", "header.sim_time",
                                             "participant", "value", "real_value"}));
  for (size_t i = 1; i < ts.size(); ++i) {
    const uint32_t k = static_cast<uint32_t>((i - 1) / 2), p = static_cast<uint32_t>((i - 1) % 2 + 1);
    ASSERT_EQ(ts[i].size(), 7u);
    EXPECT_EQ(ts[i][0], std::to_string(aar::recorder::sim_time_ns(k * 0.01)));
    EXPECT_EQ(ts[i][1], "7");
    EXPECT_EQ(ts[i][2], std::to_string(k));
    EXPECT_EQ(std::stod(ts[i][3]), k * 0.01);
    EXPECT_EQ(ts[i][5], std::to_string(-1000LL * k - p));
    EXPECT_EQ(std::stod(ts[i][6]), 0.1 * k + p) << ts[i][6];  // the text reads back to the same double
  }

  const auto gc = read_csv_file(dir.path() / "csv" / "aar_GuidanceCommand.csv");
  ASSERT_EQ(gc.size(), 101u);
  const char* phases[] = {"PHASE_STANDBY", "PHASE_OBSERVE", "PHASE_APPROACH", "PHASE_RETREAT", "PHASE_HOLD", "PHASE_DONE"};
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < gc[0].size(); ++i) col[gc[0][i]] = i;
  ASSERT_EQ(col.size(), 13u);  // log time, 3 header, receiver id, 2 x 3 vector components, phase, attempt
  for (size_t k = 0; k < 100; ++k) {
    const auto& r = gc[k + 1];
    EXPECT_EQ(r[col.at("phase")], phases[k % 6]);
    EXPECT_EQ(std::stod(r[col.at("probe_reference_d.x")]), 1.0 / (k + 1));
    EXPECT_EQ(std::stod(r[col.at("probe_velocity_reference_d.z")]), -2.5e-7 * k);
    EXPECT_EQ(r[col.at("attempt")], std::to_string(k / 10));
  }

  const auto ev = read_csv_file(dir.path() / "csv" / "aar_DockingEvent.csv");
  ASSERT_EQ(ev.size(), 5u);
  col.clear();
  for (size_t i = 0; i < ev[0].size(); ++i) col[ev[0][i]] = i;
  EXPECT_EQ(ev[2][col.at("terminal_time")], "nan");
  EXPECT_EQ(ev[3][col.at("success")], "true");
  EXPECT_EQ(ev[1][col.at("success")], "false");
  EXPECT_EQ(ev[4][col.at("note")], "aborted, \"too far\"");
  EXPECT_EQ(ev[1][col.at("note")], "");
}

TEST(McapTool, InfoAttachmentAndCompare) {
  aar::test::TempDir dir("mcap-tool-info");
  const std::string f = (dir.path() / "a.mcap").string(), g = (dir.path() / "b.mcap").string();
  write_tool_file(f);
  write_tool_file(g);
  int code = -1;
  const auto info = nlohmann::json::parse(aar::test::aar_mcap("info '" + f + "'", &code));
  ASSERT_EQ(code, 0);
  EXPECT_TRUE(info["complete"].get<bool>());
  EXPECT_EQ(info["messages"], 304);
  std::map<std::string, uint64_t> count;
  for (const auto& c : info["channels"]) count[c["topic"]] = c["messages"];
  EXPECT_EQ(count, (std::map<std::string, uint64_t>{{"aar/DockingEvent", 4}, {"aar/GuidanceCommand", 100},
                                                    {"aar/TestSignal", 200}}));
  EXPECT_EQ(info["metadata"]["aarsim"]["dt_s"], "0.01");
  EXPECT_EQ(aar::test::aar_mcap("attachment '" + f + "' scenario.yaml", &code), "name: unit\n");
  EXPECT_EQ(code, 0);
  aar::test::aar_mcap("attachment '" + f + "' nothing.yaml 2>/dev/null", &code);
  EXPECT_EQ(code, 2);
  // Two files written alike: every (topic, time) group identical, byte for byte.
  const auto same =
      nlohmann::json::parse(aar::test::aar_mcap("compare '" + f + "' '" + g + "' --topics TestSignal,DockingEvent", &code));
  ASSERT_EQ(code, 0);
  EXPECT_EQ(same["groups"], 104);
  EXPECT_EQ(same["identical"], 104);
  EXPECT_EQ(same["groups_second"], 104);
  // A file with one value changed: that group differs.
  {
    Writer w(g, {});
    const uint16_t c = w.add_channel(w.add_schema("aar::msg::TestSignal", "omgidl", aar::recorder::idl_text()),
                                     "aar/TestSignal", "cdr");
    CdrCodec<aar::msg::TestSignal> ts;
    aar::msg::TestSignal s;
    s.header().run_id(7);
    s.participant(1);
    s.value(-1);  // written -1000 k - p = -1 at k = 0, p = 1 ...
    s.real_value(1.0);
    const auto& a = ts.encode(s);
    w.write_message(c, 0, 0, a.data, a.length);
    s.participant(2);
    s.value(-2);
    s.real_value(2.0 + 1e-15);  // ... but here 2.0 + 1e-15 instead of 2.0
    const auto& b = ts.encode(s);
    w.write_message(c, 0, 0, b.data, b.length);
    w.close();
  }
  const auto diff = nlohmann::json::parse(aar::test::aar_mcap("compare '" + f + "' '" + g + "' --topics TestSignal", &code));
  EXPECT_EQ(diff["groups"], 100);
  EXPECT_EQ(diff["identical"], 0);
  EXPECT_EQ(diff["groups_second"], 1);
}
