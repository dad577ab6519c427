// The MCAP writer's bytes against facts worked by hand from the specification
// (https://mcap.dev/spec): the magic, each record's opcode and length, the offsets the index
// records hold, the CRCs; read back by the independent reader of mcap_reader_support.hpp.
#include "bench/mcap_writer.hpp"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/bench/mcap_reader_support.hpp"

namespace etdmpc::bench {
namespace {

using test_support::bitwise_crc32;
using test_support::mcap_records;
using test_support::McapCursor;

std::uint64_t u64_at(const std::string& bytes, std::size_t at) {
  return McapCursor(std::string_view(bytes).substr(at, 8)).uint(8);
}

TEST(McapCrc32, MatchesTheCheckValueAndContinues) {
  // The check value of CRC-32 (ISO-HDLC, as zlib and PNG): "123456789" -> 0xCBF43926.
  EXPECT_EQ(crc32("123456789"), 0xCBF43926u);
  EXPECT_EQ(crc32(""), 0u);
  EXPECT_EQ(crc32("6789", crc32("12345")), 0xCBF43926u);
  EXPECT_EQ(bitwise_crc32("123456789"), 0xCBF43926u);  // the test's own reader agrees
}

TEST(McapWriter, AnEmptyFileIsLaidOutAsTheSpecificationSays) {
  const std::string file = McapWriter("L").finish();
  // Magic (8) | Header: op, length 9 = profile "" (4) + library "L" (5) | Data End: length 4
  // | Statistics: 8+2+4+4+4+4+8+8 + empty map (4) = 46 | Summary Offset: 1+8+8 = 17
  // | Footer: 8+8+4 = 20 | Magic.
  ASSERT_EQ(file.size(), 8u + (9 + 9) + (9 + 4) + (9 + 46) + (9 + 17) + (9 + 20) + 8);
  EXPECT_EQ(file.substr(0, 8), std::string("\x89MCAP0\r\n", 8));
  EXPECT_EQ(file.substr(file.size() - 8), std::string("\x89\x4D\x43\x41\x50\x30\x0D\x0A", 8));
  EXPECT_EQ(file[8], '\x01');
  EXPECT_EQ(u64_at(file, 9), 9u);
  const auto records = mcap_records(std::string_view(file).substr(8, file.size() - 16));
  ASSERT_EQ(records.size(), 5u);
  const std::vector<int> ops = {records[0].op, records[1].op, records[2].op, records[3].op,
                                records[4].op};
  EXPECT_EQ(ops, (std::vector<int>{0x01, 0x0F, 0x0B, 0x0E, 0x02}));
  // Data End holds the CRC of every byte before it (26 of them).
  EXPECT_EQ(McapCursor(records[1].content).uint(4), bitwise_crc32(file.substr(0, 26)));
  McapCursor footer(records[4].content);
  EXPECT_EQ(footer.uint(8), 39u);  // summary_start: the Statistics record
  EXPECT_EQ(footer.uint(8), 94u);  // summary_offset_start
  EXPECT_EQ(footer.uint(4), bitwise_crc32(file.substr(39, file.size() - 8 - 4 - 39)));
}

class McapTinyFile : public ::testing::Test {
 protected:
  // One schema, one channel, two messages, in one chunk.
  void SetUp() override {
    McapWriter w("L");
    const std::uint16_t schema = w.add_schema("s", "jsonschema", "{}");
    const std::uint16_t channel = w.add_channel(schema, "/t", "json");
    EXPECT_EQ(schema, 1);  // 0 is "no schema"
    EXPECT_EQ(channel, 0);
    w.add_message(channel, 5, 5, R"({"a":1})");
    w.add_message(channel, 7, 7, "{}");
    file_ = w.finish();
  }
  std::string file_;
};

TEST_F(McapTinyFile, RecordsSitWhereTheirLengthsPutThem) {
  // Header 18 | Schema 9 + 2+5+14+6 = 36 | Channel 9 + 2+2+6+8+4 = 31 | Chunk 9 + 8+8+8+4+4+8 +
  // (Message 9 + 22+7 = 38) + (Message 9 + 22+2 = 33) = 120 | Message Index 9 + 2+4+2*16 = 47 |
  // Data End 13 | Schema 36 | Channel 31 | Chunk Index 9 + 8*4 + 4+10 + 8 + 4 + 8+8 = 83 |
  // Statistics 9 + 42 + 4+10 = 65 | 4 Summary Offsets of 26 | Footer 29 | Magic 8.
  ASSERT_EQ(file_.size(), 629u);
  const auto records = mcap_records(std::string_view(file_).substr(8, file_.size() - 16));
  std::vector<int> ops;
  std::vector<std::size_t> offsets;
  for (const auto& r : records) {
    ops.push_back(r.op);
    offsets.push_back(r.offset + 8);
  }
  EXPECT_EQ(ops, (std::vector<int>{0x01, 0x03, 0x04, 0x06, 0x07, 0x0F, 0x03, 0x04, 0x08, 0x0B, 0x0E,
                                   0x0E, 0x0E, 0x0E, 0x02}));
  EXPECT_EQ(offsets, (std::vector<std::size_t>{8, 26, 62, 93, 213, 260, 273, 309, 340, 423, 488,
                                               514, 540, 566, 592}));
  // The summary repeats the data section's Schema and Channel byte for byte.
  EXPECT_EQ(records[6].content, records[1].content);
  EXPECT_EQ(records[7].content, records[2].content);

  McapCursor schema(records[1].content);
  EXPECT_EQ(schema.uint(2), 1u);
  EXPECT_EQ(schema.prefixed(), "s");
  EXPECT_EQ(schema.prefixed(), "jsonschema");
  EXPECT_EQ(schema.prefixed(), "{}");
  McapCursor channel(records[2].content);
  EXPECT_EQ(channel.uint(2), 0u);
  EXPECT_EQ(channel.uint(2), 1u);  // its schema
  EXPECT_EQ(channel.prefixed(), "/t");
  EXPECT_EQ(channel.prefixed(), "json");
  EXPECT_EQ(channel.prefixed(), "");  // metadata: an empty map
  EXPECT_TRUE(channel.done());
}

TEST_F(McapTinyFile, TheChunkAndItsIndexesPointAtTheMessages) {
  const auto records = mcap_records(std::string_view(file_).substr(8, file_.size() - 16));
  McapCursor chunk(records[3].content);
  EXPECT_EQ(chunk.uint(8), 5u);  // message_start_time
  EXPECT_EQ(chunk.uint(8), 7u);  // message_end_time
  EXPECT_EQ(chunk.uint(8), 71u);
  const std::uint64_t crc = chunk.uint(4);
  EXPECT_EQ(chunk.prefixed(), "");  // no compression
  const std::string_view inner = chunk.take(static_cast<std::size_t>(chunk.uint(8)));
  EXPECT_EQ(crc, bitwise_crc32(inner));
  const auto messages = mcap_records(inner);
  ASSERT_EQ(messages.size(), 2u);
  const auto first = test_support::mcap_message(messages[0].content);
  const auto second = test_support::mcap_message(messages[1].content);
  EXPECT_EQ(first.channel, 0);
  EXPECT_EQ(first.sequence, 0u);
  EXPECT_EQ(first.log_time, 5u);
  EXPECT_EQ(first.publish_time, 5u);
  EXPECT_EQ(first.data, R"({"a":1})");
  EXPECT_EQ(second.sequence, 1u);
  EXPECT_EQ(second.log_time, 7u);
  EXPECT_EQ(second.data, "{}");

  McapCursor index(records[4].content);  // Message Index: (log time, offset in the chunk)
  EXPECT_EQ(index.uint(2), 0u);
  McapCursor entries(index.prefixed());
  EXPECT_EQ(entries.uint(8), 5u);
  EXPECT_EQ(entries.uint(8), messages[0].offset);
  EXPECT_EQ(entries.uint(8), 7u);
  EXPECT_EQ(entries.uint(8), messages[1].offset);
  EXPECT_TRUE(entries.done());

  McapCursor chunk_index(records[8].content);
  EXPECT_EQ(chunk_index.uint(8), 5u);
  EXPECT_EQ(chunk_index.uint(8), 7u);
  EXPECT_EQ(chunk_index.uint(8), 93u);   // the Chunk record
  EXPECT_EQ(chunk_index.uint(8), 120u);  // its whole length
  McapCursor index_offsets(chunk_index.prefixed());
  EXPECT_EQ(index_offsets.uint(2), 0u);
  EXPECT_EQ(index_offsets.uint(8), 213u);  // channel 0's Message Index
  EXPECT_TRUE(index_offsets.done());
  EXPECT_EQ(chunk_index.uint(8), 47u);  // message_index_length
  EXPECT_EQ(chunk_index.prefixed(), "");
  EXPECT_EQ(chunk_index.uint(8), 71u);
  EXPECT_EQ(chunk_index.uint(8), 71u);
  EXPECT_TRUE(chunk_index.done());
}

TEST_F(McapTinyFile, TheSummaryCountsAndFindsEverything) {
  const auto records = mcap_records(std::string_view(file_).substr(8, file_.size() - 16));
  McapCursor stats(records[9].content);
  EXPECT_EQ(stats.uint(8), 2u);  // messages
  EXPECT_EQ(stats.uint(2), 1u);  // schemas
  EXPECT_EQ(stats.uint(4), 1u);  // channels
  EXPECT_EQ(stats.uint(4), 0u);  // attachments
  EXPECT_EQ(stats.uint(4), 0u);  // metadata
  EXPECT_EQ(stats.uint(4), 1u);  // chunks
  EXPECT_EQ(stats.uint(8), 5u);
  EXPECT_EQ(stats.uint(8), 7u);
  McapCursor counts(stats.prefixed());
  EXPECT_EQ(counts.uint(2), 0u);
  EXPECT_EQ(counts.uint(8), 2u);
  EXPECT_TRUE(stats.done());

  // Summary Offsets: (opcode, start, length) of each group, in the order the groups come.
  const std::vector<std::vector<std::uint64_t>> expected = {
      {0x03, 273, 36}, {0x04, 309, 31}, {0x08, 340, 83}, {0x0B, 423, 65}};
  for (std::size_t g = 0; g < expected.size(); ++g) {
    McapCursor offset(records[10 + g].content);
    const std::vector<std::uint64_t> got = {offset.uint(1), offset.uint(8), offset.uint(8)};
    EXPECT_EQ(got, expected[g]) << "group " << g;
  }
  McapCursor footer(records[14].content);
  EXPECT_EQ(footer.uint(8), 273u);
  EXPECT_EQ(footer.uint(8), 488u);
  EXPECT_EQ(footer.uint(4), bitwise_crc32(file_.substr(273, 621 - 4 - 273)));
  EXPECT_EQ(McapCursor(records[5].content).uint(4), bitwise_crc32(file_.substr(0, 260)));
}

TEST(McapWriter, ClosesAChunkPastItsSizeAndIndexesEach) {
  McapWriter w("L", /*chunk_bytes=*/1);  // every message fills a chunk
  const std::uint16_t a = w.add_channel(0, "/a", "json");
  const std::uint16_t b = w.add_channel(0, "/b", "json");
  w.add_message(a, 10, 10, "1");
  w.add_message(b, 20, 25, "2");
  w.add_message(a, 30, 30, "3");
  const std::string file = w.finish();
  int chunks = 0, chunk_indexes = 0;
  std::vector<int> indexed_channels;
  for (const auto& r : mcap_records(std::string_view(file).substr(8, file.size() - 16))) {
    if (r.op == 0x06) ++chunks;
    if (r.op == 0x07) indexed_channels.push_back(static_cast<int>(McapCursor(r.content).uint(2)));
    if (r.op == 0x08) ++chunk_indexes;
  }
  EXPECT_EQ(chunks, 3);
  EXPECT_EQ(chunk_indexes, 3);
  EXPECT_EQ(indexed_channels, (std::vector<int>{0, 1, 0}));  // one per channel in each chunk
  const auto messages = test_support::mcap_messages(file);
  ASSERT_EQ(messages.size(), 3u);
  EXPECT_EQ(messages[1].channel, 1);
  EXPECT_EQ(messages[1].publish_time, 25u);
  EXPECT_EQ(messages[2].sequence, 1u);  // the second on channel 0
}

TEST(McapWriter, MetadataIsWrittenAfterTheHeaderAndIndexed) {
  McapWriter w("L");
  w.add_metadata("n", {{"k", "v"}});
  const std::string file = w.finish();
  // Metadata: name "n" (4 + 1) and a map of one entry (4 + (4 + 1) + (4 + 1)) = 19 bytes, at 26.
  const std::string expected = std::string("\x0C", 1) + std::string("\x13\0\0\0\0\0\0\0", 8) +
                               std::string("\1\0\0\0n\x0A\0\0\0\1\0\0\0k\1\0\0\0v", 19);
  EXPECT_EQ(mcap_metadata_record("n", {{"k", "v"}}), expected);
  EXPECT_EQ(file.substr(26, expected.size()), expected);
  bool indexed = false;
  for (const auto& r : mcap_records(std::string_view(file).substr(8, file.size() - 16))) {
    if (r.op != 0x0D) continue;
    McapCursor index(r.content);
    EXPECT_EQ(index.uint(8), 26u);
    EXPECT_EQ(index.uint(8), expected.size());
    EXPECT_EQ(index.prefixed(), "n");
    indexed = true;
  }
  EXPECT_TRUE(indexed);
}

TEST(McapWriter, RefusesSchemasAndChannelsAfterMessages) {
  McapWriter w("L");
  const std::uint16_t a = w.add_channel(0, "/a", "json");
  EXPECT_THROW(w.add_channel(7, "/b", "json"), std::logic_error);  // no schema 7
  w.add_message(a, 1, 1, "1");
  EXPECT_THROW(w.add_channel(0, "/b", "json"), std::logic_error);
  EXPECT_THROW(w.add_message(3, 1, 1, "1"), std::logic_error);
}

}  // namespace
}  // namespace etdmpc::bench
