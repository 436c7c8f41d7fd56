// MCAP (https://mcap.dev/spec), written and read here: the container Foxglove opens natively and
// ROS 2's default bag format. Chunked (zstd, or none), with message indexes after each chunk, a
// summary section (schemas, channels, statistics, chunk/attachment/metadata indexes, summary
// offsets) and every CRC the format has (chunk, attachment, data section, summary).
//
// Crash safety: schemas and channels are written in the data section as they are added (outside
// chunks), and a chunk is closed, written, flushed and synced when it holds `chunk_seconds` of
// messages (log time) or has been open that long (wall time), or holds `chunk_bytes`. A file
// cut short — SIGKILL, a power cut — holds every closed chunk, and McapRead returns what it has
// up to the last whole, CRC-valid record; McapRecover writes that out as a complete file.
//
// Not real-time: the writer allocates and does I/O. Give it a thread of its own (the journal's).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace avt::mcap {

// CRC-32 (ISO-HDLC, zlib's), as MCAP uses; chain by passing the previous value.
uint32_t Crc32(const void* data, size_t size, uint32_t previous = 0);

using StringMap = std::vector<std::pair<std::string, std::string>>;

struct McapOptions {
  std::string profile = "ros2";     // the header's profile (ros2: ros2msg schemas, CDR messages)
  std::string library = "avteleop";
  std::string compression = "zstd"; // "zstd", "lz4" (LZ4 frames) or "" (none)
  int zstd_level = 3;
  int lz4_level = 0;                 // 0: LZ4's fast mode; 3-12: LZ4 HC
  size_t chunk_bytes = 1u << 20;    // a chunk is closed at this many uncompressed bytes ...
  // ... or this much log time, or this long open (wall clock): 0.9 s, so that with a writer that
  // looks every 50 ms (the journal's) no message is more than 1 s older than its chunk on disk
  double chunk_seconds = 0.9;
  bool sync = true;                 // fdatasync after each chunk (a power cut keeps what was synced)
};

class McapWriter {
 public:
  McapWriter() = default;
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Creates the file and writes the magic and header; false with error() set.
  bool Open(const std::filesystem::path& file, const McapOptions& options = {});
  // Schema and channel ids (from 1); written at once into the data section.
  uint16_t AddSchema(const std::string& name, const std::string& encoding, const std::string& data);
  uint16_t AddChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                      const StringMap& metadata = {});
  // A message on `channel`; times in ns; its sequence number the channel's count unless given.
  // Closes the chunk when it is due.
  bool Write(uint16_t channel, uint64_t log_time_ns, uint64_t publish_time_ns, const void* data, size_t size,
             int64_t sequence = -1);
  bool Attach(const std::string& name, const std::string& media_type, const std::string& data, uint64_t log_time_ns,
              uint64_t create_time_ns);
  bool AddMetadata(const std::string& name, const StringMap& metadata);
  // Closes the open chunk if it has been open chunk_seconds of wall time (call now and then from
  // the writing thread when messages may stop coming).
  bool Tick();
  // Closes the open chunk now: written, flushed, synced.
  bool FlushChunk();
  // The last chunk, the data end, the summary, the footer; closes the file. Idempotent.
  bool Close();

  bool is_open() const { return file_ != nullptr; }
  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }
  uint64_t message_count() const { return message_count_; }
  uint64_t bytes_written() const { return offset_; }
  uint64_t uncompressed_bytes() const { return uncompressed_total_; }
  uint32_t chunk_count() const { return static_cast<uint32_t>(chunk_indexes_.size()); }
  const std::filesystem::path& path() const { return path_; }

 private:
  struct ChunkIndex {
    uint64_t start_time, end_time, offset, length, index_length, compressed_size, uncompressed_size;
    std::vector<std::pair<uint16_t, uint64_t>> index_offsets;
  };
  struct Channel {
    uint16_t id, schema_id;
    std::string topic, encoding;
    StringMap metadata;
  };
  struct Schema {
    uint16_t id;
    std::string name, encoding, data;
  };
  // the same record in the data section (as created) and in the summary
  static std::vector<uint8_t> SchemaRecord(const Schema& s);
  static std::vector<uint8_t> ChannelRecord(const Channel& c);
  bool Emit(const std::vector<uint8_t>& bytes);  // to the file, counted in the data section's CRC
  bool Fail(const std::string& what);
  double WallNow() const;

  std::FILE* file_ = nullptr;
  std::filesystem::path path_;
  McapOptions options_;
  std::string error_;
  uint64_t offset_ = 0;
  uint32_t data_crc_ = 0;
  bool closed_ = false;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  // the open chunk
  std::vector<uint8_t> chunk_;
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  double chunk_opened_wall_ = 0.0;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;  // channel: (log time, offset)
  // the summary
  std::vector<ChunkIndex> chunk_indexes_;
  struct AttachmentIndex {
    uint64_t offset, length, log_time, create_time, data_size;
    std::string name, media_type;
  };
  std::vector<AttachmentIndex> attachment_indexes_;
  std::vector<std::pair<uint64_t, uint64_t>> metadata_offsets_;  // offset, length
  std::vector<std::string> metadata_names_;
  std::map<uint16_t, uint64_t> channel_counts_;
  std::map<uint16_t, uint32_t> sequence_;
  uint64_t message_count_ = 0, message_start_ = 0, message_end_ = 0, uncompressed_total_ = 0;
};

struct McapMessage {
  uint16_t channel = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0, publish_time = 0;
  std::vector<uint8_t> data;
};

struct McapContent {
  std::string profile, library;
  std::map<uint16_t, std::pair<std::string, std::pair<std::string, std::string>>> schemas;  // id: name, (encoding, data)
  struct Channel {
    uint16_t schema_id = 0;
    std::string topic, encoding;
    StringMap metadata;
  };
  std::map<uint16_t, Channel> channels;
  std::vector<McapMessage> messages;  // in file order
  struct Attachment {
    std::string name, media_type, data;
    uint64_t log_time = 0, create_time = 0;
  };
  std::vector<Attachment> attachments;
  std::vector<std::pair<std::string, StringMap>> metadata;
  uint32_t chunks = 0;
  bool complete = false;     // the footer and the trailing magic were there
  bool has_summary = false;
  std::string stopped;       // why reading stopped before the end ("" when complete)
  uint64_t valid_bytes = 0;  // the file's prefix that held whole, valid records

  // The channel id of `topic`, 0 when none.
  uint16_t ChannelOf(const std::string& topic) const;
};

// Reads a whole file, record by record: chunks decompressed and their CRC checked, the data
// section's and the summary's CRC checked when the file is complete. A file cut short or
// corrupted gives what came before the first bad record, with `stopped` saying what was wrong
// (at which offset). False (with `error`) only when the file is not MCAP at all or cannot be read.
bool McapRead(const std::filesystem::path& file, McapContent* out, std::string* error);
// The same from memory; `name` stands for the file in messages.
bool McapReadBytes(const uint8_t* data, size_t size, const std::string& name, McapContent* out, std::string* error);

// Writes what `in` holds as a complete file (new chunks, indexes and summary).
bool McapWriteAll(const McapContent& in, const std::filesystem::path& out, std::string* error);

}  // namespace avt::mcap
