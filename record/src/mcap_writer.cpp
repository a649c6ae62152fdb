#include "teleop/record/mcap_writer.hpp"

#include <fcntl.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <exception>
#include <limits>
#include <type_traits>

#include "compression.hpp"
#include "record_codec.hpp"
#include "teleop/record/crc32.hpp"

#ifndef TELEOP_RECORD_VERSION
#define TELEOP_RECORD_VERSION "unknown"
#endif

namespace teleop::record {

using detail::ByteWriter;

std::string default_library_name() { return std::string("teleop ") + TELEOP_RECORD_VERSION; }

struct McapWriter::State {
  int fd = -1;
  std::string path;
  WriterOptions opt;
  std::unique_ptr<detail::Compressor> compressor;
  Status failed;  // sticky: once a write fails the file is no longer trustworthy
  std::uint64_t offset = 0;
  Crc32 data_crc;
  bool in_data_section = true;

  std::vector<Schema> schemas;  // id = index + 1
  std::vector<Channel> channels;
  Statistics stats;
  std::vector<ChunkIndex> chunk_indexes;

  // The open chunk: its uncompressed records and per-channel message index.
  std::vector<std::uint8_t> chunk;
  std::map<std::uint16_t, detail::MessageIndex> index_entries;
  std::uint64_t chunk_start_time = 0, chunk_end_time = 0;
  bool chunk_has_messages = false;
  std::vector<std::uint8_t> compressed, scratch;

  Status fail(std::string why) {
    failed = Status::failure(path + ": " + std::move(why));
    return failed;
  }

  // Every byte of the file passes here, so the data section's CRC covers exactly what is on disk.
  Status emit(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b = {}) {
    iovec iov[2] = {{const_cast<std::uint8_t*>(a.data()), a.size()}, {const_cast<std::uint8_t*>(b.data()), b.size()}};
    int first = 0;
    while (first < 2) {
      const ssize_t n = ::writev(fd, iov + first, 2 - first);
      if (n < 0) {
        if (errno == EINTR) continue;
        return fail(std::string("write failed: ") + std::strerror(errno));
      }
      std::size_t left = static_cast<std::size_t>(n);
      while (first < 2 && left >= iov[first].iov_len) left -= iov[first++].iov_len;
      if (first < 2) {
        iov[first].iov_base = static_cast<std::uint8_t*>(iov[first].iov_base) + left;
        iov[first].iov_len -= left;
      }
    }
    if (in_data_section) {
      data_crc.update(a);
      data_crc.update(b);
    }
    offset += a.size() + b.size();
    return Status::success();
  }

  // Starts the disk write of [from, offset) now, without waiting for it. Left to the kernel, a
  // recording's dirty pages go out in bursts of several MiB every few seconds, and on a VM such a
  // burst stalls every vCPU (the node loops beside the recorder missed 135 ticks per 20 s session,
  // in 20-30 ms stalls at the flusher's period; none with the file on tmpfs). One chunk at a time
  // keeps the disk traffic steady. Advisory: a file system without it (tmpfs, EINVAL) loses nothing.
  void start_writeback(std::uint64_t from) const {
    if (offset > from)
      (void)::sync_file_range(fd, static_cast<off64_t>(from), static_cast<off64_t>(offset - from),
                              SYNC_FILE_RANGE_WRITE);
  }

  Status flush_chunk() {
    if (chunk.empty()) return Status::success();
    detail::ChunkHead head;
    head.message_start_time = chunk_start_time;
    head.message_end_time = chunk_end_time;
    head.uncompressed_size = chunk.size();
    head.uncompressed_crc = crc32(chunk);
    head.compression = std::string(compression_name(compressor->kind()));
    std::span<const std::uint8_t> payload = chunk;
    if (compressor->kind() != Compression::kNone) {
      if (auto st = compressor->compress(chunk, compressed); !st.ok) return fail(st.error);
      payload = compressed;
    }
    ChunkIndex ci;
    ci.message_start_time = head.message_start_time;
    ci.message_end_time = head.message_end_time;
    ci.chunk_start_offset = offset;
    ci.compression = head.compression;
    ci.compressed_size = head.compressed_size = payload.size();
    ci.uncompressed_size = chunk.size();

    scratch.clear();
    ByteWriter hw(scratch);
    detail::write_chunk_head(hw, head);
    ci.chunk_length = scratch.size() + payload.size();
    if (auto st = emit(scratch, payload); !st.ok) return st;

    // The message indexes follow the chunk; their offsets go in the chunk index.
    scratch.clear();
    ByteWriter iw(scratch);
    for (const auto& [channel_id, index] : index_entries) {
      ci.message_index_offsets[channel_id] = offset + iw.size();
      detail::write_record(iw, Opcode::kMessageIndex, index);
    }
    ci.message_index_length = scratch.size();
    if (auto st = emit(scratch); !st.ok) return st;
    if (opt.sync == SyncMode::kFsync && ::fdatasync(fd) != 0)
      return fail(std::string("fdatasync failed: ") + std::strerror(errno));
    if (opt.sync == SyncMode::kWrite) start_writeback(ci.chunk_start_offset);

    chunk_indexes.push_back(std::move(ci));
    ++stats.chunk_count;
    chunk.clear();
    index_entries.clear();
    chunk_has_messages = false;
    chunk_start_time = chunk_end_time = 0;
    return Status::success();
  }

