// Our bytes against the specification's layout. The files here are built by hand, field
// by field from the record tables of https://mcap.dev/spec, for the record sequences of
// the spec's conformance inputs (OneMessage, OneSchemalessMessage, TenMessages, NoData);
// the offsets, lengths, CRCs and sizes they must come to are the ones the conformance
// suite lists for its files. The writer must produce the same bytes, and the reader must
// read these files, including the variant whose records carry extra unknown bytes.
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "record_test_support.hpp"
#include "teleop/record/crc32.hpp"

namespace teleop::record {
namespace {

using Bytes = std::vector<std::uint8_t>;
using Extent = std::pair<std::uint64_t, std::uint64_t>;  // (start, length)

// One record's content, field after field, little-endian.
class Fields {
 public:
  Fields& u8(std::uint8_t v) { return le(v, 1); }
  Fields& u16(std::uint64_t v) { return le(v, 2); }
  Fields& u32(std::uint64_t v) { return le(v, 4); }
  Fields& u64(std::uint64_t v) { return le(v, 8); }
  Fields& raw(const Bytes& b) {
    out_.insert(out_.end(), b.begin(), b.end());
    return *this;
  }
  Fields& str(const std::string& s) { return u32(s.size()).raw(Bytes(s.begin(), s.end())); }
  Fields& bytes32(const Bytes& b) { return u32(b.size()).raw(b); }
  Fields& bytes64(const Bytes& b) { return u64(b.size()).raw(b); }
  Fields& group(const Fields& inner) { return u32(inner.out_.size()).raw(inner.out_); }  // Map / Array
  [[nodiscard]] const Bytes& bytes() const { return out_; }

