// teleop_dashboard's capture readers (see capture.hpp).
#include "capture.hpp"

#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace teleop::dashboard {

namespace tp = transport;

namespace {

// As teleop_record's readers: ask for nothing a writer might not offer, and absorb bursts.
tp::TopicQos listener_qos(tp::TopicQos q) {
  q.deadline_ns = tp::kInfinite;
  q.lease_ns = tp::kInfinite;
  if (q.history == tp::HistoryKind::keep_last && q.depth < 64) q.depth = 64;
  return q;
}

}  // namespace

std::int64_t realtime_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

LiveCapture::LiveCapture(std::vector<Source> sources, const tp::QosProfile& qos)
    : sources_(std::move(sources)), queue_(std::make_unique<tp::MpmcQueue<Sample, kQueueCapacity>>()) {
  for (tp::WireType t : {tp::WireType::task_space_state, tp::WireType::session_announce, tp::WireType::monitor_report,
                         tp::WireType::clock_sync, tp::WireType::operator_command}) {
    if (tp::max_serialized_size(t) > kMaxSampleBytes)
      throw std::runtime_error(std::string("internal: ") + tp::wire_type_name(t) + " is larger than a queue slot");
  }
  const bool prefix = sources_.size() > 1;
  for (std::size_t s = 0; s < sources_.size(); ++s) {
    for (const record_tool::TopicSpec& spec : record_tool::teleop_topics()) {
      auto ch = std::make_unique<Channel>();
      ch->id = static_cast<std::uint32_t>(channels_.size() + 1);
      ch->source = s;
      ch->spec = spec;
      // The same channel naming as teleop_record, so a live view and a recording line up.
      ch->topic = prefix ? std::string(tp::to_string(sources_[s].vendor)) + "/d" + std::to_string(sources_[s].domain) +
                               "/" + spec.dds_topic
                         : spec.dds_topic;
      qos_.push_back(listener_qos(qos.at_or_builtin(spec.qos_class)));
      channels_.push_back(std::move(ch));
    }
  }
}

LiveCapture::~LiveCapture() {
  // Readers first: no callback may run once the queue and the channels go.
  for (auto& ch : channels_) ch->reader.reset();
  participants_.clear();
}

void LiveCapture::subscribe() {
  for (std::size_t s = 0; s < sources_.size(); ++s) {
    tp::ParticipantOptions po;
    po.vendor = sources_[s].vendor;
    po.domain_id = sources_[s].domain;
    po.name = "teleop_dashboard";
    participants_.push_back(tp::make_capture_participant(po));
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      Channel& ch = *channels_[i];
      if (ch.source != s) continue;
      const auto index = static_cast<std::uint32_t>(i);
      ch.reader =
          participants_.back()->make_reader(ch.spec.type, ch.spec.dds_topic, qos_[i],
                                            [this, index](const tp::CapturedSample& c) { on_sample(index, c); });
    }
    std::fprintf(stderr, "teleop_dashboard: subscribed on %s domain %d\n", tp::to_string(sources_[s].vendor),
                 sources_[s].domain);
  }
}

void LiveCapture::on_sample(std::uint32_t index, const tp::CapturedSample& s) noexcept {
  Channel& ch = *channels_[index];
  ch.received.fetch_add(1, std::memory_order_relaxed);
  if (s.cdr.size() > kMaxSampleBytes) {
    ch.dropped.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  Sample it;
  it.channel = index;
  it.log_ns = realtime_ns();
  it.size = static_cast<std::uint16_t>(s.cdr.size());
  std::memcpy(it.bytes.data(), s.cdr.data(), s.cdr.size());
  if (!queue_->try_push(it)) ch.dropped.fetch_add(1, std::memory_order_relaxed);
}

void LiveCapture::report_matches() {
  for (auto& ch : channels_) {
    if (ch->reported_match || !ch->reader || ch->reader->matched() <= 0) continue;
    ch->reported_match = true;
    const Source& src = sources_[ch->source];
    std::fprintf(stderr, "teleop_dashboard: matched %s (%s domain %d)\n", ch->spec.dds_topic.c_str(),
                 tp::to_string(src.vendor), src.domain);
  }
}

}  // namespace teleop::dashboard
