#include "ascento/mcap/writer.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <unistd.h>
#include <type_traits>

#include "ascento/mcap/encoding.hpp"

namespace ascento::mcap {
namespace {

std::span<const std::byte> as_bytes(std::string_view s) {
  return std::as_bytes(std::span(s.data(), s.size()));
}

}  // namespace

Writer::Writer(std::filesystem::path path, WriterOptions options)
    : path_(std::move(path)), options_(std::move(options)) {
  if (options_.chunk_size_bytes == 0) {
    throw std::invalid_argument("mcap writer: chunk_size_bytes must be > 0");
  }
  if (options_.compression == Compression::kZstd &&
      (options_.compression_level < 0 || options_.compression_level > 19)) {
    throw std::invalid_argument("mcap writer: zstd compression_level must be in 0..19, got " +
                                std::to_string(options_.compression_level));
  }
  open_file();
}

Writer::~Writer() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; close() reports the error to callers who ask.
  }
}

std::filesystem::path Writer::file_path(std::size_t index) const {
  if (options_.split_size_bytes == 0 && options_.split_duration_ns == 0) return path_;
  char num[16];
  std::snprintf(num, sizeof num, "_%03zu", index);
  std::filesystem::path p = path_;
  p.replace_filename(path_.stem().string() + num + path_.extension().string());
  return p;
}

void Writer::write_out(std::span<const std::byte> bytes, bool in_data_section) {
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    throw std::runtime_error("mcap writer: writing " + files_.back().string() +
                             " failed: " + std::strerror(errno));
  }
  if (in_data_section) data_crc_ = crc32_update(data_crc_, bytes);
  file_offset_ += bytes.size();
}

void Writer::open_file() {
  const auto p = file_path(files_.size());
  file_ = std::fopen(p.c_str(), "wb");
  if (!file_) {
    throw std::runtime_error("mcap writer: cannot create " + p.string() + ": " +
                             std::strerror(errno));
  }
  files_.push_back(p);
  file_offset_ = 0;
  data_crc_ = kCrc32Init;
  chunk_index_.clear();
  metadata_index_.clear();
  file_channel_counts_.clear();
  file_messages_ = 0;
  file_start_ns_ = file_end_ns_ = 0;

  std::vector<std::byte> buf;
  ByteWriter w(buf);
  for (auto b : kMagic) w.u8(b);
  const auto h = w.begin_record(Opcode::kHeader);
  w.str(options_.profile);
  w.str(options_.library);
  w.end_record(h);
  write_out(buf);
  // A split file must stand alone: it repeats everything registered so far.
  for (const auto& s : schemas_) write_record(s);
  for (const auto& c : channels_) write_record(c);
  for (const auto& m : metadata_) write_record(m);
}

namespace {

// One record each, as the MCAP specification lays them out; used in the data section and again
// in the summary.
void encode(ByteWriter& w, const Schema& s) {
  const auto r = w.begin_record(Opcode::kSchema);
  w.u16(s.id);
  w.str(s.name);
  w.str(s.encoding);
  w.u32(static_cast<std::uint32_t>(s.data.size()));
  w.bytes(s.data);
  w.end_record(r);
}

void encode(ByteWriter& w, const Channel& c) {
  const auto r = w.begin_record(Opcode::kChannel);
  w.u16(c.id);
  w.u16(c.schema_id);
  w.str(c.topic);
  w.str(c.message_encoding);
  w.string_map(c.metadata);
  w.end_record(r);
}

void encode(ByteWriter& w, const Metadata& m) {
  const auto r = w.begin_record(Opcode::kMetadata);
  w.str(m.name);
  w.string_map(m.metadata);
  w.end_record(r);
}

}  // namespace

template <class Record>
void Writer::write_record(const Record& record) {
  scratch_.clear();
  ByteWriter w(scratch_);
  encode(w, record);
  if constexpr (std::is_same_v<Record, Metadata>) {
    metadata_index_.push_back({file_offset_, scratch_.size(), record.name});
  }
  write_out(scratch_);
}

