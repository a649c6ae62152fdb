// Cyclone DDS capture readers: dds_takecdr hands out the received serdata, whose serialized
// form (encapsulation header included) is copied out as it arrived; no sample is built.
#include "cyclonedds_common.hpp"
#include "teleop/transport/raw_capture.hpp"

#include <dds/ddsi/ddsi_serdata.h>

#include <mutex>
#include <vector>

namespace teleop::transport {

namespace cyclonedds {
namespace {

const dds_topic_descriptor_t* descriptor(WireType t) {
  switch (t) {
    case WireType::task_space_state:
      return &teleop_msg_dds__TaskSpaceState__desc;
    case WireType::session_announce:
      return &teleop_msg_dds__SessionAnnounce__desc;
    case WireType::monitor_report:
      return &teleop_msg_dds__MonitorReport__desc;
    case WireType::clock_sync:
      return &teleop_msg_dds__ClockSync__desc;
    case WireType::operator_command:
      return &teleop_msg_dds__OperatorCommand__desc;
  }
  return nullptr;
}

class CycCaptureReader final : public CaptureReader {
 public:
  CycCaptureReader(dds_entity_t participant, dds_entity_t topic, const std::string& name, const TopicQos& q,
                   std::size_t max_size, CaptureCallback cb)
      : cb_(std::move(cb)) {
    bytes_.resize(max_size);
    dds_qos_t* qos = make_qos(q);
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_data_available(l, &CycCaptureReader::on_data);
    dds_lset_subscription_matched(l, &CycCaptureReader::on_matched);
    dds_lset_sample_lost(l, &CycCaptureReader::on_lost);
    reader_ = dds_create_reader(participant, topic, qos, l);
    dds_delete_listener(l);
    dds_delete_qos(qos);
    if (reader_ < 0)
      throw TransportError("cyclonedds: cannot create a capture reader on " + name + ": " + error_text(reader_));
  }
  ~CycCaptureReader() override { dds_delete(reader_); }  // waits for listener calls in progress

 private:
  static constexpr std::uint32_t kBatch = 16;
  static void on_data(dds_entity_t reader, void* arg) {
    auto* self = static_cast<CycCaptureReader*>(arg);
    std::lock_guard lock(self->take_mutex_);
    for (;;) {
      ddsi_serdata* sds[kBatch] = {};
      dds_sample_info_t infos[kBatch];
      const dds_return_t n = dds_takecdr(reader, sds, kBatch, infos, DDS_ANY_STATE);
      if (n <= 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        if (infos[i].valid_data) self->deliver(sds[i], infos[i]);
        ddsi_serdata_unref(sds[i]);
      }
    }
  }
  void deliver(const ddsi_serdata* sd, const dds_sample_info_t& info) {
    const std::uint32_t size = ddsi_serdata_size(sd);
    if (size > bytes_.size()) {
      oversize_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    ddsi_serdata_to_ser(sd, 0, size, bytes_.data());
    CapturedSample s;
    s.cdr = std::span<const std::uint8_t>(bytes_.data(), size);
    s.source_time_ns = info.source_timestamp;
    s.writer_id = info.publication_handle;
    cb_(s);
  }
  static void on_matched(dds_entity_t, const dds_subscription_matched_status_t s, void* arg) {
    static_cast<CycCaptureReader*>(arg)->matched_.store(static_cast<std::int32_t>(s.current_count),
                                                        std::memory_order_release);
  }
  static void on_lost(dds_entity_t, const dds_sample_lost_status_t s, void* arg) {
    static_cast<CycCaptureReader*>(arg)->lost_.fetch_add(static_cast<std::uint64_t>(s.total_count_change),
                                                         std::memory_order_relaxed);
  }

  CaptureCallback cb_;
  dds_entity_t reader_{0};
  std::mutex take_mutex_;  // vendor threads only
  std::vector<std::uint8_t> bytes_;
};

class CycCaptureParticipant final : public CaptureParticipant {
 public:
  explicit CycCaptureParticipant(const ParticipantOptions& o) : participant_(create_participant(o)) {}
  ~CycCaptureParticipant() override { dds_delete(participant_); }
  std::unique_ptr<CaptureReader> make_reader(WireType type, const std::string& name, const TopicQos& q,
                                             CaptureCallback cb) override {
    const dds_entity_t topic = dds_create_topic(participant_, descriptor(type), name.c_str(), nullptr, nullptr);
    if (topic < 0) throw TransportError("cyclonedds: cannot create topic " + name + ": " + error_text(topic));
    return std::make_unique<CycCaptureReader>(participant_, topic, name, q, max_serialized_size(type), std::move(cb));
  }

 private:
  dds_entity_t participant_;
};

}  // namespace
}  // namespace cyclonedds

namespace detail {
std::unique_ptr<CaptureParticipant> make_cyclonedds_capture(const ParticipantOptions& o) {
  return std::make_unique<cyclonedds::CycCaptureParticipant>(o);
}
}  // namespace detail

}  // namespace teleop::transport
