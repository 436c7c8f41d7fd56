#include "avt/mcap/mcap.h"

#include <fcntl.h>
#include <unistd.h>
#include <lz4frame.h>
#include <zstd.h>

#include <array>
#include <bit>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>

#include "bytes.h"

static_assert(std::endian::native == std::endian::little, "MCAP and CDR are written little-endian as in memory");

namespace avt::mcap {

using detail::Bytes;
using detail::Reader;
using detail::Record;

namespace {

constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kAttachment = 0x09, kAttachmentIndex = 0x0A, kStatistics = 0x0B,
  kMetadata = 0x0C, kMetadataIndex = 0x0D, kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};

std::array<uint32_t, 256> MakeTable() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}

void PutMap(Bytes* b, const StringMap& map) {
  Bytes m;
  for (const auto& [k, v] : map) {
    m.Str(k);
    m.Str(v);
  }
  b->U32(static_cast<uint32_t>(m.size()));
  b->Raw(m.b.data(), m.size());
}

StringMap GetMap(Reader* r) {
  StringMap out;
  const uint32_t n = r->U32();
  if (!r->ok() || r->left() < n) {
    r->Fail();
    return out;
  }
  Reader m(r->here(), n);
  r->Skip(n);
  while (m.ok() && m.left() > 0) {
    std::string k = m.Str();
    std::string v = m.Str();
    if (m.ok()) out.emplace_back(std::move(k), std::move(v));
  }
  if (!m.ok()) r->Fail();
  return out;
}

}  // namespace

std::vector<uint8_t> McapWriter::SchemaRecord(const Schema& s) {
  Bytes b;
  b.U16(s.id);
  b.Str(s.name);
  b.Str(s.encoding);
  b.Str(s.data);  // u32-prefixed bytes
  return Record(kSchema, b);
}

std::vector<uint8_t> McapWriter::ChannelRecord(const Channel& c) {
  Bytes b;
  b.U16(c.id);
  b.U16(c.schema_id);
  b.Str(c.topic);
  b.Str(c.encoding);
  PutMap(&b, c.metadata);
  return Record(kChannel, b);
}

