// teleop_ping: round-trip diagnostic over the project's own types and transport, in the spirit
// of Cyclone's ddsperf. `pong` echoes; `ping` sends TaskSpaceState samples on absolute
// deadlines and reports round-trip percentiles. `--raw` runs the same exchange directly on the
// vendor API, so the transport's overhead shows as a ratio measured in the same run.
#include "ping_stats.hpp"
#include "teleop/transport/participant.hpp"
#include "teleop/transport/raw_ping.hpp"
#include "teleop/transport/topics.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <sys/prctl.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <optional>
#include <thread>

namespace tp = teleop::transport;

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

struct Common {
  std::string dds;
  int domain = 0;
  bool raw = false;
  bool reliable = false;
  bool fastdds_shm = false;
  std::string qos_file;
  double match_timeout_s = 20.0;
};

struct PingArgs {
  double rate_hz = 1000.0;
  std::size_t samples = 10000;
  double timeout_ms = 1000.0;
  bool json = false;
  bool interleave = false;
};

tp::ParticipantOptions participant_options(const Common& c) {
  tp::ParticipantOptions o;
  o.vendor = *tp::parse_vendor(c.dds);
  o.domain_id = c.domain;
  if (c.fastdds_shm) o.fastdds_shm = true;
  o.name = "teleop_ping";
  return o;
}

tp::TopicQos ping_qos(const Common& c) {
  const tp::QosProfile profile = c.qos_file.empty() ? tp::default_qos_profile() : tp::load_qos_profile(c.qos_file);
  tp::TopicQos q = profile.at(tp::kQosPing);
  if (c.reliable) q.reliability = tp::Reliability::reliable;
  return q;
}

std::chrono::milliseconds match_timeout(const Common& c) {
  return std::chrono::milliseconds(static_cast<long>(c.match_timeout_s * 1000));
}