std::uint16_t Writer::add_schema(std::string_view name, std::string_view encoding,
                                 std::span<const std::byte> data) {
  if (closed_) throw std::invalid_argument("mcap writer: add_schema after close");
  for (const auto& s : schemas_) {
    if (s.name == name && s.encoding == encoding &&
        std::equal(s.data.begin(), s.data.end(), data.begin(), data.end())) {
      return s.id;
    }
  }
  if (schemas_.size() >= 0xFFFE) throw std::invalid_argument("mcap writer: too many schemas");
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), std::string(name),
           std::string(encoding), std::vector<std::byte>(data.begin(), data.end())};
  if (!file_) open_file();  // open_file writes every schema, this one included
  schemas_.push_back(s);
  write_record(s);
  return s.id;
}

std::uint16_t Writer::add_schema(std::string_view name, std::string_view encoding,
                                 std::string_view text) {
  return add_schema(name, encoding, as_bytes(text));
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, std::string_view topic,
                                  std::string_view message_encoding, const StringMap& metadata) {
  if (closed_) throw std::invalid_argument("mcap writer: add_channel after close");
  if (schema_id > schemas_.size()) {
    throw std::invalid_argument("mcap writer: channel '" + std::string(topic) +
                                "' names schema id " + std::to_string(schema_id) +
                                ", which was not added");
  }
  if (channels_.size() >= 0xFFFF) throw std::invalid_argument("mcap writer: too many channels");
  Channel c{static_cast<std::uint16_t>(channels_.size()), schema_id, std::string(topic),
            std::string(message_encoding), metadata};
  if (!file_) open_file();
  channels_.push_back(c);
  next_sequence_.push_back(0);
  counters_[c.id];
  write_record(c);
  return c.id;
}

void Writer::add_metadata(std::string_view name, const StringMap& metadata) {
  if (closed_) throw std::invalid_argument("mcap writer: add_metadata after close");
  if (!file_) open_file();
  metadata_.push_back({std::string(name), metadata});
  write_record(metadata_.back());
}

void Writer::write(std::uint16_t channel_id, std::uint64_t log_time_ns,
                   std::uint64_t publish_time_ns, std::span<const std::byte> payload) {
  const std::uint32_t seq = channel_id < next_sequence_.size() ? next_sequence_[channel_id] : 0;
  write(channel_id, seq, log_time_ns, publish_time_ns, payload);
}

void Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                   std::uint64_t publish_time_ns, std::span<const std::byte> payload) {
  if (closed_) throw std::invalid_argument("mcap writer: write after close");
  if (channel_id >= channels_.size()) {
    throw std::invalid_argument("mcap writer: write to unknown channel id " +
                                std::to_string(channel_id));
  }
  if (file_ && options_.split_duration_ns > 0 && file_messages_ > 0 &&
      log_time_ns >= file_start_ns_ && log_time_ns - file_start_ns_ >= options_.split_duration_ns) {
    finish_file();
  }
  if (!file_) open_file();
  if (!chunk_.empty() && options_.chunk_max_duration_ns > 0 &&
      std::max(chunk_end_ns_, log_time_ns) - std::min(chunk_start_ns_, log_time_ns) >=
          options_.chunk_max_duration_ns) {
    close_chunk();
  }
  if (!file_) open_file();  // close_chunk may have split by size

  const bool first_in_chunk = chunk_msg_index_.empty();
  chunk_msg_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  ByteWriter w(chunk_);
  w.u8(static_cast<std::uint8_t>(Opcode::kMessage));
  w.u64(2 + 4 + 8 + 8 + payload.size());
  w.u16(channel_id);
  w.u32(sequence);
  w.u64(log_time_ns);
  w.u64(publish_time_ns);
  w.bytes(payload);
  if (first_in_chunk) {
    chunk_start_ns_ = chunk_end_ns_ = log_time_ns;
  } else {
    chunk_start_ns_ = std::min(chunk_start_ns_, log_time_ns);
    chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
  }
  if (file_messages_ == 0) {
    file_start_ns_ = file_end_ns_ = log_time_ns;
  } else {
    file_start_ns_ = std::min(file_start_ns_, log_time_ns);
    file_end_ns_ = std::max(file_end_ns_, log_time_ns);
  }
  ++file_messages_;
  ++file_channel_counts_[channel_id];
  auto& c = counters_[channel_id];
  ++c.messages;
  c.bytes += payload.size();
  ++total_messages_;
  next_sequence_[channel_id] = sequence + 1;

  if (chunk_.size() >= options_.chunk_size_bytes) close_chunk();
}

