// Raw Cyclone DDS ping/pong: writer/reader of the idlc type and a bare C listener.
#include "cyclonedds_common.hpp"
#include "teleop/transport/raw_ping.hpp"

#include <thread>

namespace teleop::transport::cyclonedds {
namespace {

class CycRaw final : public RawPingEndpoint {
 public:
  CycRaw(const RawPingOptions& o, bool echo, std::function<void(std::uint64_t, std::int64_t, std::uint32_t)> on_reply)
      : echo_(echo), on_reply_(std::move(on_reply)) {
    participant_ = create_participant(o.participant);
    const std::string& out_name = echo ? o.reply_topic : o.request_topic;
    const std::string& in_name = echo ? o.request_topic : o.reply_topic;
    const dds_entity_t out =
        dds_create_topic(participant_, &teleop_msg_dds__TaskSpaceState__desc, out_name.c_str(), nullptr, nullptr);
    const dds_entity_t in =
        dds_create_topic(participant_, &teleop_msg_dds__TaskSpaceState__desc, in_name.c_str(), nullptr, nullptr);
    if (out < 0 || in < 0) throw TransportError("cyclonedds raw: topic creation failed");
    dds_qos_t* qos = make_qos(o.qos);
    writer_ = dds_create_writer(participant_, out, qos, nullptr);
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_data_available(l, &CycRaw::on_data);
    reader_ = dds_create_reader(participant_, in, qos, l);
    dds_delete_listener(l);
    dds_delete_qos(qos);
    if (writer_ < 0 || reader_ < 0) throw TransportError("cyclonedds raw: endpoint creation failed");
    request_.role = 1;
    request_.dim = 3;
  }
  ~CycRaw() override { dds_delete(participant_); }
  bool send(std::uint64_t seq, std::int64_t stamp_ns) noexcept override {
    request_.seq = seq;
    request_.stamp_ns = stamp_ns;
    return dds_write(writer_, &request_) == DDS_RETCODE_OK;
  }
  bool wait_for_match(std::chrono::milliseconds timeout) override {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      dds_publication_matched_status_t ps{};
      dds_subscription_matched_status_t ss{};
      dds_get_publication_matched_status(writer_, &ps);
      dds_get_subscription_matched_status(reader_, &ss);
      if (ps.current_count > 0 && ss.current_count > 0) return true;
      if (std::chrono::steady_clock::now() >= deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

 private:
  static void on_data(dds_entity_t reader, void* arg) {
    auto* self = static_cast<CycRaw*>(arg);
    void* ptr = &self->in_;
    dds_sample_info_t info;
    while (dds_take(reader, &ptr, &info, 1, 1) > 0) {
      if (!info.valid_data) continue;
      if (self->echo_) {
        self->in_.role = 2;
        self->in_.session_id = pong_tag(Vendor::cyclonedds);
        dds_write(self->writer_, &self->in_);
      } else {
        self->on_reply_(self->in_.seq, self->in_.stamp_ns, self->in_.session_id);
      }
    }
  }

  bool echo_;
  std::function<void(std::uint64_t, std::int64_t, std::uint32_t)> on_reply_;
  dds_entity_t participant_{0};
  dds_entity_t writer_{0};
  dds_entity_t reader_{0};
  teleop_msg_dds__TaskSpaceState_ request_{};
  teleop_msg_dds__TaskSpaceState_ in_{};
};

}  // namespace
}  // namespace teleop::transport::cyclonedds

namespace teleop::transport::detail {
std::unique_ptr<RawPingEndpoint> make_cyclonedds_raw(
    const RawPingOptions& o, bool echo, std::function<void(std::uint64_t, std::int64_t, std::uint32_t)> on_reply) {
  return std::make_unique<cyclonedds::CycRaw>(o, echo, std::move(on_reply));
}
}  // namespace teleop::transport::detail