uint32_t Crc32(const void* data, size_t size, uint32_t previous) {
  static const std::array<uint32_t, 256> table = MakeTable();
  uint32_t c = previous ^ 0xFFFFFFFFu;
  const auto* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < size; ++i) c = table[(c ^ p[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// ---------------------------------------------------------------------------------------------
// Writer

McapWriter::~McapWriter() { Close(); }

double McapWriter::WallNow() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool McapWriter::Fail(const std::string& what) {
  if (error_.empty()) error_ = path_.string() + ": " + what;
  return false;
}

bool McapWriter::Emit(const std::vector<uint8_t>& bytes) {
  if (!file_ || failed()) return false;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    return Fail(std::string("write failed: ") + std::strerror(errno));
  }
  data_crc_ = Crc32(bytes.data(), bytes.size(), data_crc_);
  offset_ += bytes.size();
  return true;
}

bool McapWriter::Open(const std::filesystem::path& file, const McapOptions& options) {
  path_ = file;
  options_ = options;
  if (options_.compression != "zstd" && options_.compression != "lz4" && !options_.compression.empty()) {
    return Fail("compression '" + options_.compression + "' is not supported (zstd, lz4 or none)");
  }
  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  file_ = std::fopen(file.c_str(), "wb");
  if (!file_) return Fail(std::string("cannot create: ") + std::strerror(errno));
  Bytes h;
  h.Str(options_.profile);
  h.Str(options_.library);
  std::vector<uint8_t> start(kMagic, kMagic + 8);
  const auto header = Record(kHeader, h);
  start.insert(start.end(), header.begin(), header.end());
  if (!Emit(start)) return false;
  if (std::fflush(file_) != 0) return Fail(std::string("write failed: ") + std::strerror(errno));
  return true;
}

uint16_t McapWriter::AddSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  Schema s{static_cast<uint16_t>(schemas_.size() + 1), name, encoding, data};
  Emit(SchemaRecord(s));
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

uint16_t McapWriter::AddChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                const StringMap& metadata) {
  Channel c{static_cast<uint16_t>(channels_.size() + 1), schema_id, topic, message_encoding, metadata};
  Emit(ChannelRecord(c));
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

bool McapWriter::Write(uint16_t channel, uint64_t log_time_ns, uint64_t publish_time_ns, const void* data, size_t size,
                       int64_t sequence_in) {
  if (!file_ || failed() || closed_) return false;
  if (chunk_.empty()) {
    chunk_start_ = log_time_ns;
    chunk_end_ = log_time_ns;
    chunk_opened_wall_ = WallNow();
  }
  uint32_t sequence = sequence_[channel]++;
  if (sequence_in >= 0) sequence = static_cast<uint32_t>(sequence_in);
  chunk_index_[channel].emplace_back(log_time_ns, chunk_.size());
  Bytes m;
  m.U8(kMessage);
  m.U64(2 + 4 + 8 + 8 + size);
  m.U16(channel);
  m.U32(sequence);
  m.U64(log_time_ns);
  m.U64(publish_time_ns);
  m.Raw(data, size);
  chunk_.insert(chunk_.end(), m.b.begin(), m.b.end());
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  if (message_count_ == 0 || log_time_ns < message_start_) message_start_ = log_time_ns;
  if (message_count_ == 0 || log_time_ns > message_end_) message_end_ = log_time_ns;
  ++message_count_;
  ++channel_counts_[channel];
  if (chunk_.size() >= options_.chunk_bytes ||
      static_cast<double>(chunk_end_ - chunk_start_) * 1e-9 >= options_.chunk_seconds) {
    return FlushChunk();
  }
  return Tick();
}

bool McapWriter::Tick() {
  if (!chunk_.empty() && WallNow() - chunk_opened_wall_ >= options_.chunk_seconds) return FlushChunk();
  return !failed();
}

bool McapWriter::FlushChunk() {
  if (!file_ || failed()) return false;
  if (chunk_.empty()) return true;
  const uint32_t crc = Crc32(chunk_.data(), chunk_.size());
  std::vector<uint8_t> compressed;
  const std::vector<uint8_t>* records = &chunk_;
  if (options_.compression == "zstd") {
    compressed.resize(ZSTD_compressBound(chunk_.size()));
    const size_t n = ZSTD_compress(compressed.data(), compressed.size(), chunk_.data(), chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n)) return Fail(std::string("zstd: ") + ZSTD_getErrorName(n));
    compressed.resize(n);
    records = &compressed;
  } else if (options_.compression == "lz4") {
    LZ4F_preferences_t prefs{};
    prefs.frameInfo.contentSize = chunk_.size();
    prefs.compressionLevel = options_.lz4_level;
    compressed.resize(LZ4F_compressFrameBound(chunk_.size(), &prefs));
    const size_t n = LZ4F_compressFrame(compressed.data(), compressed.size(), chunk_.data(), chunk_.size(), &prefs);
    if (LZ4F_isError(n)) return Fail(std::string("lz4: ") + LZ4F_getErrorName(n));
    compressed.resize(n);
    records = &compressed;
  }
  Bytes c;
  c.U64(chunk_start_);
  c.U64(chunk_end_);
  c.U64(chunk_.size());
  c.U32(crc);
  c.Str(options_.compression);
  c.U64(records->size());
  c.Raw(records->data(), records->size());
  ChunkIndex index{};
  index.start_time = chunk_start_;
  index.end_time = chunk_end_;
  index.offset = offset_;
  index.compressed_size = records->size();
  index.uncompressed_size = chunk_.size();
  const auto chunk_record = Record(kChunk, c);
  index.length = chunk_record.size();
  if (!Emit(chunk_record)) return false;
  const uint64_t indexes_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    Bytes mi;
    mi.U16(channel);
    mi.U32(static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, at] : entries) {
      mi.U64(t);
      mi.U64(at);
    }
    index.index_offsets.emplace_back(channel, offset_);
    if (!Emit(Record(kMessageIndex, mi))) return false;
  }
  index.index_length = offset_ - indexes_start;
  chunk_indexes_.push_back(std::move(index));
  uncompressed_total_ += chunk_.size();
  chunk_.clear();
  chunk_index_.clear();
  if (std::fflush(file_) != 0) return Fail(std::string("write failed: ") + std::strerror(errno));
  if (options_.sync && ::fdatasync(fileno(file_)) != 0 && errno != EINVAL && errno != EROFS) {
    return Fail(std::string("sync failed: ") + std::strerror(errno));
  }
  return true;
}