void Writer::close_chunk() {
  if (chunk_.empty() || !file_) return;
  const std::uint32_t crc = crc32(chunk_);
  const char* comp = compression_name(options_.compression);
  std::vector<std::byte> packed;
  std::span<const std::byte> records = chunk_;
  if (options_.compression != Compression::kNone) {
    packed = compress(options_.compression, chunk_, options_.compression_level);
    records = packed;
  }

  // Chunk record, then its message indexes, assembled first and written in one piece.
  scratch_.clear();
  ByteWriter w(scratch_);
  const auto r = w.begin_record(Opcode::kChunk);
  w.u64(chunk_start_ns_);
  w.u64(chunk_end_ns_);
  w.u64(chunk_.size());
  w.u32(crc);
  w.str(comp);
  w.u64(records.size());
  w.bytes(records);
  w.end_record(r);
  ChunkIndexEntry e{chunk_start_ns_, chunk_end_ns_, file_offset_, scratch_.size(), {}, 0,
                    records.size(),  chunk_.size()};
  for (const auto& [channel, entries] : chunk_msg_index_) {
    e.index_offsets[channel] = file_offset_ + scratch_.size();
    const auto mi = w.begin_record(Opcode::kMessageIndex);
    w.u16(channel);
    w.u32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      w.u64(t);
      w.u64(off);
    }
    w.end_record(mi);
  }
  e.index_length = scratch_.size() - e.length;
  write_out(scratch_);
  chunk_index_.push_back(std::move(e));
  chunk_.clear();
  chunk_msg_index_.clear();
  // Hand the chunk to the kernel now: a crash of this process then loses nothing written so far.
  if (std::fflush(file_) != 0) {
    throw std::runtime_error("mcap writer: flushing " + files_.back().string() +
                             " failed: " + std::strerror(errno));
  }
  if (options_.sync_each_chunk && ::fdatasync(::fileno(file_)) != 0) {
    throw std::runtime_error("mcap writer: syncing " + files_.back().string() +
                             " failed: " + std::strerror(errno));
  }
  if (options_.split_size_bytes > 0 && file_offset_ >= options_.split_size_bytes) finish_file();
}

void Writer::flush() {
  if (!file_) return;
  close_chunk();
  if (file_ && std::fflush(file_) != 0) {
    throw std::runtime_error("mcap writer: flushing " + files_.back().string() +
                             " failed: " + std::strerror(errno));
  }
}

void Writer::finish_file() {
  if (!file_) return;
  try {
    finish_file_records();
  } catch (...) {
    // The file is lost either way; do not leak the handle or retry on destruction.
    std::fclose(file_);
    file_ = nullptr;
    throw;
  }
  const bool ok = std::fflush(file_) == 0;
  const bool closed_ok = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok || !closed_ok) {
    throw std::runtime_error("mcap writer: closing " + files_.back().string() + " failed");
  }
}

