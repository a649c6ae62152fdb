// teleop_record's recording path (see recorder.hpp).
#include "recorder.hpp"

#include "teleop/record/mcap_writer.hpp"
#include "teleop/runtime/shutdown.hpp"
#include "teleop/transport/mpmc_queue.hpp"
#include "teleop/transport/raw_capture.hpp"
#include "teleop_idl_text.hpp"
#include "topics.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <memory>
#include <stdexcept>
#include <thread>

namespace teleop::record_tool {

namespace {

namespace tp = transport;

std::int64_t realtime_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// One received sample on its way to the writer thread. Trivially copyable for the MPMC queue.
struct Item {
  std::uint16_t channel{0};
  std::uint16_t size{0};
  std::int64_t log_ns{0};
  std::int64_t publish_ns{0};
  std::array<std::uint8_t, kMaxSampleBytes> bytes;
};

// One (topic, domain, vendor): an MCAP channel. Counters written by the vendor thread
// (received, dropped) and by the writer thread (written, undecodable).
struct ChannelState {
  TopicSpec spec;
  Source source;
  std::string mcap_topic;
  tp::TopicQos qos;
  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> dropped{0};
  std::uint64_t written{0};
  std::uint64_t undecodable{0};
  std::uint32_t arrivals{0};
  // Sequenced topics (state, monitor): where the recording of the stream starts and what is
  // missing inside it, so a recorder that matched late (DDS discovery) or lost samples says so.
  std::uint64_t first_seq{0};
  std::uint64_t last_seq{0};
  std::uint64_t seq_missing{0};
  std::unique_ptr<tp::CaptureReader> reader;
  bool reported_match{false};
};

std::string qos_text(const tp::TopicQos& q) {
  return std::string(tp::to_string(q.reliability)) + ", " + tp::to_string(q.durability) + ", " +
         tp::to_string(q.history) + " " + std::to_string(q.depth);
}

// The recorder asks for nothing a writer might not offer: no deadline, no lease, and a deeper
// history than the nodes' (it takes every sample in the listener, the depth absorbs bursts).
tp::TopicQos recorder_qos(tp::TopicQos q) {
  q.deadline_ns = tp::kInfinite;
  q.lease_ns = tp::kInfinite;
  if (q.history == tp::HistoryKind::keep_last && q.depth < 64) q.depth = 64;
  return q;
}

// The sample's own counter as the MCAP sequence: seq (state, monitor), id (clock sync);
// SessionAnnounce has none, so its arrival count on the channel.
std::uint32_t sequence_of(ChannelState& ch, std::span<const std::uint8_t> cdr, bool& decoded) {
  std::uint32_t seq = ++ch.arrivals;
  decoded = with_decoded(ch.spec.type, cdr, [&](const auto& m) {
    using M = std::decay_t<decltype(m)>;
    if constexpr (std::is_same_v<M, tp::TaskSpaceState> || std::is_same_v<M, tp::MonitorReport>) {
      seq = static_cast<std::uint32_t>(m.seq);
      if (ch.first_seq == 0)
        ch.first_seq = m.seq;
      else if (m.seq > ch.last_seq + 1)
        ch.seq_missing += m.seq - ch.last_seq - 1;
      ch.last_seq = std::max(ch.last_seq, m.seq);
    } else if constexpr (std::is_same_v<M, tp::ClockSync>) {
      seq = static_cast<std::uint32_t>(m.id);
    }
  });
  return seq;
}

class Recorder {
 public:
  explicit Recorder(const RecorderOptions& o) : o_(o), queue_(std::make_unique<tp::MpmcQueue<Item, kQueueCapacity>>()) {
    for (tp::WireType t : {tp::WireType::task_space_state, tp::WireType::session_announce, tp::WireType::monitor_report,
                           tp::WireType::clock_sync, tp::WireType::operator_command}) {
      if (tp::max_serialized_size(t) > kMaxSampleBytes)
        throw std::runtime_error(std::string("internal: ") + tp::wire_type_name(t) + " may serialize to " +
                                 std::to_string(tp::max_serialized_size(t)) + " bytes, more than a queue slot");
    }
    const bool prefix = o_.sources.size() > 1;
    for (const Source& src : o_.sources) {
      for (const TopicSpec& spec : teleop_topics()) {
        if (!o_.topics.empty() && std::find(o_.topics.begin(), o_.topics.end(), spec.dds_topic) == o_.topics.end())
          continue;
        auto ch = std::make_unique<ChannelState>();
        ch->spec = spec;
        ch->source = src;
        ch->mcap_topic =
            prefix ? std::string(tp::to_string(src.vendor)) + "/d" + std::to_string(src.domain) + "/" + spec.dds_topic
                   : spec.dds_topic;
        ch->qos = recorder_qos(o_.qos.at_or_builtin(spec.qos_class));
        channels_.push_back(std::move(ch));
      }
    }
    if (channels_.size() > 65535) throw std::runtime_error("too many channels");
    open_next_file();
  }