bool McapWriter::Attach(const std::string& name, const std::string& media_type, const std::string& data,
                        uint64_t log_time_ns, uint64_t create_time_ns) {
  if (!file_ || failed() || closed_) return false;
  Bytes a;
  a.U64(log_time_ns);
  a.U64(create_time_ns);
  a.Str(name);
  a.Str(media_type);
  a.U64(data.size());
  a.Raw(data.data(), data.size());
  a.U32(Crc32(a.b.data(), a.size()));
  const auto record = Record(kAttachment, a);
  attachment_indexes_.push_back({offset_, record.size(), log_time_ns, create_time_ns, data.size(), name, media_type});
  return Emit(record);
}

bool McapWriter::AddMetadata(const std::string& name, const StringMap& metadata) {
  if (!file_ || failed() || closed_) return false;
  Bytes m;
  m.Str(name);
  PutMap(&m, metadata);
  const auto record = Record(kMetadata, m);
  metadata_offsets_.emplace_back(offset_, record.size());
  metadata_names_.push_back(name);
  return Emit(record);
}

bool McapWriter::Close() {
  if (!file_ || closed_) return !failed();
  closed_ = true;
  bool ok = FlushChunk();
  if (ok) {
    Bytes de;
    de.U32(data_crc_);
    ok = Emit(Record(kDataEnd, de));
  }
  if (ok) {
    // the summary: groups of records, each group's place in the summary offsets
    const uint64_t summary_start = offset_;
    uint32_t summary_crc = 0;
    std::vector<std::array<uint64_t, 3>> groups;  // opcode, start, length
    auto group = [&](uint8_t opcode, const std::vector<std::vector<uint8_t>>& records) {
      if (records.empty() || !ok) return;
      const uint64_t start = offset_;
      for (const auto& r : records) {
        ok = ok && Emit(r);
        summary_crc = Crc32(r.data(), r.size(), summary_crc);
      }
      groups.push_back({opcode, start, offset_ - start});
    };
    std::vector<std::vector<uint8_t>> records;
    for (const auto& s : schemas_) records.push_back(SchemaRecord(s));
    group(kSchema, records);
    records.clear();
    for (const auto& c : channels_) records.push_back(ChannelRecord(c));
    group(kChannel, records);
    records.clear();
    {
      Bytes st;
      st.U64(message_count_);
      st.U16(static_cast<uint16_t>(schemas_.size()));
      st.U32(static_cast<uint32_t>(channels_.size()));
      st.U32(static_cast<uint32_t>(attachment_indexes_.size()));
      st.U32(static_cast<uint32_t>(metadata_offsets_.size()));
      st.U32(static_cast<uint32_t>(chunk_indexes_.size()));
      st.U64(message_start_);
      st.U64(message_end_);
      Bytes counts;
      for (const auto& [channel, n] : channel_counts_) {
        counts.U16(channel);
        counts.U64(n);
      }
      st.U32(static_cast<uint32_t>(counts.size()));
      st.Raw(counts.b.data(), counts.size());
      records.push_back(Record(kStatistics, st));
    }
    group(kStatistics, records);
    records.clear();
    for (const auto& ci : chunk_indexes_) {
      Bytes b;
      b.U64(ci.start_time);
      b.U64(ci.end_time);
      b.U64(ci.offset);
      b.U64(ci.length);
      Bytes offsets;
      for (const auto& [channel, at] : ci.index_offsets) {
        offsets.U16(channel);
        offsets.U64(at);
      }
      b.U32(static_cast<uint32_t>(offsets.size()));
      b.Raw(offsets.b.data(), offsets.size());
      b.U64(ci.index_length);
      b.Str(options_.compression);
      b.U64(ci.compressed_size);
      b.U64(ci.uncompressed_size);
      records.push_back(Record(kChunkIndex, b));
    }
    group(kChunkIndex, records);
    records.clear();
    for (const auto& ai : attachment_indexes_) {
      Bytes b;
      b.U64(ai.offset);
      b.U64(ai.length);
      b.U64(ai.log_time);
      b.U64(ai.create_time);
      b.U64(ai.data_size);
      b.Str(ai.name);
      b.Str(ai.media_type);
      records.push_back(Record(kAttachmentIndex, b));
    }
    group(kAttachmentIndex, records);
    records.clear();
    for (size_t i = 0; i < metadata_offsets_.size(); ++i) {
      Bytes b;
      b.U64(metadata_offsets_[i].first);
      b.U64(metadata_offsets_[i].second);
      b.Str(metadata_names_[i]);
      records.push_back(Record(kMetadataIndex, b));
    }
    group(kMetadataIndex, records);
    const uint64_t summary_offset_start = offset_;
    for (const auto& g : groups) {
      Bytes b;
      b.U8(static_cast<uint8_t>(g[0]));
      b.U64(g[1]);
      b.U64(g[2]);
      const auto r = Record(kSummaryOffset, b);
      ok = ok && Emit(r);
      summary_crc = Crc32(r.data(), r.size(), summary_crc);
    }
    // the footer: its CRC runs from the summary's start through summary_offset_start
    Bytes f;
    f.U8(kFooter);
    f.U64(8 + 8 + 4);
    f.U64(groups.empty() ? 0 : summary_start);
    f.U64(groups.empty() ? 0 : summary_offset_start);
    summary_crc = Crc32(f.b.data(), f.size(), summary_crc);
    f.U32(summary_crc);
    std::vector<uint8_t> footer = std::move(f.b);
    footer.insert(footer.end(), kMagic, kMagic + 8);
    ok = ok && Emit(footer);
  }
  if (std::fflush(file_) != 0) ok = Fail(std::string("write failed: ") + std::strerror(errno));
  if (options_.sync && ::fdatasync(fileno(file_)) != 0 && errno != EINVAL && errno != EROFS) {
    ok = Fail(std::string("sync failed: ") + std::strerror(errno));
  }
  if (std::fclose(file_) != 0) ok = Fail(std::string("close failed: ") + std::strerror(errno));
  file_ = nullptr;
  return ok && !failed();
}

