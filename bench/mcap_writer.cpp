#include "bench/mcap_writer.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <stdexcept>

namespace etdmpc::bench {
namespace {

// The specification's serialisation: fixed-width little-endian integers, strings and byte
// arrays after a uint32 length (uint64 for a chunk's records), maps after their byte length.
void put_u8(std::string& out, std::uint8_t v) { out += static_cast<char>(v); }
void put_u16(std::string& out, std::uint16_t v) {
  for (int b = 0; b < 2; ++b) out += static_cast<char>((v >> (8 * b)) & 0xFF);
}
void put_u32(std::string& out, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) out += static_cast<char>((v >> (8 * b)) & 0xFF);
}
void put_u64(std::string& out, std::uint64_t v) {
  for (int b = 0; b < 8; ++b) out += static_cast<char>((v >> (8 * b)) & 0xFF);
}
void put_string(std::string& out, std::string_view text) {
  if (text.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw std::length_error("an MCAP string or byte array is limited to 4 GiB");
  }
  put_u32(out, static_cast<std::uint32_t>(text.size()));
  out += text;
}

/// <opcode><uint64 content length><content>.
std::string record(McapOp op, std::string_view content) {
  std::string out;
  out.reserve(9 + content.size());
  put_u8(out, static_cast<std::uint8_t>(op));
  put_u64(out, content.size());
  out += content;
  return out;
}

std::string string_map(const std::map<std::string, std::string>& map) {
  std::string out;
  for (const auto& [key, value] : map) {
    put_string(out, key);
    put_string(out, value);
  }
  return out;
}

std::uint16_t next_id(std::size_t count, std::size_t first) {
  if (count + first > std::numeric_limits<std::uint16_t>::max()) {
    throw std::length_error("an MCAP file holds at most 65535 schemas and 65536 channels");
  }
  return static_cast<std::uint16_t>(count + first);
}

}  // namespace

