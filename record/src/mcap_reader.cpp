// open(): magic and Header first (without them nothing is readable), then the summary,
// and the scan when the summary is missing or does not check out.
#include "teleop/record/mcap_reader.hpp"

#include <algorithm>
#include <exception>

#include "reader_state.hpp"
#include "record_codec.hpp"

namespace teleop::record {

using detail::at_byte;

namespace {

// Reads the leading magic and the Header; returns the offset where the data records start.
Result<std::uint64_t> read_header(detail::ByteSource& src, Header& header) {
  std::vector<std::uint8_t> b;
  if (src.size() < kMcapMagic.size() + kRecordPrefixBytes)
    return {0, Status::failure(at_byte(0, "file of " + std::to_string(src.size()) +
                                              " bytes is too short for the MCAP magic and a Header"))};
  if (auto st = src.read(0, kMcapMagic.size() + kRecordPrefixBytes, b); !st.ok) return {0, st};
  if (!std::equal(kMcapMagic.begin(), kMcapMagic.end(), b.begin()))
    return {0, Status::failure(at_byte(0, "not an MCAP file (no magic)"))};
  const std::uint64_t at = kMcapMagic.size();
  detail::ByteCursor c(std::span<const std::uint8_t>(b).subspan(at), at);
  detail::RecordPrefix p;
  if (!detail::parse_record(c, p)) return {0, Status::failure(c.error())};
  if (p.opcode != static_cast<std::uint8_t>(Opcode::kHeader))
    return {0, Status::failure(at_byte(at, "first record is opcode " + std::to_string(p.opcode) + ", not a Header"))};
  const std::uint64_t content = at + kRecordPrefixBytes;
  if (auto st = src.read(content, p.length, b); !st.ok) return {0, st};
  detail::ByteCursor hc(b, content);
  if (!detail::parse_record(hc, header)) return {0, Status::failure(hc.error())};
  return {content + p.length, Status::success()};
}

}  // namespace

McapReader::McapReader() = default;
McapReader::~McapReader() = default;

Status McapReader::open(const std::string& path, const ReaderOptions& options) {
  close();
  auto src = detail::open_file_source(path);
  if (!src) return src.status;
  s_ = std::make_unique<State>();
  s_->src = std::move(src.value);
  Status st = open_source(options);
  if (!st.ok) st.error = path + ": " + st.error;
  return st;
}

Status McapReader::open_memory(std::span<const std::uint8_t> bytes, const ReaderOptions& options) {
  close();
  s_ = std::make_unique<State>();
  s_->src = detail::memory_source(bytes);
  return open_source(options);
}

Status McapReader::open_source(const ReaderOptions& options) {
  State& s = *s_;
  s.options = options;
  try {
    auto data_start = read_header(*s.src, s.header);
    if (!data_start) {
      close();
      return data_start.status;
    }
    detail::Contents from_summary;
    Status summary = detail::load_summary(*s.src, data_start.value, from_summary);
    if (summary.ok) {
      s.contents = std::move(from_summary);
      s.report.used_summary = true;
      s.report.chunks = s.contents.chunks.size();
    } else {
      s.report.summary_problem = summary.error;
      detail::scan_records(*s.src, data_start.value, options, s.contents, s.report);
    }
    if (options.verify_data_section_crc) {
      Status crc = s.contents.data_end_offset == 0
                       ? Status::failure(at_byte(s.report.stop_offset, "no Data End record to check the CRC of"))
                       : detail::verify_data_section(*s.src, s.contents.data_end_offset);
      if (!crc.ok) {
        close();
        return crc;
      }
    }
  } catch (const std::exception& e) {  // std::bad_alloc on a huge (but bounded) record
    close();
    return Status::failure(std::string("out of memory reading the file: ") + e.what());
  }
  return Status::success();
}

void McapReader::close() { s_.reset(); }

namespace {
const McapReader::State& empty_state() {
  static const McapReader::State kEmpty;
  return kEmpty;
}
}  // namespace

const Header& McapReader::header() const { return (s_ ? *s_ : empty_state()).header; }
const std::map<std::uint16_t, Schema>& McapReader::schemas() const {
  return (s_ ? *s_ : empty_state()).contents.schemas;
}
const std::map<std::uint16_t, Channel>& McapReader::channels() const {
  return (s_ ? *s_ : empty_state()).contents.channels;
}
const std::optional<Statistics>& McapReader::statistics() const {
  return (s_ ? *s_ : empty_state()).contents.statistics;
}
const std::vector<ChunkIndex>& McapReader::chunk_indexes() const { return (s_ ? *s_ : empty_state()).contents.chunks; }
const ReadReport& McapReader::report() const { return (s_ ? *s_ : empty_state()).report; }

}  // namespace teleop::record