// ---------------------------------------------------------------------------------------------
// Reader

uint16_t McapContent::ChannelOf(const std::string& topic) const {
  for (const auto& [id, c] : channels) {
    if (c.topic == topic) return id;
  }
  return 0;
}

namespace {

constexpr uint64_t kMaxChunkBytes = 64ull << 20;  // 64 MiB uncompressed

// An LZ4 frame of n bytes that must give exactly `size` bytes: false for anything else (a frame
// cut short, garbage, more or less output, bytes left over)
bool Lz4Decompress(const uint8_t* in, uint64_t n, uint64_t size, std::vector<uint8_t>* out) {
  LZ4F_dctx* dctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION))) return false;
  out->resize(size);
  size_t in_at = 0, out_at = 0;
  bool ok = true, done = false;
  while (ok && !done) {
    size_t in_left = n - in_at, out_left = size - out_at;
    const size_t hint = LZ4F_decompress(dctx, out->data() + out_at, &out_left, in + in_at, &in_left, nullptr);
    in_at += in_left;
    out_at += out_left;
    if (LZ4F_isError(hint)) {
      ok = false;
    } else if (hint == 0) {
      done = true;  // the frame's end
    } else if (in_left == 0 && out_left == 0) {
      ok = false;   // no progress: cut short, or the output is full before the frame ends
    }
  }
  LZ4F_freeDecompressionContext(dctx);
  return ok && in_at == n && out_at == size;
}

// The records of a chunk (or of the data section) into `out`; false with `why` at the first bad one.
// What the data end and the footer say, for the checks of a complete file
struct SectionEnd {
  bool footer = false;
  uint32_t data_crc = 0, summary_crc = 0;
  uint64_t data_end_at = 0, summary_start = 0, footer_at = 0;
};

