// MCAP writer and scanning reader (format: https://mcap.dev/spec, see mcap.h).
#include "mcap.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iterator>
#include <tuple>

namespace aar::recorder::mcap {

const uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

// ---- CRC-32 ------------------------------------------------------------------------
namespace {
std::array<uint32_t, 256> make_crc_table() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int b = 0; b < 8; ++b) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    t[i] = c;
  }
  return t;
}
const std::array<uint32_t, 256> kCrcTable = make_crc_table();
}  // namespace

void Crc32::update(const void* data, size_t n) {
  const auto* p = static_cast<const uint8_t*>(data);
  uint32_t c = state_;
  for (size_t i = 0; i < n; ++i) c = kCrcTable[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
  state_ = c;
}

uint32_t crc32(const void* data, size_t n) {
  Crc32 c;
  c.update(data, n);
  return c.value();
}

// ---- Serialization helpers (little-endian, spec section "Serialization") -------------
namespace {

void put_u8(std::string& b, uint8_t v) { b.push_back(static_cast<char>(v)); }
void put_u16(std::string& b, uint16_t v) {
  for (int i = 0; i < 2; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void put_u32(std::string& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void put_u64(std::string& b, uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void put_str(std::string& b, const std::string& s) {
  put_u32(b, static_cast<uint32_t>(s.size()));
  b.append(s);
}
void put_map_ss(std::string& b, const std::map<std::string, std::string>& m) {
  std::string body;
  for (const auto& [k, v] : m) {
    put_str(body, k);
    put_str(body, v);
  }
  put_u32(b, static_cast<uint32_t>(body.size()));
  b.append(body);
}
/// <opcode><uint64 content length><content>
std::string record(uint8_t op, const std::string& content) {
  std::string r;
  r.reserve(9 + content.size());
  put_u8(r, op);
  put_u64(r, content.size());
  r.append(content);
  return r;
}

}  // namespace

// ---- Writer --------------------------------------------------------------------------

Writer::Writer(const std::filesystem::path& path, WriterOptions options) : path_(path), opt_(std::move(options)) {
  if (opt_.chunk_bytes == 0) opt_.chunk_bytes = 1;
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw McapError("cannot create " + path.string() + ": " + std::strerror(errno) +
                    " (is the run folder writable?)");
  std::string head(reinterpret_cast<const char*>(kMagic), 8);
  std::string h;
  put_str(h, opt_.profile);
  put_str(h, opt_.library);
  head += record(OP_HEADER, h);
  write_raw(head, true);
  chunk_.reserve(opt_.chunk_bytes + 64 * 1024);
}

Writer::~Writer() {
  try {
    close();
  } catch (...) {
  }
}

void Writer::write_raw(const std::string& bytes, bool data_section) {
  if (fd_ < 0) throw McapError(path_.string() + ": write after close");
  auto t0 = std::chrono::steady_clock::now();
  const char* p = bytes.data();
  size_t left = bytes.size();
  while (left > 0) {
    ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw McapError("writing " + path_.string() + " failed: " + std::strerror(errno) + " (disk full?)");
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (data_section) data_crc_.update(bytes.data(), bytes.size());
  offset_ += bytes.size();
  stats_.file_bytes = offset_;
  stats_.write_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string Writer::schema_record(const SchemaRec& s) const {
  std::string c;
  put_u16(c, s.id);
  put_str(c, s.name);
  put_str(c, s.encoding);
  put_str(c, s.data);  // uint32 length-prefixed bytes
  return record(OP_SCHEMA, c);
}

std::string Writer::channel_record(const ChannelRec& ch) const {
  std::string c;
  put_u16(c, ch.id);
  put_u16(c, ch.schema_id);
  put_str(c, ch.topic);
  put_str(c, ch.encoding);
  put_map_ss(c, ch.metadata);
  return record(OP_CHANNEL, c);
}

uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  SchemaRec s{static_cast<uint16_t>(schemas_.size() + 1), name, encoding, data};
  write_raw(schema_record(s), true);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

uint16_t Writer::add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                             const std::map<std::string, std::string>& metadata) {
  if (schema_id > schemas_.size())
    throw McapError("channel '" + topic + "': unknown schema id " + std::to_string(schema_id));
  ChannelRec c;
  c.id = static_cast<uint16_t>(channels_.size());
  c.schema_id = schema_id;
  c.topic = topic;
  c.encoding = message_encoding;
  c.metadata = metadata;
  write_raw(channel_record(c), true);
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

void Writer::add_metadata(const std::string& name, const std::map<std::string, std::string>& values) {
  std::string c;
  put_str(c, name);
  put_map_ss(c, values);
  const std::string r = record(OP_METADATA, c);
  metadata_index_.push_back({offset_, r.size(), name});
  write_raw(r, true);
}

void Writer::add_attachment(const std::string& name, const std::string& media_type, const std::string& data,
                            uint64_t log_time, uint64_t create_time) {
  std::string c;
  put_u64(c, log_time);
  put_u64(c, create_time);
  put_str(c, name);
  put_str(c, media_type);
  put_u64(c, data.size());
  c.append(data);
  put_u32(c, crc32(c.data(), c.size()));  // CRC of the preceding fields
  const std::string r = record(OP_ATTACHMENT, c);
  attachment_index_.push_back({offset_, r.size(), log_time, create_time, data.size(), name, media_type});
  write_raw(r, true);
}

void Writer::write_message(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, const uint8_t* data,
                           size_t size) {
  if (channel_id >= channels_.size()) throw McapError("message on unknown channel " + std::to_string(channel_id));
  if (fd_ < 0) throw McapError(path_.string() + ": write after close");
  auto& ch = channels_[channel_id];
  if (chunk_msg_index_.empty()) {
    chunk_start_ = chunk_end_ = log_time;
  }
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  chunk_msg_index_[channel_id].emplace_back(log_time, chunk_.size());
  put_u8(chunk_, OP_MESSAGE);
  put_u64(chunk_, 2 + 4 + 8 + 8 + size);
  put_u16(chunk_, channel_id);
  put_u32(chunk_, ch.sequence++);
  put_u64(chunk_, log_time);
  put_u64(chunk_, publish_time);
  chunk_.append(reinterpret_cast<const char*>(data), size);
  ++ch.count;
  if (stats_.messages == 0) first_time_ = last_time_ = log_time;
  first_time_ = std::min(first_time_, log_time);
  last_time_ = std::max(last_time_, log_time);
  ++stats_.messages;
  stats_.message_bytes += size;
  if (chunk_.size() >= opt_.chunk_bytes) flush_chunk();
}

void Writer::flush_chunk() {
  if (chunk_msg_index_.empty() || fd_ < 0) return;
  std::string c;
  put_u64(c, chunk_start_);
  put_u64(c, chunk_end_);
  put_u64(c, chunk_.size());                 // uncompressed_size
  put_u32(c, crc32(chunk_.data(), chunk_.size()));  // uncompressed_crc
  put_str(c, "");                            // compression: none
  put_u64(c, chunk_.size());                 // records, uint64 length-prefixed
  std::string out;
  out.reserve(9 + c.size() + chunk_.size() + 64 * chunk_msg_index_.size());
  put_u8(out, OP_CHUNK);
  put_u64(out, c.size() + chunk_.size());
  out.append(c);
  out.append(chunk_);

  ChunkIndexRec ci;
  ci.start_time = chunk_start_;
  ci.end_time = chunk_end_;
  ci.offset = offset_;
  ci.length = out.size();
  ci.compressed_size = chunk_.size();
  ci.uncompressed_size = chunk_.size();
  const uint64_t index_start = offset_ + out.size();
  for (const auto& [id, entries] : chunk_msg_index_) {
    ci.index_offsets[id] = offset_ + out.size();
    std::string m;
    put_u16(m, id);
    put_u32(m, static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      put_u64(m, t);
      put_u64(m, off);
    }
    out += record(OP_MESSAGE_INDEX, m);
  }
  ci.index_length = offset_ + out.size() - index_start;
  write_raw(out, true);  // one write: the chunk and its indexes land together
  if (opt_.fsync_chunks) {
    auto t0 = std::chrono::steady_clock::now();
    ::fsync(fd_);
    stats_.write_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  chunk_index_.push_back(std::move(ci));
  ++stats_.chunks;
  chunk_.clear();
  chunk_msg_index_.clear();
}

void Writer::close() {
  if (fd_ < 0) return;
  flush_chunk();
  {
    std::string c;
    put_u32(c, data_crc_.value());  // CRC of all bytes from the start of the file to here
    write_raw(record(OP_DATA_END, c), true);
  }
  // Summary section, grouped by opcode; remember each group for the Summary Offsets.
  const uint64_t summary_start = offset_;
  std::string summary;
  std::vector<std::tuple<uint8_t, uint64_t, uint64_t>> groups;
  auto group = [&](uint8_t op, const std::string& bytes) {
    if (bytes.empty()) return;
    groups.emplace_back(op, summary_start + summary.size(), bytes.size());
    summary += bytes;
  };
  {
    std::string g;
    for (const auto& s : schemas_) g += schema_record(s);
    group(OP_SCHEMA, g);
  }
  {
    std::string g;
    for (const auto& ch : channels_) g += channel_record(ch);
    group(OP_CHANNEL, g);
  }
  {
    std::string c;
    put_u64(c, stats_.messages);
    put_u16(c, static_cast<uint16_t>(schemas_.size()));
    put_u32(c, static_cast<uint32_t>(channels_.size()));
    put_u32(c, static_cast<uint32_t>(attachment_index_.size()));
    put_u32(c, static_cast<uint32_t>(metadata_index_.size()));
    put_u32(c, static_cast<uint32_t>(chunk_index_.size()));
    put_u64(c, stats_.messages ? first_time_ : 0);
    put_u64(c, stats_.messages ? last_time_ : 0);
    std::string counts;
    for (const auto& ch : channels_) {
      put_u16(counts, ch.id);
      put_u64(counts, ch.count);
    }
    put_u32(c, static_cast<uint32_t>(counts.size()));
    c += counts;
    group(OP_STATISTICS, record(OP_STATISTICS, c));
  }
  {
    std::string g;
    for (const auto& ci : chunk_index_) {
      std::string c;
      put_u64(c, ci.start_time);
      put_u64(c, ci.end_time);
      put_u64(c, ci.offset);
      put_u64(c, ci.length);
      std::string m;
      for (const auto& [id, off] : ci.index_offsets) {
        put_u16(m, id);
        put_u64(m, off);
      }
      put_u32(c, static_cast<uint32_t>(m.size()));
      c += m;
      put_u64(c, ci.index_length);
      put_str(c, "");
      put_u64(c, ci.compressed_size);
      put_u64(c, ci.uncompressed_size);
      g += record(OP_CHUNK_INDEX, c);
    }
    group(OP_CHUNK_INDEX, g);
  }
  {
    std::string g;
    for (const auto& a : attachment_index_) {
      std::string c;
      put_u64(c, a.offset);
      put_u64(c, a.length);
      put_u64(c, a.log_time);
      put_u64(c, a.create_time);
      put_u64(c, a.data_size);
      put_str(c, a.name);
      put_str(c, a.media_type);
      g += record(OP_ATTACHMENT_INDEX, c);
    }
    group(OP_ATTACHMENT_INDEX, g);
  }
  {
    std::string g;
    for (const auto& m : metadata_index_) {
      std::string c;
      put_u64(c, m.offset);
      put_u64(c, m.length);
      put_str(c, m.name);
      g += record(OP_METADATA_INDEX, c);
    }
    group(OP_METADATA_INDEX, g);
  }
  const uint64_t summary_offset_start = summary_start + summary.size();
  std::string offsets;
  for (const auto& [op, start, len] : groups) {
    std::string c;
    put_u8(c, op);
    put_u64(c, start);
    put_u64(c, len);
    offsets += record(OP_SUMMARY_OFFSET, c);
  }
  // Footer: summary_crc covers the summary and summary offset sections and the footer
  // up to (excluding) the crc field itself: opcode, length, summary_start, summary_offset_start.
  std::string footer;
  put_u8(footer, OP_FOOTER);
  put_u64(footer, 8 + 8 + 4);
  put_u64(footer, summary.empty() ? 0 : summary_start);
  put_u64(footer, offsets.empty() ? 0 : summary_offset_start);
  Crc32 sc;
  sc.update(summary.data(), summary.size());
  sc.update(offsets.data(), offsets.size());
  sc.update(footer.data(), footer.size());
  put_u32(footer, sc.value());
  std::string tail = summary + offsets + footer + std::string(reinterpret_cast<const char*>(kMagic), 8);
  write_raw(tail, false);
  if (opt_.fsync_chunks) ::fsync(fd_);
  ::close(fd_);
  fd_ = -1;
}

// ---- Scanning reader -------------------------------------------------------------------
namespace {

struct Cursor {
  const uint8_t* p;
  size_t n;
  size_t i = 0;
  bool ok = true;
  bool need(size_t k) {
    if (!ok || n - i < k) ok = false;
    return ok;
  }
  uint8_t u8() { return need(1) ? p[i++] : 0; }
  uint16_t u16() {
    if (!need(2)) return 0;
    uint16_t v = static_cast<uint16_t>(p[i] | (p[i + 1] << 8));
    i += 2;
    return v;
  }
  uint32_t u32() {
    if (!need(4)) return 0;
    uint32_t v = 0;
    for (int k = 3; k >= 0; --k) v = (v << 8) | p[i + k];
    i += 4;
    return v;
  }
  uint64_t u64() {
    if (!need(8)) return 0;
    uint64_t v = 0;
    for (int k = 7; k >= 0; --k) v = (v << 8) | p[i + k];
    i += 8;
    return v;
  }
  std::string bytes(size_t k) {
    if (!need(k)) return {};
    std::string s(reinterpret_cast<const char*>(p + i), k);
    i += k;
    return s;
  }
  std::string str() { return bytes(u32()); }
  std::map<std::string, std::string> map_ss() {
    const uint32_t len = u32();
    std::map<std::string, std::string> m;
    if (!need(len)) return m;
    Cursor sub{p + i, len};
    while (sub.ok && sub.i < sub.n) {
      std::string k = sub.str();
      std::string v = sub.str();
      if (sub.ok) m[k] = v;
    }
    i += len;
    return m;
  }
};

}  // namespace

ScanResult scan_file(const std::filesystem::path& path, const std::function<bool(const Channel&)>& keep_topic) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw McapError("cannot open " + path.string());
  std::vector<uint8_t> buf((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (buf.size() < 8 || std::memcmp(buf.data(), kMagic, 8) != 0)
    throw McapError(path.string() + ": not an MCAP file (magic bytes missing)");
  ScanResult r;
  std::map<uint16_t, bool> keep;
  auto handle = [&](uint8_t op, Cursor& c, auto& self) -> void {
    switch (op) {
      case OP_SCHEMA: {
        Schema s;
        s.id = c.u16();
        s.name = c.str();
        s.encoding = c.str();
        s.data = c.str();
        if (c.ok && s.id != 0) r.schemas[s.id] = s;
        break;
      }
      case OP_CHANNEL: {
        Channel ch;
        ch.id = c.u16();
        ch.schema_id = c.u16();
        ch.topic = c.str();
        ch.message_encoding = c.str();
        ch.metadata = c.map_ss();
        if (c.ok) {
          r.channels[ch.id] = ch;
          keep[ch.id] = !keep_topic || keep_topic(ch);
        }
        break;
      }
      case OP_MESSAGE: {
        Message m;
        m.channel_id = c.u16();
        m.sequence = c.u32();
        m.log_time = c.u64();
        m.publish_time = c.u64();
        if (c.ok && keep.count(m.channel_id) && keep[m.channel_id]) {
          m.data.assign(c.p + c.i, c.p + c.n);
          r.messages.push_back(std::move(m));
        }
        break;
      }
      case OP_CHUNK: {
        c.u64();
        c.u64();
        const uint64_t usize = c.u64();
        const uint32_t crc = c.u32();
        const std::string comp = c.str();
        const uint64_t len = c.u64();
        if (!c.ok || !c.need(len)) break;
        if (!comp.empty()) throw McapError(path.string() + ": compressed chunks ('" + comp + "') are not supported");
        if (len != usize || (crc != 0 && crc32(c.p + c.i, len) != crc)) {
          r.stopped = "chunk with a bad CRC or size";
          c.ok = false;
          break;
        }
        Cursor sub{c.p + c.i, static_cast<size_t>(len)};
        while (sub.ok && sub.i < sub.n) {
          const uint8_t o = sub.u8();
          const uint64_t l = sub.u64();
          if (!sub.need(l)) break;
          Cursor rec{sub.p + sub.i, static_cast<size_t>(l)};
          self(o, rec, self);
          sub.i += l;
        }
        ++r.chunks;
        break;
      }
      case OP_ATTACHMENT: {
        Attachment a;
        a.log_time = c.u64();
        a.create_time = c.u64();
        a.name = c.str();
        a.media_type = c.str();
        a.data = c.bytes(c.u64());
        if (c.ok) r.attachments.push_back(std::move(a));
        break;
      }
      case OP_METADATA: {
        std::string name = c.str();
        auto m = c.map_ss();
        if (c.ok) r.metadata[name] = m;
        break;
      }
      default:
        break;  // indexes, statistics, unknown records: skipped
    }
  };
  Cursor top{buf.data(), buf.size(), 8};
  bool data_end = false;
  while (top.i < top.n) {
    const size_t start = top.i;
    const uint8_t op = top.u8();
    const uint64_t len = top.u64();
    if (!top.ok || !top.need(len)) {
      r.stopped = "truncated record at byte " + std::to_string(start);
      break;
    }
    Cursor rec{top.p + top.i, static_cast<size_t>(len)};
    if (op == OP_DATA_END) data_end = true;
    if (op == OP_FOOTER) {
      top.i += len;
      r.complete = data_end && top.n - top.i == 8 && std::memcmp(top.p + top.i, kMagic, 8) == 0;
      if (!r.complete) r.stopped = "footer without trailing magic";
      break;
    }
    if (!data_end) handle(op, rec, handle);
    if (!r.stopped.empty()) break;
    top.i += len;
  }
  if (!r.complete && r.stopped.empty()) r.stopped = "no footer (file ends after a complete record)";
  return r;
}

}  // namespace aar::recorder::mcap
