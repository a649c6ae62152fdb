// The recovery path for a file without a usable summary (a recorder killed mid-run):
// walk the records from the Header on, keep every chunk that is complete and checks
// out, and stop at the first record the file does not hold in full. The writer puts a
// chunk's schemas and channels in that chunk or an earlier one, so every complete
// chunk's messages can be interpreted.
#include <string>

#include "chunk_loader.hpp"
#include "reader_state.hpp"
#include "record_codec.hpp"

namespace teleop::record::detail {
namespace {

const char* record_name(std::uint8_t op) {
  switch (static_cast<Opcode>(op)) {
    case Opcode::kHeader:
      return "Header";
    case Opcode::kFooter:
      return "Footer";
    case Opcode::kSchema:
      return "Schema";
    case Opcode::kChannel:
      return "Channel";
    case Opcode::kMessage:
      return "Message";
    case Opcode::kChunk:
      return "Chunk";
    case Opcode::kMessageIndex:
      return "Message Index";
    case Opcode::kChunkIndex:
      return "Chunk Index";
    case Opcode::kAttachment:
      return "Attachment";
    case Opcode::kStatistics:
      return "Statistics";
    case Opcode::kMetadata:
      return "Metadata";
    case Opcode::kDataEnd:
      return "Data End";
    default:
      return "unknown";
  }
}

// Schemas, channels and messages found in one chunk; merged only if all of it parses.
struct ChunkFindings {
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::map<std::uint16_t, std::uint64_t> counts;
  std::uint64_t messages = 0, start = 0, end = 0;

