// Fast DDS backend: one participant, publisher and subscriber; typed writers and readers that
// convert between the plain structs and the fastddsgen types and surface every status as an event.
#include "fastdds_common.hpp"

#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <map>
#include <mutex>

namespace teleop::transport::fastdds {

namespace {

using detail::BackendReader;
using detail::BackendWriter;
using detail::EndpointShared;
using detail::MessageType;
using detail::SampleSink;

std::uint64_t writer_id_of(const dds::InstanceHandle_t& h) noexcept {
  std::uint64_t v = 1469598103934665603ULL;  // FNV-1a over the writer's GUID
  for (std::size_t i = 0; i < 16; ++i) v = (v ^ h.value[i]) * 1099511628211ULL;
  return v;
}

template <class Plain, class Gen>
class FastWriter final : public BackendWriter, public dds::DataWriterListener {
 public:
  FastWriter(dds::Publisher* pub, dds::Topic* topic, const TopicQos& q, bool shm, EndpointShared& ep)
      : pub_(pub), ep_(ep) {
    writer_ = pub_->create_datawriter(topic, writer_qos(*pub_, q, shm), this, dds::StatusMask::all());
    if (writer_ == nullptr) throw TransportError("fastdds: cannot create a writer on " + ep.topic);
  }
  ~FastWriter() override {
    writer_->set_listener(nullptr);
    pub_->delete_datawriter(writer_);
  }
  bool write(const void* plain) noexcept override {
    to_wire(*static_cast<const Plain*>(plain), sample_);
    return writer_->write(&sample_);
  }
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
    ep_.counters.matched.store(s.current_count, std::memory_order_release);
    ep_.events->raise(ep_, s.current_count_change > 0 ? EventKind::writer_matched : EventKind::writer_unmatched,
                      s.current_count, s.current_count_change);
  }
  void on_offered_deadline_missed(dds::DataWriter*, const dds::OfferedDeadlineMissedStatus& s) override {
    ep_.events->raise(ep_, EventKind::offered_deadline_missed, static_cast<std::int32_t>(s.total_count),
                      s.total_count_change);
  }
  void on_offered_incompatible_qos(dds::DataWriter*, const dds::OfferedIncompatibleQosStatus& s) override {
    ep_.events->raise(ep_, EventKind::offered_incompatible_qos, static_cast<std::int32_t>(s.total_count),
                      s.total_count_change, detail::policy_name(Vendor::fastdds, s.last_policy_id));
  }
  void on_liveliness_lost(dds::DataWriter*, const dds::LivelinessLostStatus& s) override {
    ep_.events->raise(ep_, EventKind::liveliness_lost, static_cast<std::int32_t>(s.total_count), s.total_count_change);
  }

 private:
  dds::Publisher* pub_;
  EndpointShared& ep_;
  dds::DataWriter* writer_{nullptr};
  Gen sample_;
};

template <class Plain, class Gen>
class FastReader final : public BackendReader, public dds::DataReaderListener {
 public:
  FastReader(dds::Subscriber* sub, dds::Topic* topic, const TopicQos& q, bool shm, EndpointShared& ep, SampleSink& sink)
      : sub_(sub), ep_(ep), sink_(sink) {
    reader_ = sub_->create_datareader(topic, reader_qos(*sub_, q, shm), this, dds::StatusMask::all());
    if (reader_ == nullptr) throw TransportError("fastdds: cannot create a reader on " + ep.topic);
  }
  ~FastReader() override {
    reader_->set_listener(nullptr);
    sub_->delete_datareader(reader_);
  }
  void on_data_available(dds::DataReader* r) override {
    std::lock_guard lock(take_mutex_);  // vendor threads only
    dds::SampleInfo info;
    while (r->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      from_wire(sample_, plain_);
      sink_.on_sample(&plain_, writer_id_of(info.publication_handle));
    }
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
    ep_.counters.matched.store(s.current_count, std::memory_order_release);
    ep_.events->raise(ep_, s.current_count_change > 0 ? EventKind::reader_matched : EventKind::reader_unmatched,
                      s.current_count, s.current_count_change);
  }
  void on_requested_deadline_missed(dds::DataReader*,
                                    const eprosima::fastrtps::RequestedDeadlineMissedStatus& s) override {
    ep_.events->raise(ep_, EventKind::requested_deadline_missed, static_cast<std::int32_t>(s.total_count),
                      s.total_count_change);
  }
  void on_liveliness_changed(dds::DataReader*, const eprosima::fastrtps::LivelinessChangedStatus& s) override {
    ep_.counters.alive_writers.store(s.alive_count, std::memory_order_release);
    ep_.events->raise(ep_, EventKind::liveliness_changed, s.alive_count, s.alive_count_change);
  }
  void on_requested_incompatible_qos(dds::DataReader*, const dds::RequestedIncompatibleQosStatus& s) override {
    ep_.events->raise(ep_, EventKind::requested_incompatible_qos, static_cast<std::int32_t>(s.total_count),
                      s.total_count_change, detail::policy_name(Vendor::fastdds, s.last_policy_id));
  }
  void on_sample_lost(dds::DataReader*, const dds::SampleLostStatus& s) override {
    ep_.events->raise(ep_, EventKind::sample_lost, s.total_count, s.total_count_change);
  }

