// The indexed path: trailing magic -> Footer -> summary section (CRC checked) ->
// Schema, Channel, Statistics and Chunk Index records. Anything off here is not an
// error of the file as a whole, only a reason for the reader to scan it instead.
#include <algorithm>
#include <string>

#include "reader_state.hpp"
#include "record_codec.hpp"
#include "teleop/record/crc32.hpp"

namespace teleop::record::detail {
namespace {

constexpr std::uint64_t kFooterRecordBytes = kRecordPrefixBytes + kFooterContentBytes;
constexpr std::uint64_t kDataEndRecordBytes = kRecordPrefixBytes + kDataEndContentBytes;

Status read_footer(ByteSource& src, std::uint64_t data_start, Footer& f, std::uint64_t& footer_offset) {
  const std::uint64_t size = src.size();
  if (size < data_start + kFooterRecordBytes + kMcapMagic.size())
    return Status::failure(at_byte(size, "file too short for a footer and closing magic"));
  footer_offset = size - kMcapMagic.size() - kFooterRecordBytes;
  std::vector<std::uint8_t> tail;
  if (auto st = src.read(footer_offset, kFooterRecordBytes + kMcapMagic.size(), tail); !st.ok) return st;
  if (!std::equal(kMcapMagic.begin(), kMcapMagic.end(), tail.end() - kMcapMagic.size()))
    return Status::failure(at_byte(size - kMcapMagic.size(), "no closing magic (file cut short?)"));
  ByteCursor c(tail, footer_offset);
  RecordPrefix p;
  if (!parse_record(c, p) || !parse_record(c, f)) return Status::failure(c.error());
  if (p.opcode != static_cast<std::uint8_t>(Opcode::kFooter) || p.length != kFooterContentBytes)
    return Status::failure(at_byte(footer_offset, "no Footer record before the closing magic"));
  return Status::success();
}

// Every chunk the summary names must lie inside the data section.
Status check_chunk_index(const ChunkIndex& ci, std::uint64_t data_start, std::uint64_t data_end,
                         std::uint64_t record_offset) {
  if (ci.chunk_start_offset < data_start || ci.chunk_start_offset > data_end ||
      ci.chunk_length > data_end - ci.chunk_start_offset || ci.chunk_length < kRecordPrefixBytes)
    return Status::failure(at_byte(record_offset, "chunk index points outside the data section (chunk at " +
                                                      std::to_string(ci.chunk_start_offset) + ", " +
                                                      std::to_string(ci.chunk_length) + " bytes)"));
  return Status::success();
}

}  // namespace

Status load_summary(ByteSource& src, std::uint64_t data_start, Contents& out) {
  Footer f;
  std::uint64_t footer_offset = 0;
  if (auto st = read_footer(src, data_start, f, footer_offset); !st.ok) return st;
  if (f.summary_start == 0) return Status::failure(at_byte(footer_offset, "footer says there is no summary"));
  if (f.summary_start < data_start + kDataEndRecordBytes || f.summary_start > footer_offset)
    return Status::failure(
        at_byte(footer_offset, "footer's summary_start " + std::to_string(f.summary_start) + " is outside the file"));
  std::uint64_t records_end = footer_offset;
  if (f.summary_offset_start != 0) {
    if (f.summary_offset_start < f.summary_start || f.summary_offset_start > footer_offset)
      return Status::failure(at_byte(
          footer_offset,
          "footer's summary_offset_start " + std::to_string(f.summary_offset_start) + " is outside the summary"));
    records_end = f.summary_offset_start;
  }
  // summary_crc covers the summary through the footer's summary_offset_start field.
  std::vector<std::uint8_t> bytes;
  const std::uint64_t crc_end = footer_offset + kRecordPrefixBytes + 16;
  if (auto st = src.read(f.summary_start, crc_end - f.summary_start, bytes); !st.ok) return st;
  if (f.summary_crc != 0) {
    const std::uint32_t got = crc32(bytes);
    if (got != f.summary_crc)
      return Status::failure(at_byte(f.summary_start, "summary CRC mismatch (footer says " +
                                                          std::to_string(f.summary_crc) + ", computed " +
                                                          std::to_string(got) + ")"));
  }

  const std::uint64_t data_end = f.summary_start;
  Status problem;
  const auto records =
      std::span<const std::uint8_t>(bytes).first(static_cast<std::size_t>(records_end - f.summary_start));
  Status walk = for_each_record(records, f.summary_start, [&](const RecordView& r) {
    ByteCursor c(r.content, r.content_offset());
    bool parsed = true;
    switch (static_cast<Opcode>(r.opcode)) {
      case Opcode::kSchema: {
        Schema s;
        parsed = parse_record(c, s);
        if (parsed && s.id != 0) out.schemas[s.id] = std::move(s);  // id 0 is invalid: ignored, as the spec asks
        break;
      }
      case Opcode::kChannel: {
        Channel ch;
        parsed = parse_record(c, ch);
        if (parsed) out.channels[ch.id] = std::move(ch);
        break;
      }
      case Opcode::kStatistics: {
        Statistics s;
        parsed = parse_record(c, s);
        if (parsed) out.statistics = std::move(s);
        break;
      }
      case Opcode::kChunkIndex: {
        ChunkIndex ci;
        parsed = parse_record(c, ci);
        if (parsed) {
          problem = check_chunk_index(ci, data_start, data_end, r.offset);
          if (!problem.ok) return false;
          out.chunks.push_back(std::move(ci));
        }
        break;
      }
      default:
        break;  // attachment / metadata indexes and private records: not needed here
    }
    if (!parsed) problem = Status::failure(c.error());
    return parsed;
  });
  if (!walk.ok) return walk;
  if (!problem.ok) return problem;
  // Without chunk indexes the messages (if any) can only be found by a scan.
  if (out.chunks.empty() && (!out.statistics || out.statistics->message_count > 0))
    return Status::failure(at_byte(f.summary_start, "summary has no chunk index"));

  std::vector<std::uint8_t> data_end_record;
  if (src.read(data_end - kDataEndRecordBytes, kDataEndRecordBytes, data_end_record).ok &&
      data_end_record[0] == static_cast<std::uint8_t>(Opcode::kDataEnd))
    out.data_end_offset = data_end - kDataEndRecordBytes;
  return Status::success();
}

Status verify_data_section(ByteSource& src, std::uint64_t data_end_offset) {
  std::vector<std::uint8_t> rec;
  if (auto st = src.read(data_end_offset, kDataEndRecordBytes, rec); !st.ok) return st;
  ByteCursor c(std::span<const std::uint8_t>(rec).subspan(kRecordPrefixBytes), data_end_offset + kRecordPrefixBytes);
  DataEnd stored;
  if (rec[0] != static_cast<std::uint8_t>(Opcode::kDataEnd) || !parse_record(c, stored))
    return Status::failure(at_byte(data_end_offset, "no Data End record here"));
  if (stored.data_section_crc == 0) return Status::success();  // the writer did not compute one
  Crc32 crc;
  std::vector<std::uint8_t> block;
  constexpr std::uint64_t kBlock = 4u << 20;
  for (std::uint64_t pos = 0; pos < data_end_offset; pos += kBlock) {
    if (auto st = src.read(pos, std::min(kBlock, data_end_offset - pos), block); !st.ok) return st;
    crc.update(block);
  }
  if (crc.value() != stored.data_section_crc)
    return Status::failure(at_byte(data_end_offset, "data section CRC mismatch (Data End says " +
                                                        std::to_string(stored.data_section_crc) + ", computed " +
                                                        std::to_string(crc.value()) + ")"));
  return Status::success();
}

}  // namespace teleop::record::detail
