// Cyclone DDS backend: a participant, and typed writers and readers whose C listeners convert
// between the plain structs and the idlc types and surface every status as an event.
#include "cyclonedds_common.hpp"

#include <mutex>

namespace teleop::transport::cyclonedds {

namespace {

using detail::BackendReader;
using detail::BackendWriter;
using detail::EndpointShared;
using detail::MessageType;
using detail::SampleSink;

template <class Plain>
struct Wire;
template <>
struct Wire<TaskSpaceState> {
  using type = teleop_msg_dds__TaskSpaceState_;
  static const dds_topic_descriptor_t* desc() { return &teleop_msg_dds__TaskSpaceState__desc; }
};
template <>
struct Wire<SessionAnnounce> {
  using type = teleop_msg_dds__SessionAnnounce_;
  static const dds_topic_descriptor_t* desc() { return &teleop_msg_dds__SessionAnnounce__desc; }
};
template <>
struct Wire<MonitorReport> {
  using type = teleop_msg_dds__MonitorReport_;
  static const dds_topic_descriptor_t* desc() { return &teleop_msg_dds__MonitorReport__desc; }
};
template <>
struct Wire<ClockSync> {
  using type = teleop_msg_dds__ClockSync_;
  static const dds_topic_descriptor_t* desc() { return &teleop_msg_dds__ClockSync__desc; }
};
template <>
struct Wire<OperatorCommand> {
  using type = teleop_msg_dds__OperatorCommand_;
  static const dds_topic_descriptor_t* desc() { return &teleop_msg_dds__OperatorCommand__desc; }
};

const dds_topic_descriptor_t* descriptor(MessageType t) {
  switch (t) {
    case MessageType::task_space_state:
      return Wire<TaskSpaceState>::desc();
    case MessageType::session_announce:
      return Wire<SessionAnnounce>::desc();
    case MessageType::monitor_report:
      return Wire<MonitorReport>::desc();
    case MessageType::clock_sync:
      return Wire<ClockSync>::desc();
    case MessageType::operator_command:
      return Wire<OperatorCommand>::desc();
  }
  return nullptr;
}

struct QosGuard {
  dds_qos_t* q;
  ~QosGuard() { dds_delete_qos(q); }
};
struct ListenerGuard {
  dds_listener_t* l;
  ~ListenerGuard() { dds_delete_listener(l); }
};

template <class Plain>
class CycWriter final : public BackendWriter {
 public:
  CycWriter(dds_entity_t participant, dds_entity_t topic, const TopicQos& q, EndpointShared& ep) : ep_(ep) {
    QosGuard qos{make_qos(q)};
    ListenerGuard l{dds_create_listener(this)};
    dds_lset_publication_matched(l.l, &CycWriter::on_matched);
    dds_lset_offered_deadline_missed(l.l, &CycWriter::on_deadline);
    dds_lset_offered_incompatible_qos(l.l, &CycWriter::on_incompatible);
    dds_lset_liveliness_lost(l.l, &CycWriter::on_liveliness_lost);
    writer_ = dds_create_writer(participant, topic, qos.q, l.l);
    if (writer_ < 0)
      throw TransportError("cyclonedds: cannot create a writer on " + ep.topic + ": " + error_text(writer_));
  }
  ~CycWriter() override { dds_delete(writer_); }  // waits for listener calls in progress
  bool write(const void* plain) noexcept override {
    to_wire(*static_cast<const Plain*>(plain), sample_);
    return dds_write(writer_, &sample_) == DDS_RETCODE_OK;
  }