std::uint32_t crc32(std::string_view bytes, std::uint32_t crc) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (char ch : bytes) crc = table[(crc ^ static_cast<std::uint8_t>(ch)) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

std::string mcap_metadata_record(const std::string& name,
                                 const std::map<std::string, std::string>& metadata) {
  std::string content;
  put_string(content, name);
  put_string(content, string_map(metadata));
  return record(McapOp::kMetadata, content);
}

McapWriter::McapWriter(std::string library, std::size_t chunk_bytes) : chunk_bytes_(chunk_bytes) {
  file_ += kMcapMagic;
  std::string header;
  put_string(header, "");  // profile
  put_string(header, library);
  file_ += record(McapOp::kHeader, header);
}

void McapWriter::add_metadata(const std::string& name,
                              const std::map<std::string, std::string>& metadata) {
  if (message_count_ > 0 || finished_) throw std::logic_error("MCAP metadata comes first");
  const std::string bytes = mcap_metadata_record(name, metadata);
  std::string index;
  put_u64(index, file_.size());
  put_u64(index, bytes.size());
  put_string(index, name);
  metadata_index_records_.push_back(record(McapOp::kMetadataIndex, index));
  file_ += bytes;
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                     std::string_view data) {
  if (message_count_ > 0 || finished_) throw std::logic_error("MCAP schemas come first");
  const std::uint16_t id = next_id(schema_records_.size(), 1);  // 0 means "no schema"
  std::string content;
  put_u16(content, id);
  put_string(content, name);
  put_string(content, encoding);
  put_string(content, data);
  schema_records_.push_back(record(McapOp::kSchema, content));
  file_ += schema_records_.back();
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  if (message_count_ > 0 || finished_) throw std::logic_error("MCAP channels come first");
  if (schema_id > schema_records_.size()) throw std::logic_error("MCAP channel of no schema");
  const std::uint16_t id = next_id(channel_records_.size(), 0);
  std::string content;
  put_u16(content, id);
  put_u16(content, schema_id);
  put_string(content, topic);
  put_string(content, message_encoding);
  put_string(content, string_map(metadata));  // a map is its byte length and its entries
  channel_records_.push_back(record(McapOp::kChannel, content));
  channel_counts_.push_back(0);
  file_ += channel_records_.back();
  return id;
}

void McapWriter::add_message(std::uint16_t channel_id, std::uint64_t log_time,
                             std::uint64_t publish_time, std::string_view data) {
  if (finished_ || channel_id >= channel_counts_.size()) {
    throw std::logic_error("MCAP message on no channel");
  }
  std::uint64_t& sequence = channel_counts_[channel_id];
  if (sequence > std::numeric_limits<std::uint32_t>::max()) {
    throw std::length_error("more than 2^32 messages on one MCAP channel");
  }
  std::string content;
  content.reserve(22 + data.size());
  put_u16(content, channel_id);
  put_u32(content, static_cast<std::uint32_t>(sequence++));
  put_u64(content, log_time);
  put_u64(content, publish_time);
  content += data;
  if (chunk_messages_.empty()) {
    chunk_start_ = chunk_end_ = log_time;
  } else {
    chunk_start_ = std::min(chunk_start_, log_time);
    chunk_end_ = std::max(chunk_end_, log_time);
  }
  chunk_messages_[channel_id].emplace_back(log_time, chunk_.size());
  chunk_ += record(McapOp::kMessage, content);
  start_time_ = message_count_ == 0 ? log_time : std::min(start_time_, log_time);
  end_time_ = message_count_ == 0 ? log_time : std::max(end_time_, log_time);
  ++message_count_;
  if (chunk_.size() >= chunk_bytes_) close_chunk();
}

void McapWriter::close_chunk() {
  if (chunk_messages_.empty()) return;
  const std::uint64_t chunk_offset = file_.size();
  std::string content;
  content.reserve(40 + chunk_.size());
  put_u64(content, chunk_start_);
  put_u64(content, chunk_end_);
  put_u64(content, chunk_.size());  // uncompressed_size
  put_u32(content, crc32(chunk_));  // uncompressed_crc
  put_string(content, "");          // compression: none
  put_u64(content, chunk_.size());
  content += chunk_;
  file_ += record(McapOp::kChunk, content);
  const std::uint64_t chunk_length = file_.size() - chunk_offset;

  // One Message Index per channel in the chunk, right after it, in channel order.
  const std::uint64_t indexes_offset = file_.size();
  std::string offsets;  // the Chunk Index's Map<uint16, uint64>
  for (const auto& [channel, entries] : chunk_messages_) {
    put_u16(offsets, channel);
    put_u64(offsets, file_.size());
    std::string array;
    for (const auto& [time, at] : entries) {
      put_u64(array, time);
      put_u64(array, at);
    }
    std::string index;
    put_u16(index, channel);
    put_string(index, array);  // an array is its byte length and its elements
    file_ += record(McapOp::kMessageIndex, index);
  }
  std::string entry;
  put_u64(entry, chunk_start_);
  put_u64(entry, chunk_end_);
  put_u64(entry, chunk_offset);
  put_u64(entry, chunk_length);
  put_string(entry, offsets);
  put_u64(entry, file_.size() - indexes_offset);  // message_index_length
  put_string(entry, "");                          // compression
  put_u64(entry, chunk_.size());                  // compressed_size
  put_u64(entry, chunk_.size());                  // uncompressed_size
  chunk_index_records_.push_back(record(McapOp::kChunkIndex, entry));
  chunk_.clear();
  chunk_messages_.clear();
}

std::string McapWriter::finish() {
  if (finished_) throw std::logic_error("MCAP writer finished twice");
  close_chunk();
  finished_ = true;
  std::string data_end;
  put_u32(data_end, crc32(file_));  // every byte before the Data End record
  file_ += record(McapOp::kDataEnd, data_end);

  // The summary, grouped by opcode, each group found through its Summary Offset.
  const std::uint64_t summary_start = file_.size();
  std::vector<std::pair<McapOp, std::pair<std::uint64_t, std::uint64_t>>> groups;
  const auto group = [&](McapOp op, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const std::uint64_t start = file_.size();
    for (const std::string& r : records) file_ += r;
    groups.push_back({op, {start, file_.size() - start}});
  };
  group(McapOp::kSchema, schema_records_);
  group(McapOp::kChannel, channel_records_);
  group(McapOp::kChunkIndex, chunk_index_records_);
  group(McapOp::kMetadataIndex, metadata_index_records_);
  std::string statistics;
  put_u64(statistics, message_count_);
  put_u16(statistics, static_cast<std::uint16_t>(schema_records_.size()));
  put_u32(statistics, static_cast<std::uint32_t>(channel_records_.size()));
  put_u32(statistics, 0);  // attachments
  put_u32(statistics, static_cast<std::uint32_t>(metadata_index_records_.size()));
  put_u32(statistics, static_cast<std::uint32_t>(chunk_index_records_.size()));
  put_u64(statistics, start_time_);
  put_u64(statistics, end_time_);
  std::string counts;
  for (std::size_t c = 0; c < channel_counts_.size(); ++c) {
    put_u16(counts, static_cast<std::uint16_t>(c));
    put_u64(counts, channel_counts_[c]);
  }
  put_string(statistics, counts);
  group(McapOp::kStatistics, {record(McapOp::kStatistics, statistics)});

  const std::uint64_t summary_offset_start = file_.size();
  for (const auto& [op, span] : groups) {
    std::string offset;
    put_u8(offset, static_cast<std::uint8_t>(op));
    put_u64(offset, span.first);
    put_u64(offset, span.second);
    file_ += record(McapOp::kSummaryOffset, offset);
  }
  std::string footer;
  put_u8(footer, static_cast<std::uint8_t>(McapOp::kFooter));
  put_u64(footer, 8 + 8 + 4);
  put_u64(footer, summary_start);
  put_u64(footer, summary_offset_start);
  // The summary CRC covers the summary and summary offset sections and the footer up to here.
  put_u32(footer, crc32(footer, crc32(std::string_view(file_).substr(summary_start))));
  file_ += footer;
  file_ += kMcapMagic;
  return std::move(file_);
}

}  // namespace etdmpc::bench
