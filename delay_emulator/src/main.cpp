// teleop_delay: the DDS relay between the leader's domain and the follower's domain that
// injects the link behaviour of one profile file (delay, jitter, trace, loss, duplication,
// reordering, bandwidth; per topic and direction, seeded). Samples are forwarded unchanged
// (source stamps and sequence numbers preserved); the listener threads stamp each arrival
// and hand it over lock-free; one relay thread releases samples at their scheduled times.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "teleop/delay/delay_line.hpp"
#include "teleop/delay_emulator/profile.hpp"
#include "teleop/runtime/periodic_loop.hpp"
#include "teleop/runtime/realtime.hpp"
#include "teleop/runtime/shutdown.hpp"
#include "teleop/transport/participant.hpp"
#include "teleop/transport/topics.hpp"

namespace {

using namespace teleop;

enum Exit : int { kOk = 0, kInternal = 1, kUsage = 2, kTransport = 6 };

class ChannelBase {
 public:
  virtual ~ChannelBase() = default;
  virtual void pump(std::int64_t now_ns) noexcept = 0;
  [[nodiscard]] virtual std::optional<std::int64_t> next_release_ns() const noexcept = 0;
  [[nodiscard]] virtual nlohmann::json stats() const = 0;
  [[nodiscard]] virtual const std::string& name() const noexcept = 0;
};

template <class T>
class Channel final : public ChannelBase {
 public:
  Channel(std::string name, const delay::LinkProfile& link, transport::Participant& from, transport::Participant& to,
          const std::string& topic, const transport::TopicQos& qos)
      : name_(std::move(name)), link_(link), line_(link, 16384), lateness_(5e-6, 200000), in_flight_(20e-6, 100000) {
    transport::ReaderOptions ro;
    ro.rules.check_seq = false;  // relay everything as it came, duplicates and all
    writer_.emplace(to.make_writer<T>(topic, qos));
    // Arrivals on CLOCK_MONOTONIC (the reader's default), stamped on the listener thread.
    reader_.emplace(from.make_reader<T, kInDepth>(topic, qos, ro));
  }

  void pump(std::int64_t now_ns) noexcept override {
    transport::Sample<T> s;
    while (reader_->try_take(s)) (void)line_.push(s.arrival_ns, s.msg, sizeof(T));
    while (auto r = line_.pop(now_ns)) {
      if (!writer_->write(r->sample)) ++write_failures_;
      const std::int64_t done = runtime::monotonic_ns();
      lateness_.add(static_cast<double>(done - r->release_ns) * 1e-9);
      in_flight_.add(static_cast<double>(done - r->send_ns) * 1e-9);
    }
  }
  std::optional<std::int64_t> next_release_ns() const noexcept override { return line_.next_release_ns(); }
  const std::string& name() const noexcept override { return name_; }

  nlohmann::json stats() const override {
    const auto& c = line_.counters();
    const auto& h = line_.delay_histogram();
    auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
    // The ring's overflows (listener_drops) apart from the validation rejects. queue_full is read
    // first: the listener may add one between the two reads, which must not wrap the difference.
    const std::uint64_t full = reader_->rejects().count(transport::RejectReason::queue_full);
    const std::uint64_t rejected = reader_->rejects().total_rejected();
    return {{"channel", name_},
            {"sent", c.sent},
            {"delivered", c.delivered},
            {"lost", c.lost},
            {"queue_dropped", c.queue_dropped},
            {"overflow", c.overflow},
            {"duplicated", c.duplicated},
            {"order_clamped", c.order_clamped},
            {"listener_drops", full},
            {"write_failures", write_failures_},
            {"reader_rejects", rejected > full ? rejected - full : 0},
            {"loss_rate", c.loss_rate()},
            {"configured",
             {{"delay_s", link_.delay_s},
              {"mean_delay_s", delay::expected_mean_delay_s(link_)},
              {"loss_rate", delay::expected_loss_rate(link_.loss)},
              {"duplicate_p", link_.duplicate_p},
              {"reorder", link_.allow_reorder},
              {"seed", link_.seed}}},
            {"scheduled_delay_s",
             {{"mean", num(h.count() ? h.mean() : NAN)},
              {"p50", num(h.percentile(0.5))},
              {"p99", num(h.percentile(0.99))},
              {"max", num(h.max())},
              {"stddev", h.stddev()}}},
            {"delivered_delay_s",
             {{"mean", num(in_flight_.count() ? in_flight_.mean() : NAN)},
              {"p50", num(in_flight_.percentile(0.5))},
              {"p99", num(in_flight_.percentile(0.99))},
              {"max", num(in_flight_.max())}}},
            {"release_lateness_us",
             {{"p50", num(lateness_.percentile(0.5) * 1e6)},
              {"p99", num(lateness_.percentile(0.99) * 1e6)},
              {"max", num(lateness_.max() * 1e6)}}}};
  }