// The records of the data section (`end` set) or of a chunk (`end` null: no chunk, data end or
// footer may be in it) into `out`; false with `why` at the first bad one. `base_offset`: where
// `data` is in the file, for messages.
bool ReadRecords(const uint8_t* data, size_t size, uint64_t base_offset, McapContent* out, SectionEnd* end,
                 std::string* why, size_t* consumed) {
  const bool in_chunk = end == nullptr;
  size_t at = 0;
  auto where = [&](size_t p) { return " at byte " + std::to_string(base_offset + p); };
  while (at < size) {
    if (size - at < 9) {
      *why = "a record cut short" + where(at);
      break;
    }
    const uint8_t op = data[at];
    uint64_t length;
    std::memcpy(&length, data + at + 1, 8);
    if (length > size - at - 9) {
      *why = "a record cut short (opcode " + std::to_string(op) + ", " + std::to_string(length) + " bytes)" + where(at);
      break;
    }
    Reader r(data + at + 9, static_cast<size_t>(length));
    bool record_ok = true;
    switch (op) {
      case kHeader: {
        out->profile = r.Str();
        out->library = r.Str();
        record_ok = r.ok();
        break;
      }
      case kSchema: {
        const uint16_t id = r.U16();
        std::string name = r.Str(), encoding = r.Str(), body = r.Str();
        record_ok = r.ok() && id != 0;
        if (record_ok) out->schemas[id] = {name, {encoding, body}};
        break;
      }
      case kChannel: {
        const uint16_t id = r.U16();
        McapContent::Channel c;
        c.schema_id = r.U16();
        c.topic = r.Str();
        c.encoding = r.Str();
        c.metadata = GetMap(&r);
        record_ok = r.ok();
        if (record_ok) out->channels[id] = std::move(c);
        break;
      }
      case kMessage: {
        McapMessage m;
        m.channel = r.U16();
        m.sequence = r.U32();
        m.log_time = r.U64();
        m.publish_time = r.U64();
        record_ok = r.ok() && out->channels.count(m.channel);
        if (record_ok) {
          m.data.assign(r.here(), r.here() + r.left());
          out->messages.push_back(std::move(m));
        } else if (r.ok()) {
          *why = "a message on channel " + std::to_string(m.channel) + " that no channel record announced" + where(at);
          *consumed = at;
          return false;
        }
        break;
      }
      case kChunk: {
        if (in_chunk) { record_ok = false; break; }
        r.U64();
        r.U64();
        const uint64_t uncompressed_size = r.U64();
        const uint32_t crc = r.U32();
        const std::string compression = r.Str();
        const uint64_t n = r.U64();
        if (!r.ok() || n > r.left()) { record_ok = false; break; }
        std::vector<uint8_t> plain;
        // what a chunk may say it holds before anything is allocated for it: at most kMaxChunkBytes
        // (ours: 1 MiB and one message past it), for zstd what its frame header says too, for LZ4
        // no more than the format can expand (255:1). A 4 GiB claim in 60 bytes (the fuzzer,
        // 2026-12-20) was allocated and zeroed before this.
        if (!compression.empty() && uncompressed_size > kMaxChunkBytes) {
          *why = "a chunk that says it holds " + std::to_string(uncompressed_size) + " bytes (this reader: at most " +
                 std::to_string(kMaxChunkBytes) + ")" + where(at);
          *consumed = at;
          return false;
        }
        if (compression.empty()) {
          plain.assign(r.here(), r.here() + n);
        } else if (compression == "zstd") {
          const unsigned long long framed = ZSTD_getFrameContentSize(r.here(), n);
          bool ok = framed == uncompressed_size;
          if (ok) {
            plain.resize(uncompressed_size);
            const size_t got = ZSTD_decompress(plain.data(), plain.size(), r.here(), n);
            ok = !ZSTD_isError(got) && got == uncompressed_size;
          }
          if (!ok) {
            *why = "a chunk that does not decompress" + where(at);
            *consumed = at;
            return false;
          }
        } else if (compression == "lz4") {
          if (uncompressed_size > 255 * n + 64 || !Lz4Decompress(r.here(), n, uncompressed_size, &plain)) {
            *why = "a chunk that does not decompress" + where(at);
            *consumed = at;
            return false;
          }
        } else {
          *why = "a chunk compressed with '" + compression + "' (this reader: zstd, lz4 or none)" + where(at);
          *consumed = at;
          return false;
        }
        if (plain.size() != uncompressed_size || (crc != 0 && Crc32(plain.data(), plain.size()) != crc)) {
          *why = "a chunk whose CRC does not match" + where(at);
          *consumed = at;
          return false;
        }
        std::string inner_why;
        size_t inner_consumed = 0;
        // the chunk's records go straight into `out` (they refer to its channels)
        if (!ReadRecords(plain.data(), plain.size(), 0, out, nullptr, &inner_why, &inner_consumed) || !inner_why.empty()) {
          *why = "inside the chunk" + where(at) + ": " + inner_why;
          *consumed = at;
          return false;
        }
        ++out->chunks;
        break;
      }
      case kAttachment: {
        McapContent::Attachment a;
        a.log_time = r.U64();
        a.create_time = r.U64();
        a.name = r.Str();
        a.media_type = r.Str();
        const uint64_t n = r.U64();
        if (!r.ok() || n > r.left()) { record_ok = false; break; }
        a.data.assign(reinterpret_cast<const char*>(r.here()), n);
        r.Skip(n);
        const size_t covered = static_cast<size_t>(r.here() - (data + at + 9));
        const uint32_t crc = r.U32();
        record_ok = r.ok();
        if (record_ok && crc != 0 && Crc32(data + at + 9, covered) != crc) {
          *why = "an attachment ('" + a.name + "') whose CRC does not match" + where(at);
          *consumed = at;
          return false;
        }
        if (record_ok) out->attachments.push_back(std::move(a));
        break;
      }
      case kMetadata: {
        std::string name = r.Str();
        StringMap map = GetMap(&r);
        record_ok = r.ok();
        if (record_ok) out->metadata.emplace_back(std::move(name), std::move(map));
        break;
      }
      case kDataEnd:
        if (in_chunk) { record_ok = false; break; }
        end->data_crc = r.U32();
        end->data_end_at = base_offset + at;
        record_ok = r.ok();
        break;
      case kFooter:
        if (in_chunk) { record_ok = false; break; }
        end->summary_start = r.U64();
        r.U64();  // summary_offset_start: this reader reads the summary's records in sequence
        end->summary_crc = r.U32();
        end->footer_at = base_offset + at;
        record_ok = r.ok();
        end->footer = record_ok;
        break;
      default:
        break;  // message indexes, the summary's records, and opcodes this reader does not know
    }
    if (!record_ok) {
      *why = "a malformed record (opcode " + std::to_string(op) + ")" + where(at);
      break;
    }
    at += 9 + static_cast<size_t>(length);
    if (end && end->footer) break;
  }
  *consumed = at;
  return true;
}

}  // namespace