 private:
  Fields& le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    return *this;
  }
  Bytes out_;
};

// A file or chunk body under construction; `pad` adds the three unknown trailing bytes
// the conformance "pad" variants put on every record whose format allows growth.
struct SpecFile {
  Bytes b;
  bool pad = false;
  std::uint64_t record(std::uint8_t op, const Fields& f, bool extensible = true) {
    const std::uint64_t at = b.size();
    Bytes content = f.bytes();
    if (pad && extensible) content.insert(content.end(), {0x01, 0xFF, 0xFF});
    b.push_back(op);
    const Bytes len = Fields().u64(content.size()).bytes();
    b.insert(b.end(), len.begin(), len.end());
    b.insert(b.end(), content.begin(), content.end());
    return b.size() - at;
  }
  void magic() { b.insert(b.end(), kMcapMagic.begin(), kMcapMagic.end()); }
};

struct InSchema {
  std::uint16_t id;
  std::string name, encoding;
  Bytes data;
};
struct InChannel {
  std::uint16_t id, schema_id;
  std::string topic, encoding;
  std::map<std::string, std::string> metadata;
};
struct InMessage {
  std::uint16_t channel_id;
  std::uint32_t sequence;
  std::uint64_t log_time, publish_time;
  Bytes data;
};
struct Input {
  std::vector<InSchema> schemas;
  std::vector<InChannel> channels;
  std::vector<InMessage> messages;
};

Fields schema_fields(const InSchema& s) { return Fields().u16(s.id).str(s.name).str(s.encoding).bytes32(s.data); }
Fields channel_fields(const InChannel& c) {
  Fields md;
  for (const auto& [k, v] : c.metadata) md.str(k).str(v);
  return Fields().u16(c.id).u16(c.schema_id).str(c.topic).str(c.encoding).group(md);
}
Fields message_fields(const InMessage& m) {
  return Fields().u16(m.channel_id).u32(m.sequence).u64(m.log_time).u64(m.publish_time).raw(m.data);
}

// Where the layout put things: the figures the conformance suite lists for its files.
struct Figures {
  std::uint64_t size = 0, chunk_start = 0, chunk_length = 0, uncompressed = 0, index_offset = 0, index_length = 0;
  std::uint64_t summary_start = 0, summary_offset_start = 0;
  std::uint32_t data_crc = 0, summary_crc = 0;
  bool operator==(const Figures&) const = default;
};

void PrintTo(const Figures& f, std::ostream* os) {
  *os << "{size " << f.size << ", chunk " << f.chunk_start << "+" << f.chunk_length << " (" << f.uncompressed
      << " uncompressed), index " << f.index_offset << "+" << f.index_length << ", summary " << f.summary_start
      << ", offsets " << f.summary_offset_start << ", data crc " << f.data_crc << ", summary crc " << f.summary_crc
      << "}";
}

struct Layout {
  Figures fig;
  std::map<std::uint8_t, Extent> groups;  // summary groups by opcode
};

// The "ch-chx-mx-rch-rsh-st-sum" variant: one uncompressed chunk with everything in
// it, message indexes, a summary of schemas, channels, statistics and the chunk index,
// summary offsets and a footer.
Bytes indexed_file(const Input& in, bool pad, Layout& lay) {
  SpecFile f{{}, pad};
  f.magic();
  f.record(0x01, Fields().str("").str(""));
  SpecFile chunk;  // the chunk's own records are never padded by the conformance generator
  std::map<std::uint16_t, Fields> index;
  std::map<std::uint16_t, std::uint64_t> counts;
  std::uint64_t start = 0, end = 0;
  for (const auto& s : in.schemas) chunk.record(0x03, schema_fields(s));
  for (const auto& c : in.channels) chunk.record(0x04, channel_fields(c));
  for (std::size_t i = 0; i < in.messages.size(); ++i) {
    const auto& m = in.messages[i];
    index[m.channel_id].u64(m.log_time).u64(chunk.b.size());
    chunk.record(0x05, message_fields(m), false);
    start = i == 0 ? m.log_time : std::min(start, m.log_time);
    end = i == 0 ? m.log_time : std::max(end, m.log_time);
    ++counts[m.channel_id];
  }
  lay.fig.chunk_start = f.b.size();
  lay.fig.uncompressed = chunk.b.size();
  lay.fig.chunk_length = f.record(
      0x06, Fields().u64(start).u64(end).u64(chunk.b.size()).u32(crc32(chunk.b)).str("").bytes64(chunk.b), false);
  Fields index_offsets;
  lay.fig.index_offset = f.b.size();
  for (const auto& [id, entries] : index) {
    index_offsets.u16(id).u64(f.b.size());
    lay.fig.index_length += f.record(0x07, Fields().u16(id).group(entries));
  }
  lay.fig.data_crc = crc32(f.b);
  f.record(0x0F, Fields().u32(lay.fig.data_crc), false);

  lay.fig.summary_start = f.b.size();
  auto group = [&](std::uint8_t op, auto&& write) {
    const std::uint64_t at = f.b.size();
    write();
    if (f.b.size() > at) lay.groups[op] = {at, f.b.size() - at};
  };
  group(0x03, [&] {
    for (const auto& s : in.schemas) f.record(0x03, schema_fields(s));
  });
  group(0x04, [&] {
    for (const auto& c : in.channels) f.record(0x04, channel_fields(c));
  });
  Fields per_channel;
  for (const auto& [id, n] : counts) per_channel.u16(id).u64(n);
  group(0x0B, [&] {
    f.record(0x0B, Fields()
                       .u64(in.messages.size())
                       .u16(in.schemas.size())
                       .u32(in.channels.size())
                       .u32(0)
                       .u32(0)
                       .u32(1)
                       .u64(start)
                       .u64(end)
                       .group(per_channel));
  });
  group(0x08, [&] {
    f.record(0x08, Fields()
                       .u64(start)
                       .u64(end)
                       .u64(lay.fig.chunk_start)
                       .u64(lay.fig.chunk_length)
                       .group(index_offsets)
                       .u64(lay.fig.index_length)
                       .str("")
                       .u64(lay.fig.uncompressed)
                       .u64(lay.fig.uncompressed));
  });
  lay.fig.summary_offset_start = f.b.size();
  // The conformance generator lists the groups in this order.
  for (std::uint8_t op : {0x03, 0x04, 0x0B, 0x08})
    if (lay.groups.count(op)) f.record(0x0E, Fields().u8(op).u64(lay.groups[op].first).u64(lay.groups[op].second));
  // summary_crc runs from the summary's start through the footer's summary_offset_start.
  const Fields footer_start = Fields().u64(lay.fig.summary_start).u64(lay.fig.summary_offset_start);
  Fields crc_input;
  crc_input.raw(Bytes(f.b.begin() + static_cast<long>(lay.fig.summary_start), f.b.end()))
      .u8(0x02)
      .u64(20)
      .raw(footer_start.bytes());
  lay.fig.summary_crc = crc32(crc_input.bytes());
  f.record(0x02, Fields().raw(footer_start.bytes()).u32(lay.fig.summary_crc), false);
  f.magic();
  lay.fig.size = f.b.size();
  return f.b;
}

// The featureless variant: records straight in the data section, no summary.
Bytes plain_file(const Input& in, bool pad, Figures& fig) {
  SpecFile f{{}, pad};
  f.magic();
  f.record(0x01, Fields().str("").str(""));
  for (const auto& s : in.schemas) f.record(0x03, schema_fields(s));
  for (const auto& c : in.channels) f.record(0x04, channel_fields(c));
  for (const auto& m : in.messages) f.record(0x05, message_fields(m), false);
  fig.data_crc = crc32(f.b);
  f.record(0x0F, Fields().u32(fig.data_crc), false);
  Fields footer_head;  // no summary: the CRC covers the footer's own first fields only
  footer_head.u8(0x02).u64(20).u64(0).u64(0);
  f.record(0x02, Fields().u64(0).u64(0).u32(crc32(footer_head.bytes())), false);
  f.magic();
  fig.size = f.b.size();
  return f.b;
}

const InSchema kExampleSchema{1, "Example", "c", {4, 5, 6}};
const InChannel kExampleChannel{1, 1, "example", "a", {{"foo", "bar"}}};

Input one_message() { return {{kExampleSchema}, {kExampleChannel}, {{1, 10, 2, 1, {1, 2, 3}}}}; }
Input one_schemaless_message() { return {{}, {{1, 0, "example", "text", {}}}, {{1, 10, 2, 1, {1, 2, 3}}}}; }
Input ten_messages() {
  Input in{{kExampleSchema}, {kExampleChannel}, {}};
  const std::uint64_t times[] = {0, 2, 1, 3, 3, 5, 4, 7, 8, 9};
  for (std::uint32_t i = 0; i < 10; ++i) in.messages.push_back({1, i, times[i], times[i], {1, 2, 3}});
  return in;
}

// Writes `in` with our writer set up as the conformance files are (no compression, empty library).
Bytes written_by_us(const Input& in) {
  const std::string path = test::scratch_path();
  McapWriter w;
  WriterOptions opt;
  opt.compression = Compression::kNone;
  opt.library = "";
  EXPECT_TRUE(w.open(path, opt).ok);
  for (const auto& s : in.schemas) EXPECT_EQ(w.add_schema(s.name, s.data, s.encoding).value, s.id);
  for (const auto& c : in.channels) EXPECT_EQ(w.add_channel(c.topic, c.schema_id, c.metadata, c.encoding).value, c.id);
  for (const auto& m : in.messages)
    EXPECT_TRUE(w.write(m.channel_id, m.sequence, m.log_time, m.publish_time, m.data).ok);
  EXPECT_TRUE(w.close().ok);
  return test::file_bytes(path);
}

TEST(McapSpecLayout, HandBuiltOneMessageMatchesTheConformanceNumbers) {
  Layout lay;
  (void)indexed_file(one_message(), false, lay);
  EXPECT_EQ(lay.fig, (Figures{603, 25, 164, 115, 189, 31, 233, 462, 1703938896u, 3886418329u}));
  EXPECT_EQ(lay.groups, (std::map<std::uint8_t, Extent>{
                            {0x03, {233, 34}}, {0x04, {267, 47}}, {0x0B, {314, 65}}, {0x08, {379, 83}}}));
}

TEST(McapSpecLayout, HandBuiltPaddedOneMessageMatchesTheConformanceNumbers) {
  Layout lay;
  (void)indexed_file(one_message(), true, lay);
  EXPECT_EQ(lay.fig, (Figures{633, 28, 164, 115, 192, 34, 239, 480, 670025892u, 497536301u}));
}

TEST(McapSpecLayout, WriterProducesTheSpecBytesForOneMessage) {
  Layout lay;
  EXPECT_EQ(written_by_us(one_message()), indexed_file(one_message(), false, lay));
}

TEST(McapSpecLayout, WriterProducesTheSpecBytesForOneSchemalessMessage) {
  Layout lay;
  const Bytes spec = indexed_file(one_schemaless_message(), false, lay);
  EXPECT_EQ(lay.fig, (Figures{487, 25, 119, 70, 144, 31, 188, 372, 3511088359u, 2291561592u}));
  EXPECT_EQ(written_by_us(one_schemaless_message()), spec);
}

TEST(McapSpecLayout, WriterProducesTheSpecBytesForTenOutOfOrderMessages) {
  Layout lay;
  const Bytes spec = indexed_file(ten_messages(), false, lay);
  EXPECT_EQ(lay.fig, (Figures{1053, 25, 470, 421, 495, 175, 683, 912, 2749581515u, 2261599816u}));
  EXPECT_EQ(written_by_us(ten_messages()), spec);
}

// NoData-st-sum: the file of no messages, byte by byte from the spec's tables.
TEST(McapSpecLayout, EmptyFileIsMagicHeaderDataEndStatisticsFooterByteByByte) {
  const Bytes ours = written_by_us({});
  Bytes expected = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  const Bytes header = {0x01, 8, 0, 0, 0, 0, 0, 0, 0, /*profile*/ 0, 0, 0, 0, /*library*/ 0, 0, 0, 0};
  expected.insert(expected.end(), header.begin(), header.end());
  const std::uint32_t data_crc = crc32(expected);
  EXPECT_EQ(data_crc, 3959079795u);
  const Bytes data_end = {0x0F, 4, 0, 0, 0, 0, 0, 0, 0};
  expected.insert(expected.end(), data_end.begin(), data_end.end());
  for (int i = 0; i < 4; ++i) expected.push_back(static_cast<std::uint8_t>(data_crc >> (8 * i)));
  ASSERT_EQ(expected.size(), 38u);                     // summary_start
  Bytes statistics = {0x0B, 46, 0, 0, 0, 0, 0, 0, 0};  // 8+2+4+4+4+4+8+8+4 content bytes, all zero
  statistics.resize(9 + 46, 0);
  expected.insert(expected.end(), statistics.begin(), statistics.end());
  ASSERT_EQ(expected.size(), 93u);  // summary_offset_start
  const Bytes offset = {0x0E, 17, 0, 0, 0, 0, 0, 0, 0, 0x0B, 38, 0, 0, 0, 0, 0, 0, 0, 55, 0, 0, 0, 0, 0, 0, 0};
  expected.insert(expected.end(), offset.begin(), offset.end());
  const Bytes footer = {0x02, 20, 0, 0, 0, 0, 0, 0, 0, 38, 0, 0, 0, 0, 0, 0, 0, 93, 0, 0, 0, 0, 0, 0, 0};
  expected.insert(expected.end(), footer.begin(), footer.end());
  const std::uint32_t summary_crc = crc32(std::span(expected).subspan(38));
  EXPECT_EQ(summary_crc, 430344505u);
  for (int i = 0; i < 4; ++i) expected.push_back(static_cast<std::uint8_t>(summary_crc >> (8 * i)));
  expected.insert(expected.end(), kMcapMagic.begin(), kMcapMagic.end());
  EXPECT_EQ(expected.size(), 156u);
  EXPECT_EQ(ours, expected);
}

TEST(McapSpecLayout, HeaderNamesTheLibraryByDefault) {
  const std::string path = test::scratch_path();
  McapWriter w;
  ASSERT_TRUE(w.open(path).ok);
  ASSERT_TRUE(w.close().ok);
  const Bytes b = test::file_bytes(path);
  const std::string lib = default_library_name();
  EXPECT_EQ(lib.rfind("teleop ", 0), 0u);
  ASSERT_GE(b.size(), 25 + lib.size());
  EXPECT_EQ(b[8], 0x01);
  EXPECT_EQ(b[9], 8 + lib.size());  // length: two uint32 prefixes, empty profile, the library
  EXPECT_EQ(b[21], lib.size());
  EXPECT_EQ(std::string(b.begin() + 25, b.begin() + 25 + static_cast<long>(lib.size())), lib);
}

// Opens `file`, checks it was read the way expected, and that it holds OneMessage.
void expect_one_message(const Bytes& file, bool via_summary) {
  McapReader r;
  ASSERT_TRUE(r.open_memory(file).ok);
  EXPECT_EQ(r.report().used_summary, via_summary) << r.report().summary_problem;
  EXPECT_TRUE(via_summary || r.report().reached_data_end) << r.report().stop_reason;
  ASSERT_EQ(r.schemas().size(), 1u);
  EXPECT_EQ(r.schemas().at(1).name, "Example");
  EXPECT_EQ(r.schemas().at(1).data, (Bytes{4, 5, 6}));
  ASSERT_EQ(r.channels().size(), 1u);
  EXPECT_EQ(r.channels().at(1).metadata.at("foo"), "bar");
  ASSERT_TRUE(r.statistics().has_value());
  EXPECT_EQ(r.statistics()->message_count, 1u);
  const auto back = test::read_all(r);
  ASSERT_TRUE(back.status.ok) << back.status.error;
  ASSERT_EQ(back.messages.size(), 1u);
  EXPECT_EQ(back.messages[0], (test::ReadMessage{"example", 10, 2, 1, {1, 2, 3}}));
}

TEST(McapSpecLayout, ReaderIgnoresUnknownTrailingFieldsThroughTheSummary) {
  Layout lay;
  const Bytes file = indexed_file(one_message(), true, lay);
  expect_one_message(file, true);
  McapReader r;
  ASSERT_TRUE(r.open_memory(file).ok);
  ASSERT_EQ(r.chunk_indexes().size(), 1u);
  EXPECT_EQ(r.chunk_indexes()[0].message_index_offsets.at(1), 192u);
}

TEST(McapSpecLayout, ReaderIgnoresUnknownTrailingFieldsWhenScanning) {
  Layout lay;
  Bytes file = indexed_file(one_message(), true, lay);
  file.resize(lay.fig.summary_start);  // no summary, no footer: the scan must do
  expect_one_message(file, false);
}

TEST(McapSpecLayout, ReaderReadsMessagesOutsideChunks) {
  Figures plain, padded;
  const Bytes one = plain_file(one_message(), false, plain);
  EXPECT_EQ(plain, (Figures{.size = 190, .data_crc = 4213219615u}));
  expect_one_message(one, false);  // the footer says there is no summary
  expect_one_message(plain_file(one_message(), true, padded), false);
  EXPECT_EQ(padded, (Figures{.size = 199, .data_crc = 340798603u}));
}

TEST(McapSpecLayout, LooseMessagesComeOutInLogTimeOrderTiesInFileOrder) {
  Figures fig;
  const Bytes file = plain_file(ten_messages(), false, fig);
  EXPECT_EQ(fig, (Figures{.size = 496, .data_crc = 406842951u}));
  McapReader r;
  ReaderOptions opt;
  opt.verify_data_section_crc = true;
  ASSERT_TRUE(r.open_memory(file, opt).ok);
  const auto back = test::read_all(r);
  ASSERT_TRUE(back.status.ok) << back.status.error;
  std::vector<std::uint32_t> seqs;
  for (const auto& m : back.messages) seqs.push_back(m.sequence);
  EXPECT_EQ(seqs, (std::vector<std::uint32_t>{0, 2, 1, 3, 4, 6, 5, 7, 8, 9}));
  EXPECT_EQ(r.statistics()->message_count, 10u);
  EXPECT_EQ(r.statistics()->message_start_time, 0u);
  EXPECT_EQ(r.statistics()->message_end_time, 9u);
}

}  // namespace
}  // namespace teleop::record
