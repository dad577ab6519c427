#pragma once
// For the MCAP tests: a small reader of MCAP bytes written from the specification on its own
// (https://mcap.dev/spec), sharing nothing with bench/mcap_writer.cpp: records split by opcode
// and length, little-endian fields read at offsets, and a bitwise CRC-32 (no table).
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace etdmpc::test_support {

/// A little-endian cursor over bytes; running past the end throws.
class McapCursor {
 public:
  explicit McapCursor(std::string_view bytes) : bytes_(bytes) {}
  std::uint64_t uint(int width) {
    need(static_cast<std::size_t>(width));
    std::uint64_t v = 0;
    for (int b = width - 1; b >= 0; --b) {
      v = (v << 8) | static_cast<std::uint8_t>(bytes_[at_ + static_cast<std::size_t>(b)]);
    }
    at_ += static_cast<std::size_t>(width);
    return v;
  }
  std::string_view take(std::size_t n) {
    need(n);
    const std::string_view out = bytes_.substr(at_, n);
    at_ += n;
    return out;
  }
  /// A uint32-prefixed string, byte array, array or map.
  std::string_view prefixed() { return take(static_cast<std::size_t>(uint(4))); }
  std::size_t at() const { return at_; }
  bool done() const { return at_ == bytes_.size(); }

 private:
  void need(std::size_t n) const {
    if (at_ + n > bytes_.size()) throw std::out_of_range("MCAP bytes end early");
  }
  std::string_view bytes_;
  std::size_t at_ = 0;
};

struct McapRecordRead {
  int op;
  std::size_t offset;  ///< of the opcode, in the bytes it was read from
  std::string_view content;
};

/// The records <opcode><uint64 length><content> that fill `bytes` exactly.
inline std::vector<McapRecordRead> mcap_records(std::string_view bytes) {
  std::vector<McapRecordRead> out;
  McapCursor c(bytes);
  while (!c.done()) {
    const std::size_t offset = c.at();
    const int op = static_cast<int>(c.uint(1));
    const std::string_view content = c.take(static_cast<std::size_t>(c.uint(8)));
    out.push_back({op, offset, content});
  }
  return out;
}

/// CRC-32 as zlib computes it, one bit at a time.
inline std::uint32_t bitwise_crc32(std::string_view bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (char ch : bytes) {
    crc ^= static_cast<std::uint8_t>(ch);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return crc ^ 0xFFFFFFFFu;
}

/// A Message record's fields.
struct McapMessageRead {
  int channel;
  std::uint32_t sequence;
  std::uint64_t log_time, publish_time;
  std::string_view data;
};
inline McapMessageRead mcap_message(std::string_view content) {
  McapCursor c(content);
  McapMessageRead m;
  m.channel = static_cast<int>(c.uint(2));
  m.sequence = static_cast<std::uint32_t>(c.uint(4));
  m.log_time = c.uint(8);
  m.publish_time = c.uint(8);
  m.data = content.substr(c.at());
  return m;
}

/// Every message of a chunked file in file order: the records of each Chunk (uncompressed).
inline std::vector<McapMessageRead> mcap_messages(std::string_view file) {
  std::vector<McapMessageRead> out;
  const std::string_view body = file.substr(8, file.size() - 16);  // inside the magic
  for (const McapRecordRead& r : mcap_records(body)) {
    if (r.op == 0x05) out.push_back(mcap_message(r.content));
    if (r.op != 0x06) continue;
    McapCursor c(r.content);
    c.take(8 + 8 + 8 + 4);  // start, end, uncompressed size, CRC
    if (!c.prefixed().empty()) throw std::runtime_error("a compressed chunk");
    const std::string_view records = c.take(static_cast<std::size_t>(c.uint(8)));
    for (const McapRecordRead& inner : mcap_records(records)) {
      if (inner.op == 0x05) out.push_back(mcap_message(inner.content));
    }
  }
  return out;
}

}  // namespace etdmpc::test_support
