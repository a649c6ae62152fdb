// Fast DDS capture readers: a TopicDataType registered under our types' names whose
// deserialize() keeps the SerializedPayload_t bytes as they came off the wire, so nothing is
// decoded on the receive path. Also the CDR decoding of recorded bytes with fastddsgen's code.
#include "fastdds_common.hpp"
#include "teleop/transport/raw_capture.hpp"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include <cstring>
#include <map>
#include <mutex>
#include <vector>

namespace teleop::transport {

namespace fastdds {
namespace {

using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

struct RawBuffer {
  std::vector<std::uint8_t> bytes;  // sized once to the type's bound
  std::uint32_t size{0};
  bool oversize{false};
};

template <class PubSub>
std::uint32_t type_size() {
  static const std::uint32_t n = PubSub().m_typeSize;
  return n;
}

std::uint32_t type_size(WireType t) {
  switch (t) {
    case WireType::task_space_state:
      return type_size<gen::TaskSpaceState_PubSubType>();
    case WireType::session_announce:
      return type_size<gen::SessionAnnounce_PubSubType>();
    case WireType::monitor_report:
      return type_size<gen::MonitorReport_PubSubType>();
    case WireType::clock_sync:
      return type_size<gen::ClockSync_PubSubType>();
    case WireType::operator_command:
      return type_size<gen::OperatorCommand_PubSubType>();
  }
  return 0;
}

// Registered under the generated type's name and bound; only ever used to read.
class RawType final : public dds::TopicDataType {
 public:
  RawType(const char* name, std::uint32_t max_size) {
    setName(name);
    m_typeSize = max_size;
    m_isGetKeyDefined = false;
  }
  bool serialize(void*, SerializedPayload_t*) override { return false; }
  bool deserialize(SerializedPayload_t* payload, void* data) override {
    auto* b = static_cast<RawBuffer*>(data);
    if (payload->length > b->bytes.size()) {
      b->size = 0;
      b->oversize = true;
      return true;
    }
    std::memcpy(b->bytes.data(), payload->data, payload->length);
    b->size = payload->length;
    b->oversize = false;
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void*) override {
    const std::uint32_t n = m_typeSize;
    return [n] { return n; };
  }
  void* createData() override {
    auto* b = new RawBuffer();
    b->bytes.resize(m_typeSize);
    return b;
  }
  void deleteData(void* data) override { delete static_cast<RawBuffer*>(data); }
  bool getKey(void*, InstanceHandle_t*, bool) override { return false; }
};

std::uint64_t writer_id_of(const dds::InstanceHandle_t& h) noexcept {
  std::uint64_t v = 1469598103934665603ULL;  // FNV-1a over the writer's GUID, as the backend does
  for (std::size_t i = 0; i < 16; ++i) v = (v ^ h.value[i]) * 1099511628211ULL;
  return v;
}

class FastCaptureReader final : public CaptureReader, public dds::DataReaderListener {
 public:
  FastCaptureReader(dds::Subscriber* sub, dds::Topic* topic, const TopicQos& q, std::uint32_t max_size,
                    CaptureCallback cb)
      : sub_(sub), cb_(std::move(cb)) {
    buffer_.bytes.resize(max_size);
    // Data-sharing would hand out the writer's memory layout, not a payload: always off here.
    reader_ = sub_->create_datareader(topic, reader_qos(*sub_, q, false), this, dds::StatusMask::all());
    if (reader_ == nullptr) throw TransportError("fastdds: cannot create a capture reader on " + topic->get_name());
  }
  ~FastCaptureReader() override {
    reader_->set_listener(nullptr);
    sub_->delete_datareader(reader_);
  }
  void on_data_available(dds::DataReader* r) override {
    std::lock_guard lock(take_mutex_);
    dds::SampleInfo info;
    while (r->take_next_sample(&buffer_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (buffer_.oversize) {
        oversize_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      CapturedSample s;
      s.cdr = std::span<const std::uint8_t>(buffer_.bytes.data(), buffer_.size);
      s.source_time_ns = info.source_timestamp.seconds() < 0 ? -1 : info.source_timestamp.to_ns();
      s.writer_id = writer_id_of(info.publication_handle);
      cb_(s);
    }
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
    matched_.store(s.current_count, std::memory_order_release);
  }
  void on_sample_lost(dds::DataReader*, const dds::SampleLostStatus& s) override {
    lost_.fetch_add(static_cast<std::uint64_t>(s.total_count_change), std::memory_order_relaxed);
  }

 private:
  dds::Subscriber* sub_;
  CaptureCallback cb_;
  dds::DataReader* reader_{nullptr};
  std::mutex take_mutex_;  // vendor threads only
  RawBuffer buffer_;
};

class FastCaptureParticipant final : public CaptureParticipant {
 public:
  explicit FastCaptureParticipant(const ParticipantOptions& o) {
    participant_ = create_participant(o);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (subscriber_ == nullptr) throw TransportError("fastdds: cannot create a subscriber");
  }
  ~FastCaptureParticipant() override {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  std::unique_ptr<CaptureReader> make_reader(WireType type, const std::string& name, const TopicQos& q,
                                             CaptureCallback cb) override {
    std::lock_guard lock(mutex_);
    const std::string tname = wire_type_name(type);
    if (!registered_.count(type)) {
      dds::TypeSupport ts(new RawType(tname.c_str(), type_size(type)));
      if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK)
        throw TransportError("fastdds: cannot register type " + tname);
      registered_.emplace(type, ts);
    }
    dds::Topic* topic = participant_->create_topic(name, tname, participant_->get_default_topic_qos());
    if (topic == nullptr) throw TransportError("fastdds: cannot create topic " + name);
    return std::make_unique<FastCaptureReader>(subscriber_, topic, q, type_size(type), std::move(cb));
  }

 private:
  dds::DomainParticipant* participant_{nullptr};
  dds::Subscriber* subscriber_{nullptr};
  std::mutex mutex_;
  std::map<WireType, dds::TypeSupport> registered_;
};

template <class Gen, class Plain>
bool decode(std::span<const std::uint8_t> cdr, Plain& out) noexcept {
  try {
    // FastBuffer wants a mutable pointer; deserialisation only reads.
    eprosima::fastcdr::FastBuffer buf(reinterpret_cast<char*>(const_cast<std::uint8_t*>(cdr.data())), cdr.size());
    eprosima::fastcdr::Cdr deser(buf, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
    deser.read_encapsulation();
    Gen g;
    g.deserialize(deser);
    from_wire(g, out);
    return true;
  } catch (...) {
    return false;
  }
}

}  // namespace
}  // namespace fastdds

const char* wire_type_name(WireType t) noexcept {
  switch (t) {
    case WireType::task_space_state:
      return "teleop::msg::dds_::TaskSpaceState_";
    case WireType::session_announce:
      return "teleop::msg::dds_::SessionAnnounce_";
    case WireType::monitor_report:
      return "teleop::msg::dds_::MonitorReport_";
    case WireType::clock_sync:
      return "teleop::msg::dds_::ClockSync_";
    case WireType::operator_command:
      return "teleop::msg::dds_::OperatorCommand_";
  }
  return "";
}

std::size_t max_serialized_size(WireType t) noexcept { return fastdds::type_size(t); }

bool decode_cdr(std::span<const std::uint8_t> cdr, TaskSpaceState& out) noexcept {
  return fastdds::decode<fastdds::gen::TaskSpaceState_>(cdr, out);
}
bool decode_cdr(std::span<const std::uint8_t> cdr, SessionAnnounce& out) noexcept {
  return fastdds::decode<fastdds::gen::SessionAnnounce_>(cdr, out);
}
bool decode_cdr(std::span<const std::uint8_t> cdr, MonitorReport& out) noexcept {
  return fastdds::decode<fastdds::gen::MonitorReport_>(cdr, out);
}
bool decode_cdr(std::span<const std::uint8_t> cdr, ClockSync& out) noexcept {
  return fastdds::decode<fastdds::gen::ClockSync_>(cdr, out);
}
bool decode_cdr(std::span<const std::uint8_t> cdr, OperatorCommand& out) noexcept {
  return fastdds::decode<fastdds::gen::OperatorCommand_>(cdr, out);
}

namespace detail {
std::unique_ptr<CaptureParticipant> make_fastdds_capture(const ParticipantOptions& o) {
  return std::make_unique<fastdds::FastCaptureParticipant>(o);
}
}  // namespace detail

}  // namespace teleop::transport