 private:
  static void on_matched(dds_entity_t, const dds_publication_matched_status_t s, void* arg) {
    auto* self = static_cast<CycWriter*>(arg);
    self->ep_.counters.matched.store(static_cast<std::int32_t>(s.current_count), std::memory_order_release);
    self->ep_.events->raise(self->ep_,
                            s.current_count_change > 0 ? EventKind::writer_matched : EventKind::writer_unmatched,
                            static_cast<std::int32_t>(s.current_count), s.current_count_change);
  }
  static void on_deadline(dds_entity_t, const dds_offered_deadline_missed_status_t s, void* arg) {
    auto* self = static_cast<CycWriter*>(arg);
    self->ep_.events->raise(self->ep_, EventKind::offered_deadline_missed, static_cast<std::int32_t>(s.total_count),
                            s.total_count_change);
  }
  static void on_incompatible(dds_entity_t, const dds_offered_incompatible_qos_status_t s, void* arg) {
    auto* self = static_cast<CycWriter*>(arg);
    self->ep_.events->raise(self->ep_, EventKind::offered_incompatible_qos, static_cast<std::int32_t>(s.total_count),
                            s.total_count_change, detail::policy_name(Vendor::cyclonedds, s.last_policy_id));
  }
  static void on_liveliness_lost(dds_entity_t, const dds_liveliness_lost_status_t s, void* arg) {
    auto* self = static_cast<CycWriter*>(arg);
    self->ep_.events->raise(self->ep_, EventKind::liveliness_lost, static_cast<std::int32_t>(s.total_count),
                            s.total_count_change);
  }

  EndpointShared& ep_;
  dds_entity_t writer_{0};
  typename Wire<Plain>::type sample_{};
};

template <class Plain>
class CycReader final : public BackendReader {
 public:
  CycReader(dds_entity_t participant, dds_entity_t topic, const TopicQos& q, EndpointShared& ep, SampleSink& sink)
      : ep_(ep), sink_(sink) {
    for (std::size_t i = 0; i < kBatch; ++i) ptrs_[i] = &samples_[i];
    QosGuard qos{make_qos(q)};
    ListenerGuard l{dds_create_listener(this)};
    dds_lset_data_available(l.l, &CycReader::on_data);
    dds_lset_subscription_matched(l.l, &CycReader::on_matched);
    dds_lset_requested_deadline_missed(l.l, &CycReader::on_deadline);
    dds_lset_liveliness_changed(l.l, &CycReader::on_liveliness);
    dds_lset_requested_incompatible_qos(l.l, &CycReader::on_incompatible);
    dds_lset_sample_lost(l.l, &CycReader::on_lost);
    reader_ = dds_create_reader(participant, topic, qos.q, l.l);
    if (reader_ < 0)
      throw TransportError("cyclonedds: cannot create a reader on " + ep.topic + ": " + error_text(reader_));
  }
  ~CycReader() override { dds_delete(reader_); }

 private:
  static constexpr std::size_t kBatch = 8;
  static void on_data(dds_entity_t reader, void* arg) {
    auto* self = static_cast<CycReader*>(arg);
    std::lock_guard lock(self->take_mutex_);  // vendor threads only
    for (;;) {
      // Takes into our own preallocated samples: no loan, no allocation for fixed-size types.
      const dds_return_t n = dds_take(reader, self->ptrs_, self->infos_, kBatch, kBatch);
      if (n <= 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        if (!self->infos_[i].valid_data) continue;
        from_wire(self->samples_[i], self->plain_);
        self->sink_.on_sample(&self->plain_, self->infos_[i].publication_handle);
      }
    }
  }
  static void on_matched(dds_entity_t, const dds_subscription_matched_status_t s, void* arg) {
    auto* self = static_cast<CycReader*>(arg);
    self->ep_.counters.matched.store(static_cast<std::int32_t>(s.current_count), std::memory_order_release);
    self->ep_.events->raise(self->ep_,
                            s.current_count_change > 0 ? EventKind::reader_matched : EventKind::reader_unmatched,
                            static_cast<std::int32_t>(s.current_count), s.current_count_change);
  }
  static void on_deadline(dds_entity_t, const dds_requested_deadline_missed_status_t s, void* arg) {
    auto* self = static_cast<CycReader*>(arg);
    self->ep_.events->raise(self->ep_, EventKind::requested_deadline_missed, static_cast<std::int32_t>(s.total_count),
                            s.total_count_change);
  }
  static void on_liveliness(dds_entity_t, const dds_liveliness_changed_status_t s, void* arg) {
    auto* self = static_cast<CycReader*>(arg);
    self->ep_.counters.alive_writers.store(static_cast<std::int32_t>(s.alive_count), std::memory_order_release);
    self->ep_.events->raise(self->ep_, EventKind::liveliness_changed, static_cast<std::int32_t>(s.alive_count),
                            s.alive_count_change);
  }
  static void on_incompatible(dds_entity_t, const dds_requested_incompatible_qos_status_t s, void* arg) {
    auto* self = static_cast<CycReader*>(arg);
    self->ep_.events->raise(self->ep_, EventKind::requested_incompatible_qos, static_cast<std::int32_t>(s.total_count),
                            s.total_count_change, detail::policy_name(Vendor::cyclonedds, s.last_policy_id));
  }
  static void on_lost(dds_entity_t, const dds_sample_lost_status_t s, void* arg) {
    auto* self = static_cast<CycReader*>(arg);
    self->ep_.events->raise(self->ep_, EventKind::sample_lost, static_cast<std::int32_t>(s.total_count),
                            s.total_count_change);
  }