  std::string run(int& exit_code) {
    const std::int64_t start_ns = realtime_ns();
    writer_thread_ = std::thread([this] { write_loop(); });
    try {
      subscribe();
    } catch (...) {
      stop_writer();
      throw;
    }
    const auto t0 = std::chrono::steady_clock::now();
    std::uint64_t reported_drops = 0;
    while (!runtime::shutdown_requested() && !failed_.load()) {
      if (o_.duration_s > 0 && std::chrono::steady_clock::now() - t0 >= std::chrono::duration<double>(o_.duration_s))
        break;
      report_progress(reported_drops);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    // Producers first: once the readers are gone no callback runs, then the queue is drained.
    for (auto& ch : channels_) {
      lost_ += ch->reader ? ch->reader->samples_lost() : 0;
      oversize_ += ch->reader ? ch->reader->oversize() : 0;
      ch->reader.reset();
    }
    participants_.clear();
    stop_writer();
    std::uint64_t drops = 0;
    for (const auto& ch : channels_) drops += ch->dropped.load();
    if (drops > 0)
      std::fprintf(stderr,
                   "teleop_record: WARNING %llu samples dropped in total (receive queue full); see \"dropped\"\n",
                   static_cast<unsigned long long>(drops));
    exit_code = failed_.load() ? 1 : 0;
    return summary(start_ns);
  }

 private:
  void subscribe() {
    for (const Source& src : o_.sources) {
      tp::ParticipantOptions po;
      po.vendor = src.vendor;
      po.domain_id = src.domain;
      po.name = "teleop_record";
      participants_.push_back(tp::make_capture_participant(po));
      for (std::size_t i = 0; i < channels_.size(); ++i) {
        ChannelState& ch = *channels_[i];
        if (ch.source.vendor != src.vendor || ch.source.domain != src.domain) continue;
        const auto id = static_cast<std::uint16_t>(i);
        ch.reader = participants_.back()->make_reader(ch.spec.type, ch.spec.dds_topic, ch.qos,
                                                      [this, id](const tp::CapturedSample& s) { on_sample(id, s); });
      }
      std::fprintf(stderr, "teleop_record: subscribed on %s domain %d\n", tp::to_string(src.vendor), src.domain);
    }
  }

  // Vendor thread: stamp, copy, push; never blocks, never allocates.
  void on_sample(std::uint16_t id, const tp::CapturedSample& s) noexcept {
    ChannelState& ch = *channels_[id];
    ch.received.fetch_add(1, std::memory_order_relaxed);
    Item it;
    it.channel = id;
    it.log_ns = realtime_ns();
    it.publish_ns = s.source_time_ns >= 0 ? s.source_time_ns : it.log_ns;
    if (s.cdr.size() > kMaxSampleBytes) {
      ch.dropped.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    it.size = static_cast<std::uint16_t>(s.cdr.size());
    std::memcpy(it.bytes.data(), s.cdr.data(), s.cdr.size());
    if (!queue_->try_push(it)) ch.dropped.fetch_add(1, std::memory_order_relaxed);
  }

  void report_progress(std::uint64_t& reported_drops) {
    std::uint64_t drops = 0;
    for (auto& ch : channels_) {
      drops += ch->dropped.load(std::memory_order_relaxed);
      if (!ch->reported_match && ch->reader && ch->reader->matched() > 0) {
        ch->reported_match = true;
        std::fprintf(stderr, "teleop_record: matched %s (%s domain %d)\n", ch->spec.dds_topic.c_str(),
                     tp::to_string(ch->source.vendor), ch->source.domain);
      }
    }
    // At most one warning a second: a sustained overload must not flood stderr.
    const auto now = std::chrono::steady_clock::now();
    if (drops > reported_drops && now - last_drop_warning_ >= std::chrono::seconds(1)) {
      last_drop_warning_ = now;
      std::fprintf(stderr, "teleop_record: WARNING %llu samples dropped so far (receive queue full)\n",
                   static_cast<unsigned long long>(drops));
      reported_drops = drops;
    }
  }

  void open_next_file() {
    const bool rotating = o_.rotate_bytes > 0 || o_.rotate_s > 0;
    const std::string path = rotating ? part_path(o_.out, static_cast<int>(files_.size()) + 1) : o_.out;
    record::WriterOptions wo;
    wo.compression = o_.compression;
    wo.chunk_size_bytes = o_.chunk_bytes;
    // A part should not overshoot its size by more than a chunk's worth.
    if (o_.rotate_bytes > 0)
      wo.chunk_size_bytes = std::max<std::uint64_t>(4096, std::min(o_.chunk_bytes, o_.rotate_bytes / 4));
    writer_ = std::make_unique<record::McapWriter>();
    if (auto st = writer_->open(path, wo); !st.ok) throw std::runtime_error("cannot open " + path + ": " + st.error);
    files_.push_back(path);
    file_start_ = std::chrono::steady_clock::now();
    std::map<tp::WireType, std::uint16_t> schemas;
    channel_ids_.assign(channels_.size(), 0);
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      const ChannelState* ch = channels_[i].get();
      auto it = schemas.find(ch->spec.type);
      if (it == schemas.end()) {
        auto sid = writer_->add_schema(tp::wire_type_name(ch->spec.type), std::string(kTeleopIdl), "omgidl");
        if (!sid.status.ok) throw std::runtime_error(path + ": " + sid.status.error);
        it = schemas.emplace(ch->spec.type, sid.value).first;
      }
      const std::map<std::string, std::string> meta = {
          {"dds_topic", ch->spec.dds_topic},
          {"dds_type", tp::wire_type_name(ch->spec.type)},
          {"vendor", tp::to_string(ch->source.vendor)},
          {"domain", std::to_string(ch->source.domain)},
          {"qos_class", ch->spec.qos_class},
          {"reader_qos", qos_text(ch->qos)},
          {"log_time", "CLOCK_REALTIME at the recorder's listener"},
          {"publish_time", "DDS source timestamp of the writer"},
      };
      auto cid = writer_->add_channel(ch->mcap_topic, it->second, meta, "cdr");
      if (!cid.status.ok) throw std::runtime_error(path + ": " + cid.status.error);
      channel_ids_[i] = cid.value;
    }
  }

  void fail(const std::string& what) {
    if (error_.empty()) error_ = what;
    std::fprintf(stderr, "teleop_record: %s\n", what.c_str());
    failed_.store(true);
  }

  void write_loop() {
    Item it;
    auto last_flush = std::chrono::steady_clock::now();
    for (;;) {
      const bool stopping = stop_.load(std::memory_order_acquire);
      bool any = false;
      while (queue_->try_pop(it)) {
        any = true;
        if (!failed_.load()) write(it);
      }
      if (stopping && !any) break;
      const auto now = std::chrono::steady_clock::now();
      if (failed_.load()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      if (o_.flush_s > 0 && now - last_flush >= std::chrono::duration<double>(o_.flush_s)) {
        if (auto st = writer_->flush_chunk(); !st.ok) fail("writing " + files_.back() + ": " + st.error);
        last_flush = now;
      }
      if (rotation_due(now)) rotate();
      if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (auto st = writer_->close(); !st.ok) fail("closing " + files_.back() + ": " + st.error);
    bytes_ += writer_->bytes_written();
  }

  bool rotation_due(std::chrono::steady_clock::time_point now) const {
    if (o_.rotate_bytes > 0 && writer_->bytes_written() >= o_.rotate_bytes) return true;
    return o_.rotate_s > 0 && now - file_start_ >= std::chrono::duration<double>(o_.rotate_s);
  }

  void rotate() {
    if (auto st = writer_->close(); !st.ok) return fail("closing " + files_.back() + ": " + st.error);
    bytes_ += writer_->bytes_written();
    try {
      open_next_file();
    } catch (const std::exception& e) {
      fail(e.what());
    }
  }

  void write(const Item& it) {
    ChannelState& ch = *channels_[it.channel];
    const std::span<const std::uint8_t> data(it.bytes.data(), it.size);
    bool decoded = false;
    const std::uint32_t seq = sequence_of(ch, data, decoded);
    if (!decoded) ++ch.undecodable;  // still recorded as received: the bytes are the record
    const record::Status st = writer_->write(channel_ids_[it.channel], seq, static_cast<std::uint64_t>(it.log_ns),
                                             static_cast<std::uint64_t>(it.publish_ns), data);
    if (!st.ok) return fail("writing " + files_.back() + ": " + st.error);
    ++ch.written;
    if (o_.rotate_bytes > 0 && writer_->bytes_written() >= o_.rotate_bytes) rotate();
  }

  void stop_writer() {
    stop_.store(true, std::memory_order_release);
    if (writer_thread_.joinable()) writer_thread_.join();
  }

  std::string summary(std::int64_t start_ns) const {
    nlohmann::json j;
    j["teleop_record"] = "summary";
    j["files"] = files_;
    j["duration_s"] = static_cast<double>(realtime_ns() - start_ns) * 1e-9;
    std::uint64_t received = 0, written = 0, dropped = 0, undecodable = 0;
    nlohmann::json chans = nlohmann::json::array();
    for (const auto& ch : channels_) {
      const std::uint64_t r = ch->received.load(), d = ch->dropped.load();
      received += r;
      written += ch->written;
      dropped += d;
      undecodable += ch->undecodable;
      if (r == 0) continue;
      nlohmann::json c = {{"topic", ch->mcap_topic},       {"vendor", tp::to_string(ch->source.vendor)},
                          {"domain", ch->source.domain},   {"received", r},
                          {"written", ch->written},        {"dropped", d},
                          {"undecodable", ch->undecodable}};
      if (ch->first_seq != 0) {
        c["first_seq"] = ch->first_seq;      // > 1: the stream started before the recorder matched it
        c["seq_missing"] = ch->seq_missing;  // gaps between the first and the last seq recorded
      }
      chans.push_back(std::move(c));
    }
    j["received"] = received;
    j["written"] = written;
    j["dropped"] = dropped;          // receive queue full: lost by the recorder
    j["oversize"] = oversize_;       // larger than the type's bound: refused by the capture reader
    j["dds_lost"] = lost_;           // reported lost by the vendor (SAMPLE_LOST): never reached the recorder
    j["undecodable"] = undecodable;  // recorded, but our CDR decoder could not read them
    j["bytes"] = bytes_;
    j["error"] = error_;
    j["channels"] = chans;
    return j.dump();
  }

  const RecorderOptions& o_;
  std::unique_ptr<tp::MpmcQueue<Item, kQueueCapacity>> queue_;
  std::vector<std::unique_ptr<ChannelState>> channels_;
  std::vector<std::uint16_t> channel_ids_;
  std::vector<std::unique_ptr<tp::CaptureParticipant>> participants_;
  std::unique_ptr<record::McapWriter> writer_;
  std::vector<std::string> files_;
  std::chrono::steady_clock::time_point file_start_;
  std::chrono::steady_clock::time_point last_drop_warning_{};
  std::thread writer_thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> failed_{false};
  std::string error_;
  std::uint64_t bytes_{0};
  std::uint64_t lost_{0};
  std::uint64_t oversize_{0};
};

}  // namespace

std::string part_path(const std::string& out, int index) {
  std::string base = out;
  if (base.size() > 5 && base.compare(base.size() - 5, 5, ".mcap") == 0) base.resize(base.size() - 5);
  char num[16];
  std::snprintf(num, sizeof(num), "-%04d.mcap", index);
  return base + num;
}

std::string run_recorder(const RecorderOptions& o, int& exit_code) {
  Recorder r(o);
  return r.run(exit_code);
}

}  // namespace teleop::record_tool
