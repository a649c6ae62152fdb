// Raw Fast DDS ping/pong: DataWriter/DataReader of the generated type and a bare listener.
#include "fastdds_common.hpp"
#include "teleop/transport/raw_ping.hpp"

#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <thread>

namespace teleop::transport::fastdds {
namespace {

class FastRaw final : public RawPingEndpoint, public dds::DataReaderListener {
 public:
  FastRaw(const RawPingOptions& o, bool echo, std::function<void(std::uint64_t, std::int64_t, std::uint32_t)> on_reply)
      : echo_(echo), on_reply_(std::move(on_reply)) {
    const bool shm = fastdds_shm_enabled(o.participant);
    participant_ = create_participant(o.participant);
    dds::TypeSupport ts(new gen::TaskSpaceState_PubSubType());
    ts.register_type(participant_);
    const std::string& out_name = echo ? o.reply_topic : o.request_topic;
    const std::string& in_name = echo ? o.request_topic : o.reply_topic;
    dds::Topic* out = participant_->create_topic(out_name, ts.get_type_name(), participant_->get_default_topic_qos());
    dds::Topic* in = participant_->create_topic(in_name, ts.get_type_name(), participant_->get_default_topic_qos());
    auto* pub = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    auto* sub = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (out == nullptr || in == nullptr || pub == nullptr || sub == nullptr)
      throw TransportError("fastdds raw: set-up failed");
    writer_ = pub->create_datawriter(out, writer_qos(*pub, o.qos, shm), nullptr, dds::StatusMask::none());
    reader_ = sub->create_datareader(in, reader_qos(*sub, o.qos, shm), this, dds::StatusMask::data_available());
    if (writer_ == nullptr || reader_ == nullptr) throw TransportError("fastdds raw: endpoint creation failed");
    request_.role(1);
    request_.dim(3);
  }
  ~FastRaw() override {
    reader_->set_listener(nullptr);
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  bool send(std::uint64_t seq, std::int64_t stamp_ns) noexcept override {
    request_.seq(seq);
    request_.stamp_ns(stamp_ns);
    return writer_->write(&request_);
  }
  bool wait_for_match(std::chrono::milliseconds timeout) override {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      dds::PublicationMatchedStatus ps;
      dds::SubscriptionMatchedStatus ss;
      writer_->get_publication_matched_status(ps);
      reader_->get_subscription_matched_status(ss);
      if (ps.current_count > 0 && ss.current_count > 0) return true;
      if (std::chrono::steady_clock::now() >= deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  void on_data_available(dds::DataReader* r) override {
    dds::SampleInfo info;
    while (r->take_next_sample(&in_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (echo_) {
        in_.role(2);
        in_.session_id(pong_tag(Vendor::fastdds));
        writer_->write(&in_);
      } else {
        on_reply_(in_.seq(), in_.stamp_ns(), in_.session_id());
      }
    }
  }

 private:
  bool echo_;
  std::function<void(std::uint64_t, std::int64_t, std::uint32_t)> on_reply_;
  dds::DomainParticipant* participant_{nullptr};
  dds::DataWriter* writer_{nullptr};
  dds::DataReader* reader_{nullptr};
  gen::TaskSpaceState_ request_;
  gen::TaskSpaceState_ in_;
};

}  // namespace
}  // namespace teleop::transport::fastdds

namespace teleop::transport::detail {
std::unique_ptr<RawPingEndpoint> make_fastdds_raw(
    const RawPingOptions& o, bool echo, std::function<void(std::uint64_t, std::int64_t, std::uint32_t)> on_reply) {
  return std::make_unique<fastdds::FastRaw>(o, echo, std::move(on_reply));
}
}  // namespace teleop::transport::detail