  void message(std::uint16_t channel_id, std::uint64_t log_time) {
    if (messages == 0 || log_time < start) start = log_time;
    if (messages == 0 || log_time > end) end = log_time;
    ++messages;
    ++counts[channel_id];
  }
};

// Schema and Channel records, at top level or inside a chunk.
bool take_definition(const RecordView& r, ChunkFindings& f, std::string& error) {
  ByteCursor c(r.content, r.content_offset());
  bool parsed = true;
  if (r.opcode == static_cast<std::uint8_t>(Opcode::kSchema)) {
    Schema s;
    parsed = parse_record(c, s);
    if (parsed && s.id != 0) f.schemas[s.id] = std::move(s);  // id 0 is invalid: ignored, as the spec asks
  } else if (r.opcode == static_cast<std::uint8_t>(Opcode::kChannel)) {
    Channel ch;
    parsed = parse_record(c, ch);
    if (parsed) f.channels[ch.id] = std::move(ch);
  }
  if (!parsed) error = c.error();
  return parsed;
}

bool read_chunk_records(std::span<const std::uint8_t> records, std::uint64_t chunk_offset, ChunkFindings& f,
                        std::string& error) {
  // Offsets inside a decompressed chunk are not file offsets; errors name the chunk.
  Status walk = for_each_record(records, 0, [&](const RecordView& r) {
    if (r.opcode == static_cast<std::uint8_t>(Opcode::kMessage)) {
      ByteCursor c(r.content, r.content_offset());
      MessageRecord m;
      if (!parse_message(c, m)) {
        error = c.error();
        return false;
      }
      f.message(m.channel_id, m.log_time);
      return true;
    }
    return take_definition(r, f, error);
  });
  if (!walk.ok) error = walk.error;
  if (!error.empty()) error = at_byte(chunk_offset, "chunk records malformed at uncompressed " + error);
  return error.empty();
}

void merge(ChunkFindings& f, Contents& out, Statistics& st) {
  for (auto& [id, s] : f.schemas) out.schemas[id] = std::move(s);
  for (auto& [id, ch] : f.channels) out.channels[id] = std::move(ch);
  for (const auto& [id, n] : f.counts) st.channel_message_counts[id] += n;
  if (f.messages > 0) {
    if (st.message_count == 0 || f.start < st.message_start_time) st.message_start_time = f.start;
    if (st.message_count == 0 || f.end > st.message_end_time) st.message_end_time = f.end;
    st.message_count += f.messages;
  }
}

// A Chunk, Message, Schema or Channel record of the data section, read in full.
void take_record(const RecordView& r, ChunkLoader& loader, std::vector<std::uint8_t>& records, Contents& out,
                 Statistics& st, ReadReport& report) {
  ChunkFindings f;
  std::string error;
  if (r.opcode == static_cast<std::uint8_t>(Opcode::kChunk)) {
    ChunkHead head;
    Status dec = loader.decode(r.content, r.content_offset(), head, records);
    if (!dec.ok) {
      report.skipped.push_back(dec.error);
    } else if (!read_chunk_records(records, r.offset, f, error)) {
      report.skipped.push_back(error);
    } else {
      ChunkIndex ci;
      ci.message_start_time = f.start;
      ci.message_end_time = f.end;
      ci.chunk_start_offset = r.offset;
      ci.chunk_length = kRecordPrefixBytes + r.content.size();
      ci.compression = head.compression;
      ci.compressed_size = head.compressed_size;
      ci.uncompressed_size = head.uncompressed_size;
      out.chunks.push_back(std::move(ci));
      merge(f, out, st);
    }
  } else if (r.opcode == static_cast<std::uint8_t>(Opcode::kMessage)) {
    ByteCursor c(r.content, r.content_offset());
    MessageRecord m;
    if (parse_message(c, m)) {
      out.loose.push_back({r.offset, kRecordPrefixBytes + r.content.size(), m.log_time});
      f.message(m.channel_id, m.log_time);
      merge(f, out, st);
    } else {
      report.skipped.push_back(c.error());
    }
  } else if (take_definition(r, f, error)) {
    merge(f, out, st);
  } else {
    report.skipped.push_back(error);
  }
}

}  // namespace

void scan_records(ByteSource& src, std::uint64_t data_start, const ReaderOptions& opt, Contents& out,
                  ReadReport& report) {
  Statistics st;
  ChunkLoader loader(opt.max_chunk_bytes);
  std::vector<std::uint8_t> prefix, content, records;
  std::uint64_t pos = data_start;
  const std::uint64_t size = src.size();
  for (;;) {
    if (pos == size) {
      report.stop_reason = at_byte(pos, "file ends without a Data End record");
      break;
    }
    if (size - pos < kRecordPrefixBytes) {
      report.stop_reason =
          at_byte(pos, "file ends inside a record prefix (" + std::to_string(size - pos) + " of 9 bytes): cut short");
      break;
    }
    if (auto rd = src.read(pos, kRecordPrefixBytes, prefix); !rd.ok) {
      report.stop_reason = rd.error;
      break;
    }
    RecordPrefix p;
    ByteCursor pc(prefix, pos);
    (void)parse_record(pc, p);  // nine bytes were read: it fits
    const std::uint8_t op = p.opcode;
    const std::uint64_t len = p.length;
    if (op == 0) {
      report.stop_reason = at_byte(pos, "opcode 0 is not a record: not MCAP from here on");
      break;
    }
    if (len > size - pos - kRecordPrefixBytes) {
      report.stop_reason =
          at_byte(pos, std::string(record_name(op)) + " record declares " + std::to_string(len) +
                           " bytes, the file holds " + std::to_string(size - pos - kRecordPrefixBytes) + ": cut short");
      break;
    }
    if (op == static_cast<std::uint8_t>(Opcode::kDataEnd)) {
      report.reached_data_end = true;
      out.data_end_offset = pos;
      break;
    }
    if (op == static_cast<std::uint8_t>(Opcode::kFooter)) {
      report.stop_reason = at_byte(pos, "Footer without a Data End record before it");
      break;
    }
    if (op == static_cast<std::uint8_t>(Opcode::kChunk) || op == static_cast<std::uint8_t>(Opcode::kMessage) ||
        op == static_cast<std::uint8_t>(Opcode::kSchema) || op == static_cast<std::uint8_t>(Opcode::kChannel)) {
      // Compressed records are never much larger than uncompressed ones: a Chunk far
      // beyond the limit is passed over without reading it into memory.
      constexpr std::uint64_t kSlack = 1u << 20;
      if (op == static_cast<std::uint8_t>(Opcode::kChunk) && len > kSlack && (len - kSlack) / 2 > opt.max_chunk_bytes) {
        report.skipped.push_back(at_byte(
            pos, "Chunk record of " + std::to_string(len) + " bytes is beyond the reader's limit: passed over"));
      } else if (auto rd = src.read(pos + kRecordPrefixBytes, len, content); !rd.ok) {
        report.stop_reason = rd.error;
        break;
      } else {
        take_record({op, content, pos}, loader, records, out, st, report);
      }
    }
    pos += kRecordPrefixBytes + len;
  }
  report.stop_offset = pos;
  report.chunks = out.chunks.size();
  st.schema_count = static_cast<std::uint16_t>(out.schemas.size());
  st.channel_count = static_cast<std::uint32_t>(out.channels.size());
  st.chunk_count = static_cast<std::uint32_t>(out.chunks.size());
  out.statistics = std::move(st);
}

}  // namespace teleop::record::detail