void sleep_until_ns(std::int64_t t_ns) {
  timespec ts{static_cast<time_t>(t_ns / 1'000'000'000), static_cast<long>(t_ns % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// Replies land here from the vendor's listener thread.
struct ReplyLog {
  explicit ReplyLog(std::size_t n) : rtt_ns(n) {
    for (auto& v : rtt_ns) v.store(-1, std::memory_order_relaxed);
  }
  void record(std::uint64_t seq, std::int64_t stamp_ns, std::uint32_t tag) noexcept {
    const std::int64_t now = tp::monotonic_ns();
    first_reply.store(true, std::memory_order_release);
    pong_tag.store(tag, std::memory_order_relaxed);
    if (seq < base) return;  // warm-up
    const std::uint64_t i = seq - base;
    if (i >= rtt_ns.size()) return;
    std::int64_t expected = -1;
    if (rtt_ns[i].compare_exchange_strong(expected, now - stamp_ns)) received.fetch_add(1, std::memory_order_relaxed);
  }
  std::uint64_t base = 1ULL << 32;  // warm-up pings use seq below this
  std::vector<std::atomic<std::int64_t>> rtt_ns;
  std::atomic<std::size_t> received{0};
  std::atomic<bool> first_reply{false};
  std::atomic<std::uint32_t> pong_tag{0};
};

// One measuring channel of a ping (transport or raw mode): its endpoints and its replies.
class PingChannel {
 public:
  PingChannel(bool raw, const tp::ParticipantOptions& po, const tp::TopicQos& qos, std::size_t samples, double rate_hz)
      : mode(raw ? "raw" : "transport"), log(samples) {
    if (raw) {
      raw_ = tp::make_raw_pinger(
          {po, qos, tp::topics::ping_request(mode), tp::topics::ping_reply(mode)},
          [this](std::uint64_t seq, std::int64_t stamp, std::uint32_t tag) { log.record(seq, stamp, tag); });
      return;
    }
    // Transport mode: Writer/Reader over the plain struct, replies validated (role follower, seq).
    participant_ = std::make_unique<tp::Participant>(po);
    writer_.emplace(participant_->make_writer<tp::TaskSpaceState>(tp::topics::ping_request(mode), qos));
    tp::ReaderOptions ro;
    ro.rules.expected_role = tp::Role::follower;
    ro.queue = false;
    reader_.emplace(participant_->make_reader<tp::TaskSpaceState>(
        tp::topics::ping_reply(mode), qos, ro,
        [this](const tp::TaskSpaceState& s) { log.record(s.seq, s.stamp_ns, s.session_id); }));
    msg_.role = tp::Role::leader;
    msg_.dim = 3;
    msg_.period_ns = static_cast<std::int64_t>(1e9 / rate_hz);
  }
  [[nodiscard]] bool send(std::uint64_t seq, std::int64_t stamp_ns) noexcept {
    if (raw_) return raw_->send(seq, stamp_ns);
    msg_.seq = seq;
    msg_.stamp_ns = stamp_ns;
    return writer_->write(msg_);
  }
  [[nodiscard]] bool wait_for_match(std::chrono::milliseconds t) {
    if (raw_) return raw_->wait_for_match(t);
    return writer_->wait_for_match(t) && reader_->wait_for_match(t);
  }
  // Transport mode only: the first incompatible-QoS event, as "topic (policy X)".
  [[nodiscard]] std::optional<std::string> incompatible_qos() {
    tp::Event e;
    while (participant_ && participant_->poll_event(e)) {
      if (e.kind == tp::EventKind::requested_incompatible_qos || e.kind == tp::EventKind::offered_incompatible_qos)
        return std::string(e.topic.data()) + " (policy " + e.policy.data() + ")";
    }
    return std::nullopt;
  }
  [[nodiscard]] std::uint64_t rejected() const { return reader_ ? reader_->rejects().total_rejected() : 0; }

  const std::string mode;
  ReplyLog log;

 private:
  std::unique_ptr<tp::Participant> participant_;
  std::optional<tp::Writer<tp::TaskSpaceState>> writer_;
  std::optional<tp::Reader<tp::TaskSpaceState>> reader_;
  std::unique_ptr<tp::RawPingEndpoint> raw_;
  tp::TaskSpaceState msg_;
};

int run_ping(const Common& c, const PingArgs& a) {
  const tp::ParticipantOptions po = participant_options(c);
  const tp::TopicQos qos = ping_qos(c);
  // --interleave: both modes in one run, alternating sample by sample, so both see the same
  // machine state to the microsecond (the fairest transport-vs-raw comparison on a busy host).
  std::vector<std::unique_ptr<PingChannel>> channels;
  if (a.interleave) {
    channels.push_back(std::make_unique<PingChannel>(false, po, qos, a.samples, a.rate_hz));
    channels.push_back(std::make_unique<PingChannel>(true, po, qos, a.samples, a.rate_hz));
  } else {
    channels.push_back(std::make_unique<PingChannel>(c.raw, po, qos, a.samples, a.rate_hz));
  }

  for (auto& ch : channels) {
    if (ch->wait_for_match(match_timeout(c))) continue;
    if (auto why = ch->incompatible_qos()) {
      std::cerr << "teleop_ping: the pong's QoS is incompatible on " << *why
                << ": both ends must use the same --reliable and QoS profile.\n";
      return 2;
    }
    std::cerr << "teleop_ping: no pong matched on " << tp::topics::ping_request(ch->mode) << " within "
              << c.match_timeout_s << " s. Is `teleop_ping pong --dds <vendor>" << (ch->mode == "raw" ? " --raw" : "")
              << (a.interleave ? " --both" : "") << "` running on domain " << c.domain
              << "? Both ends must use the same mode (--raw or not) and the same --reliable.\n";
    return 2;
  }
  // Matching is asymmetric: ping until the first reply comes back, then a short warm-up.
  std::uint64_t seq = 1;
  const std::int64_t warm_deadline = tp::monotonic_ns() + static_cast<std::int64_t>(c.match_timeout_s * 1e9);
  for (auto& ch : channels) {
    while (!ch->log.first_reply.load(std::memory_order_acquire)) {
      if (tp::monotonic_ns() > warm_deadline || g_stop.load()) {
        std::cerr << "teleop_ping: matched, but no " << ch->mode << " reply arrived within " << c.match_timeout_s
                  << " s\n";
        return 2;
      }
      (void)ch->send(seq++, tp::monotonic_ns());
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  const std::size_t n_ch = channels.size();
  const auto period_ns = static_cast<std::int64_t>(1e9 / (a.rate_hz * static_cast<double>(n_ch)));
  for (int i = 0; i < 200 && !g_stop.load(); ++i) {
    for (auto& ch : channels) (void)ch->send(seq, tp::monotonic_ns());
    ++seq;
    std::this_thread::sleep_for(std::chrono::nanoseconds(period_ns * static_cast<std::int64_t>(n_ch)));
  }

  // Absolute deadlines: one late wake-up does not shift the later ones. Timer slack 1 ns.
  prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
  std::int64_t next = tp::monotonic_ns() + period_ns;
  std::size_t send_failures = 0;
  for (std::size_t i = 0; i < a.samples * n_ch && !g_stop.load(); ++i) {
    sleep_until_ns(next);
    next += period_ns;
    // Interleaved: the order within each round alternates (0,1 then 1,0), so neither mode
    // always follows the wake-up or the other mode's reply.
    const std::size_t round = i / n_ch;
    PingChannel& ch = *channels[(i + round) % n_ch];
    if (!ch.send(ch.log.base + round, tp::monotonic_ns())) ++send_failures;
  }
  const auto timeout_ns = static_cast<std::int64_t>(a.timeout_ms * 1e6);
  const std::int64_t give_up = tp::monotonic_ns() + timeout_ns;
  auto all_in = [&] {
    for (auto& ch : channels) {
      if (ch->log.received.load() < a.samples) return false;
    }
    return true;
  };
  while (!all_in() && tp::monotonic_ns() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(1));

  for (auto& ch : channels) {
    std::vector<std::int64_t> rtt(a.samples);
    for (std::size_t i = 0; i < a.samples; ++i) rtt[i] = ch->log.rtt_ns[i].load();
    const teleop::tools::RttSummary s = teleop::tools::summarize(rtt, timeout_ns);
    const std::string pong_name = tp::vendor_from_pong_tag(ch->log.pong_tag.load());
    if (a.json) {
      nlohmann::ordered_json j;  // keys in the documented order
      j["mode"] = ch->mode;
      j["ping_dds"] = c.dds;
      j["pong_dds"] = pong_name;
      j["samples"] = s.samples;
      j["lost"] = s.lost;
      j["rtt_us"] = {{"p50", s.p50_us}, {"p90", s.p90_us}, {"p99", s.p99_us}, {"max", s.max_us}};
      j["reliable"] = c.reliable;
      j["rate_hz"] = a.rate_hz;
      j["interleaved"] = a.interleave;
      std::cout << j.dump() << std::endl;
    } else {
      std::printf("teleop_ping %s %s -> %s, %s, %zu samples at %.0f Hz%s\n", ch->mode.c_str(), c.dds.c_str(),
                  pong_name.c_str(), c.reliable ? "reliable" : "best effort", s.samples, a.rate_hz,
                  a.interleave ? " (interleaved with the other mode)" : "");
      std::printf("  lost %zu, replies rejected by validation %llu\n", s.lost,
                  static_cast<unsigned long long>(ch->rejected()));
      std::printf("  rtt us: p50 %.1f  p90 %.1f  p99 %.1f  max %.1f\n", s.p50_us, s.p90_us, s.p99_us, s.max_us);
    }
  }
  if (send_failures > 0) std::cerr << "teleop_ping: " << send_failures << " writes failed\n";
  return 0;
}

// Transport-mode echo: validated requests are answered from the reader's callback.
struct TransportPong {
  TransportPong(const tp::ParticipantOptions& po, const tp::TopicQos& qos)
      : participant(po), writer(participant.make_writer<tp::TaskSpaceState>(tp::topics::ping_reply("transport"), qos)) {
    tp::ReaderOptions ro;
    ro.rules.expected_role = tp::Role::leader;
    ro.queue = false;
    const std::uint32_t tag = tp::pong_tag(po.vendor);
    reader.emplace(participant.make_reader<tp::TaskSpaceState>(tp::topics::ping_request("transport"), qos, ro,
                                                               [this, tag](const tp::TaskSpaceState& s) {
                                                                 tp::TaskSpaceState reply = s;
                                                                 reply.role = tp::Role::follower;
                                                                 reply.session_id = tag;
                                                                 (void)writer.write(reply);
                                                               }));
  }
  void print_events() {
    tp::Event e;
    while (participant.poll_event(e)) {
      std::cerr << "teleop_pong: " << tp::to_string(e.kind) << " on " << e.topic.data() << " (now " << e.current_count
                << ")" << (e.policy[0] ? std::string(" policy ") + e.policy.data() : std::string()) << std::endl;
    }
  }
  tp::Participant participant;
  tp::Writer<tp::TaskSpaceState> writer;
  std::optional<tp::Reader<tp::TaskSpaceState>> reader;
};

int run_pong(const Common& c, double duration_s, bool both) {
  const tp::ParticipantOptions po = participant_options(c);
  const tp::TopicQos qos = ping_qos(c);
  const std::int64_t end =
      duration_s > 0 ? tp::monotonic_ns() + static_cast<std::int64_t>(duration_s * 1e9) : INT64_MAX;
  std::unique_ptr<tp::RawPingEndpoint> raw;
  std::unique_ptr<TransportPong> transport;
  if (c.raw || both) {
    raw = tp::make_raw_ponger({po, qos, tp::topics::ping_request("raw"), tp::topics::ping_reply("raw")});
    std::cerr << "teleop_pong: raw mode on " << c.dds << ", domain " << c.domain << ", echoing "
              << tp::topics::ping_request("raw") << " -> " << tp::topics::ping_reply("raw") << std::endl;
  }
  if (!c.raw || both) {
    transport = std::make_unique<TransportPong>(po, qos);
    std::cerr << "teleop_pong: transport mode on " << c.dds << ", domain " << c.domain << ", echoing "
              << tp::topics::ping_request("transport") << " -> " << tp::topics::ping_reply("transport") << std::endl;
  }
  while (!g_stop.load() && tp::monotonic_ns() < end) {
    if (transport) transport->print_events();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "teleop_ping: round-trip diagnostic over the teleop wire types.\n"
      "Start `teleop_ping pong --dds cyclonedds` on one side, then\n"
      "`teleop_ping ping --dds fastdds --rate 1000 --samples 10000 --json` on the other.\n"
      "Without --raw both ends use the project's transport (Writer/Reader, conversion, validation);\n"
      "with --raw both use the vendor API directly, so the transport's overhead is the ratio of the\n"
      "two runs. The mode is part of the topic name: a ping and a pong in different modes never match.\n"
      "Topics: rt/teleop/ping/<transport|raw>/{request,reply}; QoS class 'ping' of the profile."};
  app.require_subcommand(1);
  Common c;
  PingArgs a;
  double duration_s = 0;
  bool both = false;
  auto add_common = [&c](CLI::App* sub) {
    sub->add_option("--dds", c.dds, "DDS vendor of this end")
        ->required()
        ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
    sub->add_option("--domain", c.domain, "DDS domain id")->capture_default_str();
    sub->add_flag("--raw", c.raw, "use the vendor API directly instead of the transport (both ends)");
    sub->add_flag("--reliable", c.reliable, "RELIABLE instead of the profile's BEST_EFFORT (both ends)");
    sub->add_option("--qos", c.qos_file, "QoS profile YAML (class 'ping'); default: the built-in profile")
        ->check(CLI::ExistingFile);
    sub->add_flag("--fastdds-shm", c.fastdds_shm,
                  "Fast DDS: enable shared memory + data-sharing (also TELEOP_FASTDDS_SHM=1)");
    sub->add_option("--match-timeout", c.match_timeout_s, "seconds to wait for the peer")->capture_default_str();
  };
  CLI::App* ping = app.add_subcommand("ping", "send samples and measure the round trip");
  add_common(ping);
  ping->add_option("--rate", a.rate_hz, "send rate (Hz), paced on absolute deadlines")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 100000.0));
  ping->add_option("--samples", a.samples, "measured samples")->capture_default_str()->check(CLI::Range(1, 100000000));
  ping->add_option("--timeout-ms", a.timeout_ms, "a reply later than this counts as lost")->capture_default_str();
  ping->add_flag("--interleave", a.interleave,
                 "measure transport and raw in one run, alternating sample by sample (pong needs --both); "
                 "--rate is per mode; prints one line per mode");
  ping->add_flag("--json", a.json,
                 "print one JSON line: mode, ping_dds, pong_dds, samples, lost, rtt_us{p50,p90,p99,max}");
  CLI::App* pong = app.add_subcommand("pong", "echo every ping until SIGINT/SIGTERM");
  add_common(pong);
  pong->add_flag("--both", both, "echo transport and raw mode at the same time (for ping --interleave)");
  pong->add_option("--duration", duration_s, "stop after this many seconds (0: run until a signal)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    return ping->parsed() ? run_ping(c, a) : run_pong(c, duration_s, both);
  } catch (const std::exception& e) {
    std::cerr << "teleop_ping: " << e.what() << "\n";
    return 1;
  }
}