 private:
  dds::Subscriber* sub_;
  EndpointShared& ep_;
  SampleSink& sink_;
  dds::DataReader* reader_{nullptr};
  std::mutex take_mutex_;
  Gen sample_;
  Plain plain_;
};

class FastParticipant final : public detail::BackendParticipant {
 public:
  explicit FastParticipant(const ParticipantOptions& o) : shm_(fastdds_shm_enabled(o)) {
    participant_ = create_participant(o);
    register_type<gen::TaskSpaceState_PubSubType>(MessageType::task_space_state);
    register_type<gen::SessionAnnounce_PubSubType>(MessageType::session_announce);
    register_type<gen::MonitorReport_PubSubType>(MessageType::monitor_report);
    register_type<gen::ClockSync_PubSubType>(MessageType::clock_sync);
    register_type<gen::OperatorCommand_PubSubType>(MessageType::operator_command);
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher_ == nullptr || subscriber_ == nullptr)
      throw TransportError("fastdds: cannot create publisher/subscriber");
  }
  ~FastParticipant() override {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  std::unique_ptr<BackendWriter> create_writer(MessageType t, const std::string& name, const TopicQos& q,
                                               EndpointShared& ep) override {
    dds::Topic* topic = topic_for(t, name);
    switch (t) {
      case MessageType::task_space_state:
        return std::make_unique<FastWriter<TaskSpaceState, gen::TaskSpaceState_>>(publisher_, topic, q, shm_, ep);
      case MessageType::session_announce:
        return std::make_unique<FastWriter<SessionAnnounce, gen::SessionAnnounce_>>(publisher_, topic, q, shm_, ep);
      case MessageType::monitor_report:
        return std::make_unique<FastWriter<MonitorReport, gen::MonitorReport_>>(publisher_, topic, q, shm_, ep);
      case MessageType::clock_sync:
        return std::make_unique<FastWriter<ClockSync, gen::ClockSync_>>(publisher_, topic, q, shm_, ep);
      case MessageType::operator_command:
        return std::make_unique<FastWriter<OperatorCommand, gen::OperatorCommand_>>(publisher_, topic, q, shm_, ep);
    }
    throw TransportError("fastdds: unknown message type");
  }
  std::unique_ptr<BackendReader> create_reader(MessageType t, const std::string& name, const TopicQos& q,
                                               EndpointShared& ep, SampleSink& sink) override {
    dds::Topic* topic = topic_for(t, name);
    switch (t) {
      case MessageType::task_space_state:
        return std::make_unique<FastReader<TaskSpaceState, gen::TaskSpaceState_>>(subscriber_, topic, q, shm_, ep,
                                                                                  sink);
      case MessageType::session_announce:
        return std::make_unique<FastReader<SessionAnnounce, gen::SessionAnnounce_>>(subscriber_, topic, q, shm_, ep,
                                                                                    sink);
      case MessageType::monitor_report:
        return std::make_unique<FastReader<MonitorReport, gen::MonitorReport_>>(subscriber_, topic, q, shm_, ep, sink);
      case MessageType::clock_sync:
        return std::make_unique<FastReader<ClockSync, gen::ClockSync_>>(subscriber_, topic, q, shm_, ep, sink);
      case MessageType::operator_command:
        return std::make_unique<FastReader<OperatorCommand, gen::OperatorCommand_>>(subscriber_, topic, q, shm_, ep,
                                                                                    sink);
    }
    throw TransportError("fastdds: unknown message type");
  }
  std::string type_name(MessageType t) const override { return types_.at(t).get_type_name(); }

 private:
  template <class PubSub>
  void register_type(MessageType t) {
    dds::TypeSupport ts(new CheckedType<PubSub>());  // never throws on, or delivers, a malformed payload
    if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK)
      throw TransportError("fastdds: cannot register type " + ts.get_type_name());
    types_.emplace(t, ts);
  }
  dds::Topic* topic_for(MessageType t, const std::string& name) {
    std::lock_guard lock(mutex_);
    auto it = topics_.find(name);
    if (it != topics_.end()) {
      if (it->second->get_type_name() != type_name(t))
        throw TransportError("fastdds: topic " + name + " already exists with type " + it->second->get_type_name());
      return it->second;
    }
    dds::Topic* topic = participant_->create_topic(name, type_name(t), participant_->get_default_topic_qos());
    if (topic == nullptr) throw TransportError("fastdds: cannot create topic " + name);
    topics_.emplace(name, topic);
    return topic;
  }

  bool shm_;
  dds::DomainParticipant* participant_{nullptr};
  dds::Publisher* publisher_{nullptr};
  dds::Subscriber* subscriber_{nullptr};
  std::map<MessageType, dds::TypeSupport> types_;
  std::mutex mutex_;
  std::map<std::string, dds::Topic*> topics_;
};

}  // namespace
}  // namespace teleop::transport::fastdds

namespace teleop::transport::detail {
std::unique_ptr<BackendParticipant> make_fastdds_participant(const ParticipantOptions& o) {
  return std::make_unique<fastdds::FastParticipant>(o);
}
}  // namespace teleop::transport::detail
