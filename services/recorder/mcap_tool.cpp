// aar-mcap: reads aar-recorder's MCAP files with the product's one MCAP reader
// (mcap/mcap.cpp) and CDR codec (record_types.h, Fast DDS's type support). Everything the
// launcher (deploy/launcher/replay.py) or an analysis needs from a recording goes through
// it; it prints JSON (or writes CSV) and never changes the file.
//
//   aar-mcap info FILE                        channels (topic, schema, encoding, metadata, message
//                                             count, first/last log time), attachments, metadata,
//                                             chunks, whether the file is complete: one JSON object
//   aar-mcap attachment FILE NAME             the attachment's bytes on stdout (e.g. scenario.yaml)
//   aar-mcap export FILE --json [--topics T]  one JSON line per message: topic, log_time_ns,
//                                             sequence, data (every field, sample_json.h)
//   aar-mcap export FILE --csv DIR [--topics T]   one CSV per topic (aar_WindSample.csv, ...):
//                                             log_time_ns and every field flattened
//                                             (points[3].wind_ned.x, points.length)
//   aar-mcap compare A B --topics T1,T2       per topic, the (log time) groups of A whose payloads
//                                             B holds identically, byte for byte: one JSON object
//
// Exit codes: 0, 2 (bad command line, unreadable or foreign file; the message says which).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "aar/exit_codes.h"
#include "mcap.h"
#include "record_types.h"
#include "sample_json.h"