 private:
  std::string name_;
  delay::LinkProfile link_;
  static constexpr std::size_t kInDepth = 1024;  // a second at 1 kHz between two pumps
  std::uint64_t write_failures_ = 0;
  delay::DelayLine<T> line_;
  delay::Histogram lateness_;   // written - scheduled release: the relay's own timing error
  delay::Histogram in_flight_;  // written - received: the delay it actually added
  // Reader last: destroyed first, so no callback runs into a dead channel.
  std::optional<transport::Writer<T>> writer_;
  std::optional<transport::Reader<T, kInDepth>> reader_;
};

void print_table(const nlohmann::json& chans) {
  std::printf("%-26s %8s %9s %6s %5s %7s %10s %10s %10s %9s\n", "channel", "sent", "delivered", "lost", "dup", "loss%",
              "cfg_ms", "sched_p50", "deliv_p99", "late_p99us");
  for (const auto& c : chans) {
    auto g = [](const nlohmann::json& v) { return v.is_null() ? NAN : v.get<double>(); };
    std::printf(
        "%-26s %8llu %9llu %6llu %5llu %7.3f %10.3f %10.3f %10.3f %9.1f\n", c["channel"].get<std::string>().c_str(),
        static_cast<unsigned long long>(c["sent"].get<std::uint64_t>()),
        static_cast<unsigned long long>(c["delivered"].get<std::uint64_t>()),
        static_cast<unsigned long long>(c["lost"].get<std::uint64_t>()),
        static_cast<unsigned long long>(c["duplicated"].get<std::uint64_t>()), 100.0 * c["loss_rate"].get<double>(),
        1e3 * c["configured"]["mean_delay_s"].get<double>(), 1e3 * g(c["scheduled_delay_s"]["p50"]),
        1e3 * g(c["delivered_delay_s"]["p99"]), g(c["release_lateness_us"]["p99"]));
  }
  std::fflush(stdout);
}

struct RelayOptions {
  std::string profile_file, leader_dds = "fastdds", follower_dds = "cyclonedds", json_file;
  int leader_domain = 0, follower_domain = 1, fifo = 0, spin_us = 0;
  double duration_s = 0.0, stats_interval_s = 0.0;
  std::optional<std::uint64_t> seed;
  bool quiet = false;
};

void add_options(CLI::App& app, RelayOptions& o) {
  app.footer(
      "Examples:\n"
      "  teleop_delay --profile deploy/profiles/dissertation.yaml --leader-domain 0 --leader-dds fastdds \\\n"
      "               --follower-domain 1 --follower-dds cyclonedds --json out/delay.json\n"
      "  teleop_delay --profile deploy/profiles/lossy.yaml --seed 7 --duration 30\n"
      "Exit codes: 0 done (duration or SIGINT/SIGTERM; statistics printed), 1 internal error,\n"
      "  2 bad command line or profile (file, field, reason), 6 DDS failure.");
  app.add_option("--profile", o.profile_file, "link profile YAML (deploy/profiles/)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--leader-domain", o.leader_domain, "DDS domain of the leader")->capture_default_str();
  app.add_option("--follower-domain", o.follower_domain, "DDS domain of the follower")->capture_default_str();
  app.add_option("--leader-dds", o.leader_dds, "vendor on the leader's domain")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}))
      ->capture_default_str();
  app.add_option("--follower-dds", o.follower_dds, "vendor on the follower's domain")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}))
      ->capture_default_str();
  app.add_option("--seed", o.seed, "override the profile's seed (every direction derives its own from it)");
  app.add_option("--duration", o.duration_s, "stop after this many seconds (0: until SIGINT/SIGTERM)")
      ->capture_default_str();
  app.add_option("--stats-interval", o.stats_interval_s,
                 "print the statistics table every S seconds (0: only at the end)");
  app.add_option("--json", o.json_file, "write the final statistics as JSON to this file");
  app.add_option("--fifo", o.fifo, "SCHED_FIFO priority of the relay thread (0: normal)")->check(CLI::Range(0, 99));
  app.add_option("--spin-us", o.spin_us,
                 "wake this many us before a scheduled release and spin to it: removes the timer's wake-up "
                 "latency from the release for that much busy CPU per release (0: sleep to the release)")
      ->check(CLI::Range(0, 500))
      ->capture_default_str();
  app.add_flag("-q,--quiet", o.quiet, "only the final JSON line on stdout");
}