  EndpointShared& ep_;
  SampleSink& sink_;
  dds_entity_t reader_{0};
  std::mutex take_mutex_;
  typename Wire<Plain>::type samples_[kBatch]{};
  void* ptrs_[kBatch]{};
  dds_sample_info_t infos_[kBatch]{};
  Plain plain_{};
};

class CycParticipant final : public detail::BackendParticipant {
 public:
  explicit CycParticipant(const ParticipantOptions& o) : participant_(create_participant(o)) {}
  ~CycParticipant() override { dds_delete(participant_); }

  std::unique_ptr<BackendWriter> create_writer(MessageType t, const std::string& name, const TopicQos& q,
                                               EndpointShared& ep) override {
    const dds_entity_t topic = topic_for(t, name);
    switch (t) {
      case MessageType::task_space_state:
        return std::make_unique<CycWriter<TaskSpaceState>>(participant_, topic, q, ep);
      case MessageType::session_announce:
        return std::make_unique<CycWriter<SessionAnnounce>>(participant_, topic, q, ep);
      case MessageType::monitor_report:
        return std::make_unique<CycWriter<MonitorReport>>(participant_, topic, q, ep);
      case MessageType::clock_sync:
        return std::make_unique<CycWriter<ClockSync>>(participant_, topic, q, ep);
      case MessageType::operator_command:
        return std::make_unique<CycWriter<OperatorCommand>>(participant_, topic, q, ep);
    }
    throw TransportError("cyclonedds: unknown message type");
  }
  std::unique_ptr<BackendReader> create_reader(MessageType t, const std::string& name, const TopicQos& q,
                                               EndpointShared& ep, SampleSink& sink) override {
    const dds_entity_t topic = topic_for(t, name);
    switch (t) {
      case MessageType::task_space_state:
        return std::make_unique<CycReader<TaskSpaceState>>(participant_, topic, q, ep, sink);
      case MessageType::session_announce:
        return std::make_unique<CycReader<SessionAnnounce>>(participant_, topic, q, ep, sink);
      case MessageType::monitor_report:
        return std::make_unique<CycReader<MonitorReport>>(participant_, topic, q, ep, sink);
      case MessageType::clock_sync:
        return std::make_unique<CycReader<ClockSync>>(participant_, topic, q, ep, sink);
      case MessageType::operator_command:
        return std::make_unique<CycReader<OperatorCommand>>(participant_, topic, q, ep, sink);
    }
    throw TransportError("cyclonedds: unknown message type");
  }
  std::string type_name(MessageType t) const override { return descriptor(t)->m_typename; }

 private:
  dds_entity_t topic_for(MessageType t, const std::string& name) {
    // Cyclone returns the existing topic when it is created again with the same type.
    const dds_entity_t topic = dds_create_topic(participant_, descriptor(t), name.c_str(), nullptr, nullptr);
    if (topic < 0) throw TransportError("cyclonedds: cannot create topic " + name + ": " + error_text(topic));
    return topic;
  }
  dds_entity_t participant_;
};

}  // namespace
}  // namespace teleop::transport::cyclonedds

namespace teleop::transport::detail {
std::unique_ptr<BackendParticipant> make_cyclonedds_participant(const ParticipantOptions& o) {
  return std::make_unique<cyclonedds::CycParticipant>(o);
}
}  // namespace teleop::transport::detail
