#pragma once
// A small MCAP writer and a scanning reader, written against the published MCAP format
// specification (https://mcap.dev/spec, major version 0; github.com/foxglove/mcap,
// docs/specification/README.md). DDS-free: bytes in, bytes out.
//
// File layout written by Writer:
//   Magic, Header,
//   [Schema | Channel | Metadata | Attachment records as they are added, outside chunks],
//   [Chunk (uncompressed) followed by one MessageIndex record per channel in it] ...,
//   DataEnd (CRC32 of every byte from the start of the file up to it),
//   Summary section: Schema*, Channel*, Statistics, ChunkIndex*, AttachmentIndex*,
//   MetadataIndex* (grouped by opcode), Summary Offset section (one record per group),
//   Footer (with the CRC32 of the summary and summary offset sections), Magic.
// Integers little-endian; strings/maps/arrays uint32 byte-length prefixed; times are
// uint64 nanoseconds (here: simulation time).
//
// Fault behaviour: a chunk is written with its message indexes in one write() when it
// closes (and fsync()ed if asked), so a process killed at any moment leaves every
// closed chunk intact in the file; what is lost is at most the open chunk (and the
// summary, which a reader that scans records does not need). Schemas and channels are
// written before any chunk that uses them, so a scanning reader can decode every
// complete chunk of a truncated file.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace aar::recorder::mcap {

class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF),
/// the CRC the MCAP spec uses. crc32("123456789") = 0xCBF43926.
class Crc32 {
 public:
  void update(const void* data, size_t n);
  uint32_t value() const { return state_ ^ 0xFFFFFFFFu; }

 private:
  uint32_t state_ = 0xFFFFFFFFu;
};
uint32_t crc32(const void* data, size_t n);

enum Opcode : uint8_t {
  OP_HEADER = 0x01,
  OP_FOOTER = 0x02,
  OP_SCHEMA = 0x03,
  OP_CHANNEL = 0x04,
  OP_MESSAGE = 0x05,
  OP_CHUNK = 0x06,
  OP_MESSAGE_INDEX = 0x07,
  OP_CHUNK_INDEX = 0x08,
  OP_ATTACHMENT = 0x09,
  OP_ATTACHMENT_INDEX = 0x0A,
  OP_STATISTICS = 0x0B,
  OP_METADATA = 0x0C,
  OP_METADATA_INDEX = 0x0D,
  OP_SUMMARY_OFFSET = 0x0E,
  OP_DATA_END = 0x0F,
};

extern const uint8_t kMagic[8];  // 0x89 'M' 'C' 'A' 'P' '0' '\r' '\n'

struct WriterOptions {
  uint64_t chunk_bytes = 1u << 20;  // close the open chunk once its records reach this size [bytes]
  bool fsync_chunks = false;        // fsync() after every chunk (survives power loss, slower)
  std::string profile;              // Header.profile ("" = none)
  std::string library = "aarsim-recorder";
};

struct WriterStats {
  uint64_t messages = 0;
  uint64_t message_bytes = 0;  // payload bytes of all messages
  uint64_t file_bytes = 0;     // bytes written to the file so far
  uint32_t chunks = 0;
  double write_seconds = 0.0;  // wall time spent in write()/fsync() system calls
};

class Writer {
 public:
  /// Creates (truncates) the file and writes the magic and the Header. Throws McapError.
  Writer(const std::filesystem::path& path, WriterOptions options = {});
  ~Writer();  // closes the file (with summary) if close() was not called; never throws
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Returns the new schema id (1, 2, ...). Written to the file at once.
  uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  /// Returns the new channel id (0, 1, ...). schema_id 0 = no schema.
  uint16_t add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                       const std::map<std::string, std::string>& metadata = {});
  void add_metadata(const std::string& name, const std::map<std::string, std::string>& values);
  void add_attachment(const std::string& name, const std::string& media_type, const std::string& data,
                      uint64_t log_time, uint64_t create_time = 0);

  /// Appends a message to the open chunk (sequence numbers count per channel from 0);
  /// closes the chunk when it reaches chunk_bytes.
  void write_message(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, const uint8_t* data,
                     size_t size);
  /// Writes the open chunk (if it holds anything) with its message indexes.
  void flush_chunk();
  /// Last chunk, DataEnd, summary, summary offsets, footer, magic. Idempotent.
  void close();

  const WriterStats& stats() const { return stats_; }
  const std::filesystem::path& path() const { return path_; }
  bool is_open() const { return fd_ >= 0; }

 private:
  struct SchemaRec {
    uint16_t id;
    std::string name, encoding, data;
  };
  struct ChannelRec {
    uint16_t id, schema_id;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
    uint32_t sequence = 0;
    uint64_t count = 0;
  };
  struct ChunkIndexRec {
    uint64_t start_time, end_time, offset, length;
    std::map<uint16_t, uint64_t> index_offsets;
    uint64_t index_length, compressed_size, uncompressed_size;
  };
  struct AttachmentIndexRec {
    uint64_t offset, length, log_time, create_time, data_size;
    std::string name, media_type;
  };
  struct MetadataIndexRec {
    uint64_t offset, length;
    std::string name;
  };

  void write_raw(const std::string& bytes, bool data_section);
  std::string schema_record(const SchemaRec& s) const;
  std::string channel_record(const ChannelRec& c) const;

  std::filesystem::path path_;
  WriterOptions opt_;
  int fd_ = -1;
  uint64_t offset_ = 0;
  Crc32 data_crc_;
  std::vector<SchemaRec> schemas_;
  std::vector<ChannelRec> channels_;
  std::vector<ChunkIndexRec> chunk_index_;
  std::vector<AttachmentIndexRec> attachment_index_;
  std::vector<MetadataIndexRec> metadata_index_;
  // Open chunk.
  std::string chunk_;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_msg_index_;  // channel -> (time, offset)
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  // File statistics.
  uint64_t first_time_ = 0, last_time_ = 0;
  WriterStats stats_;
};

// ---- Reading (used by aar-replay and the tests; tolerant of truncated files) ----------

struct Schema {
  uint16_t id = 0;
  std::string name, encoding, data;
};
struct Channel {
  uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};
struct Message {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0, publish_time = 0;
  std::vector<uint8_t> data;
};
struct Attachment {
  std::string name, media_type, data;
  uint64_t log_time = 0, create_time = 0;
};

struct ScanResult {
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  std::vector<Message> messages;  // in file order
  std::vector<Attachment> attachments;
  std::map<std::string, std::map<std::string, std::string>> metadata;
  uint32_t chunks = 0;        // complete chunks read
  bool complete = false;      // DataEnd, summary and footer were found intact
  std::string stopped;        // why the scan stopped early ("" if complete)
};

/// Reads the file from the start, record by record, descending into chunks (checking
/// their CRC). Stops quietly at the first incomplete or malformed record (a truncated
/// file): everything before it is returned. Throws McapError if the magic is wrong.
/// If `keep_topic` is given, only messages of channels for which it returns true are kept.
ScanResult scan_file(const std::filesystem::path& path,
                     const std::function<bool(const Channel&)>& keep_topic = nullptr);

}  // namespace aar::recorder::mcap