  // Ids are 1, 2, ...: 0 is "no schema" for channels, and here "no id left".
  template <class T>
  std::uint16_t next_id(const std::vector<T>& all) const {
    return all.size() < std::numeric_limits<std::uint16_t>::max() ? static_cast<std::uint16_t>(all.size() + 1) : 0;
  }
  // A schema or channel goes into the open chunk: that chunk precedes every chunk with
  // messages using it, so a file cut short never holds a complete chunk whose schema or
  // channel is lost.
  template <class T, class Count>
  Result<std::uint16_t> define(Opcode op, std::vector<T>& all, T record, Count& count) {
    ByteWriter w(chunk);
    detail::write_record(w, op, record);
    all.push_back(std::move(record));
    ++count;
    return {all.back().id, maybe_flush()};
  }

  Status maybe_flush() { return chunk.size() >= opt.chunk_size_bytes ? flush_chunk() : Status::success(); }

  Status finish() {
    if (auto st = flush_chunk(); !st.ok) return st;
    scratch.clear();
    ByteWriter dw(scratch);
    detail::write_record(dw, Opcode::kDataEnd, detail::DataEnd{data_crc.value()});
    if (auto st = emit(scratch); !st.ok) return st;
    in_data_section = false;

    // The summary: groups of one opcode each, so the summary offsets can point at them.
    const std::uint64_t summary_start = offset;
    std::vector<std::uint8_t> summary;
    ByteWriter sw(summary);
    std::vector<detail::SummaryOffset> groups;
    auto group = [&](Opcode op, auto&& write_all) {
      const std::size_t before = sw.size();
      write_all();
      if (sw.size() > before)
        groups.push_back({static_cast<std::uint8_t>(op), summary_start + before, sw.size() - before});
    };
    group(Opcode::kSchema, [&] {
      for (const auto& s : schemas) detail::write_record(sw, Opcode::kSchema, s);
    });
    group(Opcode::kChannel, [&] {
      for (const auto& c : channels) detail::write_record(sw, Opcode::kChannel, c);
    });
    group(Opcode::kStatistics, [&] { detail::write_record(sw, Opcode::kStatistics, stats); });
    group(Opcode::kChunkIndex, [&] {
      for (const auto& c : chunk_indexes) detail::write_record(sw, Opcode::kChunkIndex, c);
    });
    detail::Footer footer;
    footer.summary_start = summary_start;
    footer.summary_offset_start = summary_start + sw.size();
    for (const auto& g : groups) detail::write_record(sw, Opcode::kSummaryOffset, g);
    detail::write_record(sw, Opcode::kFooter, footer);
    // summary_crc: from the summary's first byte through the footer's summary_offset_start.
    const std::size_t crc_end = summary.size() - 4;
    footer.summary_crc = crc32(std::span<const std::uint8_t>(summary).first(crc_end));
    for (std::size_t i = 0; i < 4; ++i) summary[crc_end + i] = static_cast<std::uint8_t>(footer.summary_crc >> (8 * i));
    if (auto st = emit(summary, kMcapMagic); !st.ok) return st;
    if (opt.sync == SyncMode::kFsync && ::fdatasync(fd) != 0)
      return fail(std::string("fdatasync failed: ") + std::strerror(errno));
    return Status::success();
  }
};

namespace {

// The write path must not throw (a full disk or memory must not end a node), so each
// public call turns an escaping exception, in practice std::bad_alloc, into a Status.
template <class F>
auto guarded(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::exception& e) {
    decltype(f()) r{};
    if constexpr (std::is_same_v<decltype(r), Status>)
      r = Status::failure(e.what());
    else
      r.status = Status::failure(e.what());
    return r;
  }
}

// What every call after open() checks first.
Status ready(const std::unique_ptr<McapWriter::State>& s, const char* call) {
  if (s == nullptr || s->fd < 0) return Status::failure(std::string(call) + ": writer not open");
  return s->failed;
}

}  // namespace

McapWriter::McapWriter() = default;

McapWriter::~McapWriter() {
  if (is_open()) (void)close();
}

bool McapWriter::is_open() const { return s_ != nullptr && s_->fd >= 0; }

const Statistics& McapWriter::statistics() const {
  static const Statistics kNone;
  return s_ ? s_->stats : kNone;
}

