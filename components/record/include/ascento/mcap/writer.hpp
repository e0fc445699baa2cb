// MCAP writer: chunked, indexed files with a summary, optionally compressed and split.
//
// File layout written (MCAP spec): Magic, Header, then in the data section every Schema and
// Channel record as soon as it is added (outside chunks, so any later chunk can be decoded on its
// own), Metadata records, and Chunks of Message records each followed by one MessageIndex per
// channel in it; then DataEnd (with the CRC-32 of the whole data section), the summary section
// (Schema, Channel, Statistics, Metadata index, ChunkIndex groups), one SummaryOffset per group,
// Footer and Magic.
//
// Crash safety: a chunk is assembled in memory and written with its message indexes in one go,
// then the stream is flushed to the kernel, so a file cut short by a crash holds every chunk
// completed before it (reader.hpp reads such files by linear scan). Messages still in the open
// chunk are lost; bound that with `chunk_size_bytes` and `chunk_max_duration_ns`.
//
// Threads: a Writer is not thread-safe. A recorder hands payloads from its DDS listener thread to
// one writer thread (a queue of `QueuedMessage`) which calls write(); write() copies the bytes,
// so the caller's buffer can be reused as soon as it returns.
//
// Errors: I/O failures and misuse (unknown channel id, writing after close) throw
// std::runtime_error / std::invalid_argument naming the file and what failed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ascento/mcap/types.hpp"

namespace ascento::mcap {

class ByteWriter;

struct WriterOptions {
  std::string profile;                   // Header.profile: "" for the stack (no ROS profile)
  std::string library = "ascento_mcap";  // Header.library
  Compression compression = Compression::kZstd;
  int compression_level = 1;  // zstd level 1..19 (1: fastest); ignored by lz4 and none
  // A chunk is closed once its uncompressed records reach this size [bytes], > 0.
  std::uint64_t chunk_size_bytes = 1u << 20;
  // ... or once its messages' log times span this long [ns]; 0 = no limit. Bounds the data a
  // crash can lose at low message rates.
  std::uint64_t chunk_max_duration_ns = 0;
  // fdatasync after every chunk: survives power loss too, not only a crash of the process;
  // costs a disk round trip per chunk.
  bool sync_each_chunk = false;
  // Splitting into numbered files `<stem>_<NNN><ext>` (000, 001, ...); 0 = no limit. A file is
  // closed after the chunk that makes it reach split_size_bytes, or before the message whose log
  // time is split_duration_ns or more past the file's first message. Every file repeats all
  // schemas, channels and metadata, so each one is readable on its own.
  std::uint64_t split_size_bytes = 0;
  std::uint64_t split_duration_ns = 0;
};

// A message waiting for the writer thread: what a DDS listener copies out of a sample.
struct QueuedMessage {
  std::uint16_t channel_id = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::vector<std::byte> payload;  // the serialized CDR, encapsulation header included
};

// Per-channel counters, over every file written so far.
struct ChannelCounters {
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;  // payload bytes
};

class Writer {
 public:
  // Creates `path` (or, when splitting, `<stem>_000<ext>` beside it). Throws std::runtime_error
  // if the file cannot be created, std::invalid_argument for bad options.
  explicit Writer(std::filesystem::path path, WriterOptions options = {});
  // Closes (see close()); errors are swallowed here: call close() to see them.
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Registers a schema and returns its id (1, 2, ...). Adding the same (name, encoding, data)
  // again returns the same id.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding,
                           std::span<const std::byte> data);
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view text);
  // Registers a channel and returns its id (0, 1, ...). `schema_id` must be 0 or returned by
  // add_schema (else std::invalid_argument). Topics may repeat (other encoding or schema).
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic,
                            std::string_view message_encoding, const StringMap& metadata = {});
  // Writes a Metadata record (repeated in every split file).
  void add_metadata(std::string_view name, const StringMap& metadata);

  // Appends one message. `sequence`: the publisher's sequence number if known, else the writer
  // counts per channel (0, 1, ...). Log times need not be monotonic (chunks and indexes record
  // their real range). Throws std::invalid_argument for an unknown channel id.
  void write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
             std::span<const std::byte> payload);
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
             std::uint64_t publish_time_ns, std::span<const std::byte> payload);
  void write(const QueuedMessage& m) {
    write(m.channel_id, m.log_time_ns, m.publish_time_ns, m.payload);
  }

  // Closes the open chunk (if any) and flushes the file to the kernel.
  void flush();
  // Finishes the file: last chunk, DataEnd, summary, footer, magic; then closes it. Idempotent.
  void close();

  // Counters by channel id, over all files.
  const std::map<std::uint16_t, ChannelCounters>& counters() const { return counters_; }
  std::uint64_t messages_written() const { return total_messages_; }
  // Every file created so far, in order (the last one is open until close()).
  const std::vector<std::filesystem::path>& files() const { return files_; }
  // Bytes written to the current file so far.
  std::uint64_t file_bytes() const { return file_offset_; }

 private:
  struct ChunkIndexEntry {
    std::uint64_t start_ns, end_ns, offset, length;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
    std::uint64_t index_length, compressed_size, uncompressed_size;
  };
  struct MetadataIndexEntry {
    std::uint64_t offset, length;
    std::string name;
  };

  void open_file();
  void finish_file();
  void finish_file_records();
  void encode_statistics(ByteWriter& w) const;
  void encode_chunk_indexes(ByteWriter& w) const;
  void write_out(std::span<const std::byte> bytes, bool in_data_section = true);
  // A Schema, Channel or Metadata record into the data section (a Metadata one indexed too).
  template <class Record>
  void write_record(const Record& record);
  void close_chunk();
  std::filesystem::path file_path(std::size_t index) const;

  std::filesystem::path path_;
  WriterOptions options_;
  std::FILE* file_ = nullptr;
  bool closed_ = false;
  std::vector<std::filesystem::path> files_;

  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<Metadata> metadata_;
  std::vector<std::uint32_t> next_sequence_;

  // Current file.
  std::uint64_t file_offset_ = 0;
  std::uint32_t data_crc_ = 0;
  std::vector<ChunkIndexEntry> chunk_index_;
  std::vector<MetadataIndexEntry> metadata_index_;
  std::map<std::uint16_t, std::uint64_t> file_channel_counts_;
  std::uint64_t file_messages_ = 0;
  std::uint64_t file_start_ns_ = 0;
  std::uint64_t file_end_ns_ = 0;

  // Open chunk: records, per-channel (log time, offset in records), time range.
  std::vector<std::byte> chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_msg_index_;
  std::uint64_t chunk_start_ns_ = 0;
  std::uint64_t chunk_end_ns_ = 0;
  std::vector<std::byte> scratch_;

  std::map<std::uint16_t, ChannelCounters> counters_;
  std::uint64_t total_messages_ = 0;
};

}  // namespace ascento::mcap
