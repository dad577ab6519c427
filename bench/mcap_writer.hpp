#pragma once
// An MCAP file (https://mcap.dev/spec, major version 0) written in memory: the recording format
// Foxglove, Lichtblick and PlotJuggler open. Written from the specification:
//
//   <Magic><Header>
//   <Metadata>... <Schema>... <Channel>...          (the data section, outside chunks)
//   <Chunk><Message Index>... <Chunk><Message Index>... <Data End>
//   <Schema>... <Channel>... <Chunk Index>... <Metadata Index>... <Statistics>
//                                                   (the summary, grouped by opcode)
//   <Summary Offset>...  <Footer><Magic>
//
// Messages go into chunks (uncompressed: compression "") of about `chunk_bytes`, each followed by
// one Message Index per channel in it, and every chunk has a Chunk Index in the summary, so that
// indexed readers seek by time without reading the file through. Every CRC the format has is
// computed (CRC-32, the polynomial of zlib and PNG): each chunk's records, the data section, the
// summary. Integers are little-endian whatever the machine.
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace etdmpc::bench {

/// The 8 bytes that begin and end every MCAP file: 0x89 "MCAP" '0' (the major version) CR LF.
inline constexpr std::string_view kMcapMagic{"\x89MCAP0\r\n", 8};

/// Record opcodes (the specification's "op=").
enum class McapOp : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// CRC-32 (reflected, polynomial 0xEDB88320, initial and final XOR 0xFFFFFFFF) of `bytes`,
/// continuing from `crc` (the CRC of what came before; 0 to start): crc32("123456789") is
/// 0xCBF43926.
std::uint32_t crc32(std::string_view bytes, std::uint32_t crc = 0);

/// The bytes of a Metadata record: what add_metadata writes, for finding it in a file again.
std::string mcap_metadata_record(const std::string& name,
                                 const std::map<std::string, std::string>& metadata);

class McapWriter {
 public:
  /// `library` names the writer in the Header (free-form); the profile is empty (no well-known
  /// profile fits JSON messages).
  explicit McapWriter(std::string library, std::size_t chunk_bytes = 1 << 20);

  /// Adds a Metadata record (key-value pairs under a name). Only before the first message.
  void add_metadata(const std::string& name, const std::map<std::string, std::string>& metadata);
  /// Adds a schema; returns its id (1, 2, ...). Only before the first message.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding,
                           std::string_view data);
  /// Adds a channel on `topic` whose messages follow `schema_id` (0: none); returns its id
  /// (0, 1, ...). Only before the first message.
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// Adds one message; its sequence number is its place on its channel (0, 1, ...).
  void add_message(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
                   std::string_view data);

  /// The whole file. The writer is spent afterwards.
  std::string finish();

  std::uint64_t message_count() const { return message_count_; }

 private:
  void close_chunk();

  std::size_t chunk_bytes_;
  std::string file_;
  std::vector<std::string> schema_records_, channel_records_;  // repeated in the summary
  std::vector<std::uint64_t> channel_counts_;                  // messages per channel id
  std::string chunk_;                                          // the open chunk's records
  /// Per channel in the open chunk: (log time, offset of the message in the chunk's records).
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_messages_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;  // its messages' least and greatest log time
  std::vector<std::string> chunk_index_records_;   // one per closed chunk, for the summary
  std::vector<std::string> metadata_index_records_;
  std::uint64_t message_count_ = 0, start_time_ = 0, end_time_ = 0;
  bool finished_ = false;
};

}  // namespace etdmpc::bench
