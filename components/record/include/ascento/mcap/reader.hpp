// MCAP reader: indexed reading through the summary when a file has a valid one, a linear scan
// otherwise (files cut short by a crash, files written without a summary, damaged summaries).
//
// Damage never throws and never stops the reading of what came before it: every problem found
// is recorded as a Problem (byte offset + what was wrong), the damaged record is skipped when its
// framing is intact (bad CRC, bad compression, unknown channel) and the scan stops at the first
// framing error (a record running past the end of the file: a truncated file). Unknown record
// types (opcodes the specification does not define, or private 0x80-0xFF) are skipped.
//
// Only opening a file that cannot be read at all throws (std::runtime_error naming the path).
// A Reader is single-threaded; message iterators share its state (keep one iterator at a time
// per Reader if problems() must be exact).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ascento/mcap/types.hpp"

namespace ascento::mcap {

struct ReaderOptions {
  // Use the summary (seek via the Footer) when present and valid; false forces a linear scan of
  // every record, which also checks the DataEnd CRC and every chunk up front.
  bool use_summary = true;
};

enum class ReadOrder {
  kLogTime,  // ascending log time; ties in file order (chunks may overlap in time)
  kFile,     // as stored
};

struct ReadFilter {
  ReadOrder order = ReadOrder::kLogTime;
  std::uint64_t start_ns = 0;                                        // inclusive
  std::uint64_t end_ns = std::numeric_limits<std::uint64_t>::max();  // inclusive
  std::vector<std::string> topics;                                   // empty: every topic
};

// One message. `data` (the raw payload, e.g. CDR with its encapsulation header) and the pointers
// stay valid until the iterator's next call to next() or its destruction.
struct MessageView {
  const Channel* channel = nullptr;
  const Schema* schema = nullptr;  // nullptr if the channel has no schema
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::span<const std::byte> data;
  std::uint64_t chunk_offset = 0;  // file offset of the enclosing Chunk (or of the Message record)
};

struct ChannelInfo {
  Channel channel;
  std::string schema_name;      // "" without schema
  std::string schema_encoding;  // "" without schema
  std::uint64_t message_count = 0;
};

// What `ascento info FILE` prints.
struct Info {
  std::string profile;
  std::string library;
  bool summary_used = false;  // false: counts come from reading every message
  std::uint64_t file_size = 0;
  std::uint64_t message_count = 0;
  std::uint64_t start_ns = 0;  // first / last log time (0, 0 without messages)
  std::uint64_t end_ns = 0;
  std::uint64_t chunk_count = 0;
  std::map<std::string, std::uint64_t> chunks_by_compression;  // "" = uncompressed
  std::uint64_t chunk_compressed_bytes = 0;
  std::uint64_t chunk_uncompressed_bytes = 0;
  std::vector<ChannelInfo> channels;  // by channel id
  std::vector<std::string> metadata_names;
  std::vector<Problem> problems;
};

// Human-readable summary of `info`, one item per line, in the spirit of `mcap info`: library,
// profile, message count, time range and duration [s], chunks by compression with sizes, then
// one line per channel (id, topic, messages, rate [Hz] over the file's duration, schema,
// encodings), then every problem.
std::string format_info(const Info& info);

class MessageIterator;

class Reader {
 public:
  // Maps the file read-only. Throws std::runtime_error if it cannot be opened or mapped.
  static Reader open(const std::filesystem::path& path, ReaderOptions options = {});
  // Reads from memory (hand-built files in tests, files received over a network).
  static Reader from_bytes(std::vector<std::byte> bytes, ReaderOptions options = {});

  const std::string& profile() const;
  const std::string& library() const;
  // True when the summary was found, checked and used.
  bool summary_used() const;
  // By id.
  const std::map<std::uint16_t, Schema>& schemas() const;
  const std::map<std::uint16_t, Channel>& channels() const;
  std::vector<Metadata> metadata() const;
  // Damage found so far, in the order found: at open (structure, and every chunk in linear
  // mode), then while messages are read. Empty = nothing wrong seen.
  const std::vector<Problem>& problems() const;
  // Records skipped because their opcode is unknown.
  std::uint64_t unknown_records_skipped() const;

  // Topics, types, counts, time range, compression. Uses the summary's Statistics when present,
  // else reads every message.
  Info info() const;

  // Iterates messages matching `filter`. The iterator keeps the reader's state alive.
  MessageIterator messages(const ReadFilter& filter = {}) const;

  struct Impl;

 private:
  explicit Reader(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<Impl> impl_;
};

class MessageIterator {
 public:
  ~MessageIterator();
  MessageIterator(MessageIterator&&) noexcept;
  MessageIterator& operator=(MessageIterator&&) noexcept;
  // The next message, or nullptr at the end. The pointee is valid until the next call.
  const MessageView* next();

 private:
  friend class Reader;
  struct State;
  explicit MessageIterator(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace ascento::mcap