// One channel per topic class of the profile and direction, from the domain it comes from to
// the other. Throws transport::TransportError.
void open_channels(const delay_emulator::EmulatorProfile& prof, transport::Participant& pl, transport::Participant& pf,
                   std::vector<std::unique_ptr<ChannelBase>>& chans) {
  using transport::Role;
  for (const auto& [cls, link] : prof.topics) {
    for (const Role from : {Role::leader, Role::follower}) {
      const bool l2f = from == Role::leader;
      const delay::LinkProfile& lp = l2f ? link.links.leader_to_follower : link.links.follower_to_leader;
      transport::Participant& src = l2f ? pl : pf;
      transport::Participant& dst = l2f ? pf : pl;
      const std::string name = cls + (l2f ? " leader->follower" : " follower->leader");
      if (cls == "state")
        chans.push_back(std::make_unique<Channel<transport::TaskSpaceState>>(name, lp, src, dst,
                                                                             transport::topics::state(from), link.qos));
      else if (cls == "announce")
        chans.push_back(std::make_unique<Channel<transport::SessionAnnounce>>(
            name, lp, src, dst, transport::topics::announce(from), link.qos));
      else if (cls == "monitor")
        chans.push_back(std::make_unique<Channel<transport::MonitorReport>>(
            name, lp, src, dst, transport::topics::monitor(from), link.qos));
      else if (cls == "clock")  // requests travel from the leader's side, replies back to it
        chans.push_back(std::make_unique<Channel<transport::ClockSync>>(
            name, lp, src, dst, l2f ? transport::topics::kClockRequest : transport::topics::kClockReply, link.qos));
    }
  }
}

