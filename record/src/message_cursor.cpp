// Log-time merge over the file's chunks. Chunks are taken in order of their earliest
// message; a chunk is decoded only once the merge's next message is not earlier than
// that chunk's start, so only chunks overlapping in time are held at once (for a
// recorder's nearly sorted output, one or two).
#include <algorithm>
#include <queue>
#include <set>
#include <string>
#include <tuple>

#include "chunk_loader.hpp"
#include "reader_state.hpp"
#include "record_codec.hpp"

namespace teleop::record {

using detail::ByteCursor;
using detail::MessageRecord;
using detail::RecordView;

struct MessageCursor::Impl {
  struct Block {
    std::uint64_t offset = 0, length = 0, start_time = 0, end_time = 0;
    bool is_chunk = true;  // false: one Message record outside any chunk
  };
  struct Item {
    std::uint64_t log_time, block_offset, pos;  // pos: of the record inside its block's buffer
    std::size_t slot;
    bool operator>(const Item& o) const {
      return std::tie(log_time, block_offset, pos) > std::tie(o.log_time, o.block_offset, o.pos);
    }
  };
  struct Slot {
    std::vector<std::uint8_t> records;
    std::uint64_t block_offset = 0;
    std::size_t pending = 0;  // messages of this block still in the queue (or handed out)
  };

  const McapReader::State& s;
  MessageFilter filter;
  std::set<std::uint16_t> wanted;  // channel ids of the filter's topics
  detail::ChunkLoader loader;
  std::vector<Block> blocks;
  std::size_t next_block = 0;
  std::vector<Slot> slots;
  std::vector<std::size_t> free_slots;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  std::optional<std::size_t> held;  // slot of the message last handed out
  Status status;

  Impl(const McapReader::State& state, const MessageFilter& f)
      : s(state), filter(f), loader(state.options.max_chunk_bytes) {
    const auto& topics = filter.topics;
    for (const auto& [id, ch] : s.contents.channels)
      if (topics.empty() || std::find(topics.begin(), topics.end(), ch.topic) != topics.end()) wanted.insert(id);
    for (const ChunkIndex& ci : s.contents.chunks) {
      if (ci.message_end_time < filter.start_ns || ci.message_start_time >= filter.end_ns) continue;
      // A chunk's message index map names its channels: skip chunks with none wanted.
      if (!ci.message_index_offsets.empty() &&
          std::none_of(ci.message_index_offsets.begin(), ci.message_index_offsets.end(),
                       [&](const auto& kv) { return wanted.count(kv.first) > 0; }))
        continue;
      blocks.push_back({ci.chunk_start_offset, ci.chunk_length, ci.message_start_time, ci.message_end_time, true});
    }
    for (const auto& m : s.contents.loose)
      if (m.log_time >= filter.start_ns && m.log_time < filter.end_ns)
        blocks.push_back({m.offset, m.length, m.log_time, m.log_time, false});
    std::sort(blocks.begin(), blocks.end(), [](const Block& a, const Block& b) {
      return std::tie(a.start_time, a.offset) < std::tie(b.start_time, b.offset);
    });
  }

  std::size_t take_slot() {
    if (free_slots.empty()) {
      slots.emplace_back();
      return slots.size() - 1;
    }
    const std::size_t i = free_slots.back();
    free_slots.pop_back();
    return i;
  }
  void release(std::size_t slot) {
    if (--slots[slot].pending == 0) free_slots.push_back(slot);
  }

  bool load(const Block& b) {
    const std::size_t slot = take_slot();
    Slot& sl = slots[slot];
    sl.block_offset = b.offset;
    sl.pending = 0;
    if (b.is_chunk) {
      detail::ChunkHead head;
      status = loader.load(*s.src, b.offset, b.length, head, sl.records);
    } else {
      status = s.src->read(b.offset, b.length, sl.records);
    }
    if (!status.ok) {
      free_slots.push_back(slot);
      return false;
    }
    const std::uint64_t base = b.is_chunk ? 0 : b.offset;
    Status walk = detail::for_each_record(sl.records, base, [&](const RecordView& r) {
      if (r.opcode != static_cast<std::uint8_t>(Opcode::kMessage)) return true;
      ByteCursor c(r.content, r.content_offset());
      MessageRecord m;
      if (!detail::parse_message(c, m)) {
        status = Status::failure(detail::at_byte(b.offset, "message in chunk malformed: " + c.error()));
        return false;
      }
      // The merge trusts each chunk's declared time range: a message outside it could
      // come out of order, so such a chunk is an error rather than a silent misorder.
      if (m.log_time < b.start_time || m.log_time > b.end_time) {
        status = Status::failure(detail::at_byte(
            b.offset, "chunk holds a message at log time " + std::to_string(m.log_time) + ", outside the [" +
                          std::to_string(b.start_time) + ", " + std::to_string(b.end_time) + "] its index declares"));
        return false;
      }
      if (wanted.count(m.channel_id) == 0 || m.log_time < filter.start_ns || m.log_time >= filter.end_ns) return true;
      queue.push({m.log_time, b.offset, r.offset - base, slot});
      ++sl.pending;
      return true;
    });
    if (status.ok && !walk.ok) status = Status::failure(detail::at_byte(b.offset, "chunk records: " + walk.error));
    if (!status.ok || sl.pending == 0) {
      free_slots.push_back(slot);
      return status.ok;
    }
    return true;
  }

  bool next(MessageView& out) {
    if (held) {
      release(*held);
      held.reset();
    }
    if (!status.ok) return false;
    while (next_block < blocks.size() && (queue.empty() || blocks[next_block].start_time <= queue.top().log_time))
      if (!load(blocks[next_block++])) return false;
    if (queue.empty()) return false;
    const Item it = queue.top();
    queue.pop();
    held = it.slot;
    const auto& records = slots[it.slot].records;
    // Re-parsed from the buffer: its bounds were checked when the block was loaded.
    ByteCursor c(std::span<const std::uint8_t>(records).subspan(static_cast<std::size_t>(it.pos)), 0);
    detail::RecordPrefix p;
    std::span<const std::uint8_t> content;
    (void)(detail::parse_record(c, p) && c.bytes(p.length, content));
    ByteCursor mc(content, 0);
    MessageRecord m;
    (void)detail::parse_message(mc, m);
    const Channel& ch = s.contents.channels.at(m.channel_id);
    const auto schema = s.contents.schemas.find(ch.schema_id);
    out.channel = &ch;
    out.schema = schema == s.contents.schemas.end() ? nullptr : &schema->second;
    out.sequence = m.sequence;
    out.log_time_ns = m.log_time;
    out.publish_time_ns = m.publish_time;
    out.data = m.data;
    return true;
  }
};

MessageCursor::MessageCursor(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MessageCursor::MessageCursor(MessageCursor&&) noexcept = default;
MessageCursor& MessageCursor::operator=(MessageCursor&&) noexcept = default;
MessageCursor::~MessageCursor() = default;

bool MessageCursor::next(MessageView& out) { return impl_ && impl_->next(out); }

const Status& MessageCursor::status() const {
  static const Status kNotOpen = Status::failure("reader not open");
  return impl_ ? impl_->status : kNotOpen;
}

MessageCursor McapReader::messages(const MessageFilter& filter) const {
  if (!s_ || !s_->src) return MessageCursor(nullptr);
  return MessageCursor(std::make_unique<MessageCursor::Impl>(*s_, filter));
}

}  // namespace teleop::record