void Writer::encode_statistics(ByteWriter& w) const {
  const auto r = w.begin_record(Opcode::kStatistics);
  w.u64(file_messages_);
  w.u16(static_cast<std::uint16_t>(schemas_.size()));
  w.u32(static_cast<std::uint32_t>(channels_.size()));
  w.u32(0);  // attachments
  w.u32(static_cast<std::uint32_t>(metadata_.size()));
  w.u32(static_cast<std::uint32_t>(chunk_index_.size()));
  w.u64(file_start_ns_);
  w.u64(file_end_ns_);
  const std::size_t at = w.buffer().size();
  w.u32(0);
  for (const auto& [channel, n] : file_channel_counts_) {
    w.u16(channel);
    w.u64(n);
  }
  const auto len = static_cast<std::uint32_t>(w.buffer().size() - at - 4);
  for (int i = 0; i < 4; ++i) w.buffer()[at + i] = static_cast<std::byte>(len >> (8 * i));
  w.end_record(r);
}

void Writer::encode_chunk_indexes(ByteWriter& w) const {
  for (const auto& e : chunk_index_) {
    const auto r = w.begin_record(Opcode::kChunkIndex);
    w.u64(e.start_ns);
    w.u64(e.end_ns);
    w.u64(e.offset);
    w.u64(e.length);
    w.u32(static_cast<std::uint32_t>(e.index_offsets.size() * 10));
    for (const auto& [channel, off] : e.index_offsets) {
      w.u16(channel);
      w.u64(off);
    }
    w.u64(e.index_length);
    w.str(compression_name(options_.compression));
    w.u64(e.compressed_size);
    w.u64(e.uncompressed_size);
    w.end_record(r);
  }
}

void Writer::finish_file_records() {
  // close_chunk may split (and so re-enter here) only when the file is large: prevent it.
  const auto split = options_.split_size_bytes;
  options_.split_size_bytes = 0;
  close_chunk();
  options_.split_size_bytes = split;

  std::vector<std::byte> buf;
  ByteWriter w(buf);
  const auto de = w.begin_record(Opcode::kDataEnd);
  w.u32(crc32_final(data_crc_));
  w.end_record(de);
  write_out(buf, false);
  buf.clear();

  const std::uint64_t summary_start = file_offset_;
  struct Group {
    Opcode op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](Opcode op, auto&& body) {
    const std::size_t begin = buf.size();
    body();
    if (buf.size() > begin) groups.push_back({op, summary_start + begin, buf.size() - begin});
  };
  group(Opcode::kSchema, [&] {
    for (const auto& s : schemas_) encode(w, s);
  });
  group(Opcode::kChannel, [&] {
    for (const auto& c : channels_) encode(w, c);
  });
  group(Opcode::kStatistics, [&] { encode_statistics(w); });
  group(Opcode::kMetadataIndex, [&] {
    for (const auto& m : metadata_index_) {
      const auto r = w.begin_record(Opcode::kMetadataIndex);
      w.u64(m.offset);
      w.u64(m.length);
      w.str(m.name);
      w.end_record(r);
    }
  });
  group(Opcode::kChunkIndex, [&] { encode_chunk_indexes(w); });
  const std::uint64_t summary_offset_start = summary_start + buf.size();
  for (const auto& g : groups) {
    const auto r = w.begin_record(Opcode::kSummaryOffset);
    w.u8(static_cast<std::uint8_t>(g.op));
    w.u64(g.start);
    w.u64(g.length);
    w.end_record(r);
  }
  // Footer; its CRC covers the summary sections and the footer up to summary_crc.
  w.u8(static_cast<std::uint8_t>(Opcode::kFooter));
  w.u64(kFooterContentBytes);
  w.u64(summary_start);
  w.u64(summary_offset_start);
  w.u32(crc32(buf));
  for (auto b : kMagic) w.u8(b);
  write_out(buf, false);
}

void Writer::close() {
  if (closed_) return;
  closed_ = true;
  finish_file();
}

}  // namespace ascento::mcap