// The relay thread: wake at the earliest scheduled release, or every 100 us to take in new
// arrivals (their receipt time was stamped by the listener, so polling adds no delay error
// beyond the wake-up latency). Returns when the duration is over or on SIGINT/SIGTERM.
void relay(const RelayOptions& o, std::vector<std::unique_ptr<ChannelBase>>& chans, std::int64_t t0) {
  constexpr std::int64_t kPollNs = 100'000;
  const std::int64_t spin_ns = static_cast<std::int64_t>(o.spin_us) * 1000;
  std::int64_t next_stats = t0 + static_cast<std::int64_t>(o.stats_interval_s * 1e9);
  while (!runtime::shutdown_requested()) {
    const std::int64_t now = runtime::monotonic_ns();
    if (o.duration_s > 0 && now - t0 >= static_cast<std::int64_t>(o.duration_s * 1e9)) break;
    for (auto& c : chans) c->pump(now);
    if (o.stats_interval_s > 0 && now >= next_stats && !o.quiet) {
      nlohmann::json a = nlohmann::json::array();
      for (auto& c : chans) a.push_back(c->stats());
      print_table(a);
      next_stats += static_cast<std::int64_t>(o.stats_interval_s * 1e9);
    }
    const std::int64_t poll = runtime::monotonic_ns() + kPollNs;
    std::int64_t release = INT64_MAX;
    for (auto& c : chans)
      if (auto r = c->next_release_ns()) release = std::min(release, *r);
    // A release due before the next poll: sleep to spin_ns ahead of it, then spin onto it.
    const bool spin = release <= poll && spin_ns > 0;
    const std::int64_t wake = spin ? release - spin_ns : std::min(poll, release);
    timespec ts{static_cast<time_t>(wake / 1'000'000'000), static_cast<long>(wake % 1'000'000'000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (spin)
      while (runtime::monotonic_ns() < release) {
      }
  }
}

// The final statistics: the table (unless --quiet), --json, and the one JSON line on stdout.
void report(const RelayOptions& o, const delay_emulator::EmulatorProfile& prof,
            const std::vector<std::unique_ptr<ChannelBase>>& chans, std::int64_t t0) {
  nlohmann::json j;
  j["profile"] = prof.name;
  j["profile_file"] = o.profile_file;
  j["seed"] = prof.seed;
  j["leader"] = {{"dds", o.leader_dds}, {"domain", o.leader_domain}};
  j["follower"] = {{"dds", o.follower_dds}, {"domain", o.follower_domain}};
  j["run_s"] = static_cast<double>(runtime::monotonic_ns() - t0) * 1e-9;
  j["channels"] = nlohmann::json::array();
  for (const auto& c : chans) j["channels"].push_back(c->stats());
  if (!o.quiet) print_table(j["channels"]);
  if (!o.json_file.empty()) std::ofstream(o.json_file) << j.dump(2) << "\n";
  std::printf("%s\n", j.dump().c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "teleop_delay: DDS relay between the leader's and the follower's domains that injects delay, "
      "jitter, loss, duplication and reordering from one profile file."};
  RelayOptions o;
  add_options(app, o);
  CLI11_PARSE(app, argc, argv);
  if (o.leader_domain == o.follower_domain) {
    std::cerr << "teleop_delay: --leader-domain and --follower-domain must differ (the relay would feed itself)\n";
    return kUsage;
  }
  runtime::install_shutdown_handlers();

  delay_emulator::EmulatorProfile prof;
  try {
    prof = delay_emulator::load_profile(o.profile_file, o.seed);
  } catch (const delay_emulator::ProfileError& e) {
    std::cerr << "teleop_delay: " << e.what() << "\n";
    return kUsage;
  }

  std::vector<std::unique_ptr<ChannelBase>> chans;
  std::optional<transport::Participant> pl, pf;
  runtime::set_inherited_priority_for_helper_threads(o.fifo);  // DDS threads: FIFO below the loop
  try {
    transport::ParticipantOptions ol, of;
    ol.vendor = *transport::parse_vendor(o.leader_dds);
    ol.domain_id = o.leader_domain;
    ol.name = "teleop_delay_leader_side";
    of.vendor = *transport::parse_vendor(o.follower_dds);
    of.domain_id = o.follower_domain;
    of.name = "teleop_delay_follower_side";
    pl.emplace(ol);
    pf.emplace(of);
    open_channels(prof, *pl, *pf, chans);
  } catch (const transport::TransportError& e) {
    std::cerr << "teleop_delay: transport: " << e.what() << "\n";
    return kTransport;
  }
  runtime::RealtimeOptions rto;
  rto.fifo_priority = o.fifo;
  const auto rtr = runtime::apply_realtime(rto);
  if (!rtr.problems.empty()) std::cerr << "teleop_delay: warning: " << rtr.problems << "\n";
  if (!o.quiet)
    std::printf(
        "teleop_delay: profile %s (%s), seed %llu, leader %s domain %d <-> follower %s domain %d, %zu channels\n",
        prof.name.c_str(), o.profile_file.c_str(), static_cast<unsigned long long>(prof.seed), o.leader_dds.c_str(),
        o.leader_domain, o.follower_dds.c_str(), o.follower_domain, chans.size());
  std::fflush(stdout);
  const std::int64_t t0 = runtime::monotonic_ns();
  relay(o, chans, t0);
  report(o, prof, chans, t0);
  chans.clear();  // endpoints before their participants
  return kOk;
}