namespace {

using aar::recorder::mcap::McapError;
using ojson = nlohmann::ordered_json;

const char* kUsage =
    "usage: aar-mcap info FILE\n"
    "       aar-mcap attachment FILE NAME\n"
    "       aar-mcap export FILE (--json | --csv DIR) [--topics T1,T2]\n"
    "       aar-mcap compare A B --topics T1,T2\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

aar::recorder::mcap::ScanResult scan(const std::string& file, const std::set<std::string>& topics = {}) {
  auto r = aar::recorder::mcap::scan_file(file, [&](const aar::recorder::mcap::Channel& c) { return topics.empty() || topics.count(c.topic); });
  if (!r.complete) std::cerr << "aar-mcap: " << file << ": incomplete recording (" << r.stopped << "); read its " << r.chunks
                             << " complete chunks\n";
  return r;
}

std::set<std::string> topic_set(const std::string& list) {
  std::set<std::string> out;
  if (list.empty()) return out;
  try {
    for (auto& t : aar::recorder::split_topics(list, "--topics")) out.insert(t);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  return out;
}

// Decoders by topic: payload -> every field as JSON.
using Decoder = std::function<bool(const std::vector<uint8_t>&, ojson&)>;
std::map<std::string, Decoder> decoders() {
  std::map<std::string, Decoder> out;
  aar::recorder::for_each_data_type([&](auto tag) {
    using T = typename decltype(tag)::type;
    auto codec = std::make_shared<aar::recorder::CdrCodec<T>>();
    out[aar::TopicTraits<T>::name] = [codec](const std::vector<uint8_t>& data, ojson& j) {
      T s;
      if (!codec->decode(data.data(), data.size(), s)) return false;
      j = s;
      return true;
    };
  });
  return out;
}

int info(const std::string& file) {
  auto r = scan(file);
  std::map<uint16_t, uint64_t> count, first, last;
  for (const auto& m : r.messages) {
    if (!count[m.channel_id]++) first[m.channel_id] = m.log_time;
    last[m.channel_id] = m.log_time;
  }
  ojson j;
  j["file"] = file;
  j["complete"] = r.complete;
  j["stopped"] = r.stopped;
  j["chunks"] = r.chunks;
  j["messages"] = r.messages.size();
  j["metadata"] = r.metadata;
  j["channels"] = ojson::array();
  for (const auto& [id, c] : r.channels) {
    auto s = r.schemas.find(c.schema_id);
    j["channels"].push_back({{"id", id},
                             {"topic", c.topic},
                             {"schema", s == r.schemas.end() ? "" : s->second.name},
                             {"schema_encoding", s == r.schemas.end() ? "" : s->second.encoding},
                             {"message_encoding", c.message_encoding},
                             {"metadata", c.metadata},
                             {"messages", count[id]},
                             {"first_log_time_ns", count[id] ? ojson(first[id]) : ojson(nullptr)},
                             {"last_log_time_ns", count[id] ? ojson(last[id]) : ojson(nullptr)}});
  }
  j["attachments"] = ojson::array();
  for (const auto& a : r.attachments)
    j["attachments"].push_back({{"name", a.name}, {"media_type", a.media_type}, {"bytes", a.data.size()},
                                {"log_time_ns", a.log_time}});
  std::cout << j.dump() << "\n";
  return 0;
}

int attachment(const std::string& file, const std::string& name) {
  auto r = scan(file, {"-"});  // no messages needed
  for (const auto& a : r.attachments)
    if (a.name == name) {
      std::cout.write(a.data.data(), static_cast<std::streamsize>(a.data.size()));
      return 0;
    }
  std::string have;
  for (const auto& a : r.attachments) have += (have.empty() ? "" : ", ") + a.name;
  std::cerr << "aar-mcap: " << file << " has no attachment '" << name << "' (it has: " << (have.empty() ? "none" : have)
            << ")\n";
  return aar::exit_code::bad_input;
}

// ---- CSV -------------------------------------------------------------------------------

std::string csv_number(const ojson& v) {
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isnan(d)) return "nan";
    if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
  }
  return v.dump();  // integers as integers; doubles the shortest text that reads back exactly
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// Flattens a sample: nested fields joined by '.', sequence elements [i] with a .length column.
void flatten(const ojson& v, const std::string& col, std::vector<std::pair<std::string, std::string>>& row) {
  if (v.is_object()) {
    for (const auto& [k, x] : v.items()) flatten(x, col.empty() ? k : col + "." + k, row);
  } else if (v.is_array()) {
    row.emplace_back(col + ".length", std::to_string(v.size()));
    for (size_t i = 0; i < v.size(); ++i) flatten(v[i], col + "[" + std::to_string(i) + "]", row);
  } else if (v.is_string()) {
    row.emplace_back(col, csv_field(v.get<std::string>()));
  } else if (v.is_boolean()) {
    row.emplace_back(col, v.get<bool>() ? "true" : "false");
  } else if (v.is_null()) {
    row.emplace_back(col, "nan");  // only a non-finite double is null here
  } else {
    row.emplace_back(col, csv_number(v));
  }
}

template <class Each>
int for_each_decoded(const std::string& file, const std::set<std::string>& topics, Each&& each) {
  auto r = scan(file, topics);
  for (const auto& t : topics) {
    bool found = false;
    for (const auto& [id, c] : r.channels) found |= c.topic == t;
    if (!found) {
      std::cerr << "aar-mcap: " << file << " has no channel " << t << "\n";
      return aar::exit_code::bad_input;
    }
  }
  auto dec = decoders();
  for (const auto& m : r.messages) {
    const auto& c = r.channels.at(m.channel_id);
    auto d = dec.find(c.topic);
    if (d == dec.end() || c.message_encoding != "cdr") {
      std::cerr << "aar-mcap: " << file << ": channel " << c.topic << " (encoding '" << c.message_encoding
                << "') is not an aarsim data topic; skipped\n";
      dec[c.topic] = nullptr;
      continue;
    }
    if (!d->second) continue;
    ojson data;
    if (!d->second(m.data, data)) {
      std::cerr << "aar-mcap: " << file << ": message " << m.sequence << " on " << c.topic
                << " does not decode as this build's idl/aar.idl type (recorded with another version?)\n";
      return aar::exit_code::bad_input;
    }
    each(c.topic, m, data);
  }
  return 0;
}

int export_json(const std::string& file, const std::set<std::string>& topics) {
  return for_each_decoded(file, topics, [](const std::string& topic, const aar::recorder::mcap::Message& m, const ojson& data) {
    ojson j;
    j["topic"] = topic;
    j["log_time_ns"] = m.log_time;
    j["sequence"] = m.sequence;
    j["data"] = data;
    std::cout << j.dump() << "\n";
  });
}

int export_csv(const std::string& file, const std::string& dir, const std::set<std::string>& topics) {
  struct Table {
    std::vector<std::string> columns;
    std::map<std::string, size_t> index;
    std::vector<std::vector<std::pair<size_t, std::string>>> rows;
  };
  std::map<std::string, Table> tables;
  int rc = for_each_decoded(file, topics, [&](const std::string& topic, const aar::recorder::mcap::Message& m, const ojson& data) {
    std::vector<std::pair<std::string, std::string>> flat{{"log_time_ns", std::to_string(m.log_time)}};
    flatten(data, "", flat);
    Table& t = tables[topic];
    std::vector<std::pair<size_t, std::string>> row;
    row.reserve(flat.size());
    for (auto& [col, val] : flat) {
      auto [it, added] = t.index.emplace(col, t.columns.size());
      if (added) t.columns.push_back(col);
      row.emplace_back(it->second, std::move(val));
    }
    t.rows.push_back(std::move(row));
  });
  if (rc != 0) return rc;
  std::filesystem::create_directories(dir);
  for (const auto& [topic, t] : tables) {
    std::string name = topic;
    for (char& c : name)
      if (c == '/') c = '_';
    const auto path = std::filesystem::path(dir) / (name + ".csv");
    std::ofstream f(path);
    if (!f) {
      std::cerr << "aar-mcap: cannot write " << path.string() << "\n";
      return aar::exit_code::bad_input;
    }
    for (size_t i = 0; i < t.columns.size(); ++i) f << (i ? "," : "") << csv_field(t.columns[i]);
    f << "\n";
    std::vector<const std::string*> cells(t.columns.size());
    for (const auto& row : t.rows) {
      std::fill(cells.begin(), cells.end(), nullptr);
      for (const auto& [i, v] : row) cells[i] = &v;
      for (size_t i = 0; i < cells.size(); ++i) f << (i ? "," : "") << (cells[i] ? *cells[i] : "");
      f << "\n";
    }
    std::cerr << path.string() << ": " << t.rows.size() << " rows, " << t.columns.size() << " columns\n";
  }
  return 0;
}

// ---- compare ---------------------------------------------------------------------------

using Groups = std::map<std::pair<std::string, uint64_t>, std::vector<std::vector<uint8_t>>>;

Groups groups(const std::string& file, const std::set<std::string>& topics) {
  auto r = scan(file, topics);
  Groups g;
  for (auto& m : r.messages) g[{r.channels.at(m.channel_id).topic, m.log_time}].push_back(std::move(m.data));
  for (auto& [k, v] : g) std::sort(v.begin(), v.end());
  return g;
}

int compare(const std::string& a, const std::string& b, const std::set<std::string>& topics) {
  if (topics.empty()) throw UsageError("compare: give --topics T1,T2 (the topics to compare)");
  const Groups ga = groups(a, topics), gb = groups(b, topics);
  ojson j;
  j["first"] = a;
  j["second"] = b;
  uint64_t n = 0, same = 0, n_b = gb.size();
  ojson per = ojson::object();
  for (const auto& t : topics) per[t] = {{"groups", 0}, {"identical", 0}, {"groups_second", 0}};
  for (const auto& [k, v] : ga) {
    auto it = gb.find(k);
    const bool eq = it != gb.end() && it->second == v;
    ++n;
    same += eq;
    per[k.first]["groups"] = per[k.first]["groups"].get<uint64_t>() + 1;
    per[k.first]["identical"] = per[k.first]["identical"].get<uint64_t>() + (eq ? 1 : 0);
  }
  for (const auto& [k, v] : gb) per[k.first]["groups_second"] = per[k.first]["groups_second"].get<uint64_t>() + 1;
  j["groups"] = n;
  j["identical"] = same;
  j["groups_second"] = n_b;
  j["topics"] = per;
  std::cout << j.dump() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> pos;
  std::string topics, csv_dir;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--topics" && i + 1 < argc) {
      topics = argv[++i];
    } else if (a == "--csv" && i + 1 < argc) {
      csv_dir = argv[++i];
    } else if (a == "--json") {
      json = true;
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "aar-mcap: unknown option " << a << "\n" << kUsage;
      return aar::exit_code::bad_input;
    } else {
      pos.push_back(a);
    }
  }
  try {
    const std::string cmd = pos.empty() ? "" : pos[0];
    if (cmd == "info" && pos.size() == 2) return info(pos[1]);
    if (cmd == "attachment" && pos.size() == 3) return attachment(pos[1], pos[2]);
    if (cmd == "export" && pos.size() == 2 && json != !csv_dir.empty())
      return json ? export_json(pos[1], topic_set(topics)) : export_csv(pos[1], csv_dir, topic_set(topics));
    if (cmd == "compare" && pos.size() == 3) return compare(pos[1], pos[2], topic_set(topics));
    std::cerr << "aar-mcap: bad command line\n" << kUsage;
    return aar::exit_code::bad_input;
  } catch (const UsageError& e) {
    std::cerr << "aar-mcap: " << e.what() << "\n" << kUsage;
    return aar::exit_code::bad_input;
  } catch (const McapError& e) {
    std::cerr << "aar-mcap: " << e.what() << "\n";
    return aar::exit_code::bad_input;
  } catch (const std::exception& e) {
    std::cerr << "aar-mcap: " << e.what() << "\n";
    return aar::exit_code::internal;
  }
}