bool McapRead(const std::filesystem::path& file, McapContent* out, std::string* error) {
  *out = McapContent{};
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    *error = file.string() + ": cannot open";
    return false;
  }
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return McapReadBytes(bytes.data(), bytes.size(), file.string(), out, error);
}

bool McapReadBytes(const uint8_t* data, size_t size, const std::string& name, McapContent* out, std::string* error) {
  *out = McapContent{};
  if (size < 8 || std::memcmp(data, kMagic, 8) != 0) {
    *error = name + ": not an MCAP file (no magic at its start)";
    return false;
  }
  std::string why;
  size_t consumed = 0;
  SectionEnd e;
  ReadRecords(data + 8, size - 8, 8, out, &e, &why, &consumed);
  out->valid_bytes = 8 + consumed;
  if (e.footer) {
    const size_t end = 8 + consumed;
    if (size - end < 8 || std::memcmp(data + end, kMagic, 8) != 0) {
      why = "no magic after the footer";
    } else if (e.data_end_at && e.data_crc != 0 && Crc32(data, e.data_end_at) != e.data_crc) {
      why = "the data section's CRC does not match";
    } else if (e.summary_start && (e.summary_start < 8 || e.summary_start > e.footer_at)) {
      // (found by fuzz_mcap: a footer pointing past itself made the CRC read beyond the file)
      why = "the footer's summary start (" + std::to_string(e.summary_start) + ") is not inside the file";
    } else if (e.summary_start && e.summary_crc != 0 &&
               Crc32(data + e.summary_start, e.footer_at + 9 + 16 - e.summary_start) != e.summary_crc) {
      why = "the summary's CRC does not match";
    } else {
      out->complete = true;
      out->has_summary = e.summary_start != 0;
      out->valid_bytes = end + 8;
    }
  } else if (why.empty()) {
    why = "the file ends without a footer";
  }
  out->stopped = out->complete ? "" : why;
  return true;
}

bool McapWriteAll(const McapContent& in, const std::filesystem::path& out, std::string* error) {
  McapWriter w;
  McapOptions o;
  o.profile = in.profile;
  o.library = in.library.empty() ? "avteleop" : in.library;
  o.chunk_seconds = 1e9;  // chunks by size only: the messages' times are not the wall's
  if (!w.Open(out, o)) {
    *error = w.error();
    return false;
  }
  std::map<uint16_t, uint16_t> schema_ids, channel_ids;
  for (const auto& [id, s] : in.schemas) schema_ids[id] = w.AddSchema(s.first, s.second.first, s.second.second);
  for (const auto& [id, c] : in.channels) {
    channel_ids[id] = w.AddChannel(c.schema_id ? schema_ids[c.schema_id] : 0, c.topic, c.encoding, c.metadata);
  }
  for (const auto& [name, map] : in.metadata) w.AddMetadata(name, map);
  for (const auto& a : in.attachments) w.Attach(a.name, a.media_type, a.data, a.log_time, a.create_time);
  for (const auto& m : in.messages) w.Write(channel_ids[m.channel], m.log_time, m.publish_time, m.data.data(), m.data.size(), m.sequence);
  if (!w.Close()) {
    *error = w.error();
    return false;
  }
  return true;
}

}  // namespace avt::mcap
