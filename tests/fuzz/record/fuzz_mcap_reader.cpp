// libFuzzer target: arbitrary bytes as an MCAP file, through open (summary or scan) and
// full and filtered iteration. Besides memory safety (ASan/UBSan) it checks what the
// reader promises: every message handed out has a known channel and lies in the
// filter's range, and a scan never yields more messages than it counted.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "teleop/record/mcap_reader.hpp"

using teleop::record::McapReader;
using teleop::record::MessageFilter;
using teleop::record::MessageView;

namespace {

std::uint64_t drain(const McapReader& r, const MessageFilter& f) {
  auto cursor = r.messages(f);
  MessageView m;
  std::uint64_t n = 0, last = 0;
  while (cursor.next(m)) {
    if (m.channel == nullptr || r.channels().count(m.channel->id) == 0) std::abort();
    if (m.log_time_ns < f.start_ns || m.log_time_ns >= f.end_ns) std::abort();
    if (n > 0 && m.log_time_ns < last) std::abort();  // log-time order
    volatile std::uint8_t sink = 0;
    for (std::uint8_t b : m.data) sink = sink ^ b;  // the span must be readable end to end
    (void)sink;
    last = m.log_time_ns;
    ++n;
  }
  return n;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  teleop::record::ReaderOptions opt;
  opt.max_chunk_bytes = 1u << 20;  // keeps a lying chunk size within the fuzzer's memory limit
  opt.verify_data_section_crc = size % 2 == 1;
  McapReader r;
  if (!r.open_memory({data, size}, opt).ok) return 0;
  const std::uint64_t all = drain(r, {});
  if (!r.report().used_summary && r.statistics() && all > r.statistics()->message_count) std::abort();
  if (!r.channels().empty()) {
    MessageFilter f;
    f.topics = {r.channels().begin()->second.topic};
    f.start_ns = size;
    f.end_ns = size * 2 + 1;
    if (drain(r, f) > all) std::abort();
  }
  return 0;
}