std::uint64_t McapWriter::bytes_written() const { return s_ ? s_->offset : 0; }

Status McapWriter::open(const std::string& path, const WriterOptions& options) {
  return guarded([&] {
    if (is_open()) return Status::failure(path + ": writer already open on " + s_->path);
    if (options.chunk_size_bytes == 0) return Status::failure(path + ": chunk_size_bytes must be > 0");
    auto s = std::make_unique<State>();
    s->path = path;
    s->opt = options;
    if (!s->opt.library) s->opt.library = default_library_name();
    s->compressor = std::make_unique<detail::Compressor>(options.compression, options.zstd_level);
    s->chunk.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(options.chunk_size_bytes, 64u << 20)) + 4096);
    s->fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (s->fd < 0) return Status::failure(path + ": cannot create: " + std::strerror(errno));
    std::vector<std::uint8_t> head(kMcapMagic.begin(), kMcapMagic.end());
    ByteWriter w(head);
    detail::write_record(w, Opcode::kHeader, Header{s->opt.profile, *s->opt.library});
    s_ = std::move(s);
    return s_->emit(head);
  });
}

Result<std::uint16_t> McapWriter::add_schema(const std::string& name, const std::string& idl_text,
                                             const std::string& encoding) {
  return add_schema(name, std::span(reinterpret_cast<const std::uint8_t*>(idl_text.data()), idl_text.size()), encoding);
}

Result<std::uint16_t> McapWriter::add_schema(const std::string& name, std::span<const std::uint8_t> data,
                                             const std::string& encoding) {
  return guarded([&]() -> Result<std::uint16_t> {
    if (auto st = ready(s_, "add_schema"); !st.ok) return {0, st};
    Schema sc{s_->next_id(s_->schemas), name, encoding, {data.begin(), data.end()}};
    if (sc.id == 0) return {0, Status::failure(s_->path + ": more than 65535 schemas")};
    return s_->define(Opcode::kSchema, s_->schemas, std::move(sc), s_->stats.schema_count);
  });
}

Result<std::uint16_t> McapWriter::add_channel(const std::string& topic, std::uint16_t schema_id,
                                              const std::map<std::string, std::string>& metadata,
                                              const std::string& message_encoding) {
  return guarded([&]() -> Result<std::uint16_t> {
    if (auto st = ready(s_, "add_channel"); !st.ok) return {0, st};
    if (schema_id > s_->schemas.size())
      return {0, Status::failure(s_->path + ": channel '" + topic + "' names schema " + std::to_string(schema_id) +
                                 ", only " + std::to_string(s_->schemas.size()) + " exist")};
    Channel ch{s_->next_id(s_->channels), schema_id, topic, message_encoding, metadata};
    if (ch.id == 0) return {0, Status::failure(s_->path + ": more than 65535 channels")};
    return s_->define(Opcode::kChannel, s_->channels, std::move(ch), s_->stats.channel_count);
  });
}

Status McapWriter::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                         std::uint64_t publish_time_ns, std::span<const std::uint8_t> data) {
  return guarded([&] {
    if (auto st = ready(s_, "write"); !st.ok) return st;
    State& s = *s_;
    if (channel_id == 0 || channel_id > s.channels.size())
      return Status::failure(s.path + ": write on unknown channel " + std::to_string(channel_id));
    detail::MessageIndex& index = s.index_entries[channel_id];
    index.channel_id = channel_id;
    index.entries.emplace_back(log_time_ns, s.chunk.size());
    ByteWriter w(s.chunk);
    detail::write_message(w, {channel_id, sequence, log_time_ns, publish_time_ns, data});
    if (!s.chunk_has_messages || log_time_ns < s.chunk_start_time) s.chunk_start_time = log_time_ns;
    if (!s.chunk_has_messages || log_time_ns > s.chunk_end_time) s.chunk_end_time = log_time_ns;
    Statistics& st = s.stats;
    if (st.message_count == 0 || log_time_ns < st.message_start_time) st.message_start_time = log_time_ns;
    if (st.message_count == 0 || log_time_ns > st.message_end_time) st.message_end_time = log_time_ns;
    ++st.message_count;
    ++st.channel_message_counts[channel_id];
    s.chunk_has_messages = true;
    return s.maybe_flush();
  });
}

Status McapWriter::flush_chunk() {
  return guarded([&] {
    if (auto st = ready(s_, "flush_chunk"); !st.ok) return st;
    return s_->flush_chunk();
  });
}

Status McapWriter::close() {
  if (!is_open()) return Status::failure("close: writer not open");
  Status st = s_->failed.ok ? guarded([&] { return s_->finish(); }) : s_->failed;
  if (::close(s_->fd) != 0 && st.ok) st = Status::failure(s_->path + ": close failed: " + std::strerror(errno));
  s_->fd = -1;
  return st;
}

}  // namespace teleop::record
