#include "replay.hpp"

#include "teleop/runtime/shutdown.hpp"
#include "teleop/transport/participant.hpp"
#include "teleop/transport/raw_capture.hpp"
#include "teleop/transport/topics.hpp"
#include "timeline.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <set>
#include <thread>

namespace teleop::replay {

namespace tp = teleop::transport;

namespace {

std::string meta(const record::Channel& c, const char* key) {
  const auto it = c.metadata.find(key);
  return it == c.metadata.end() ? std::string() : it->second;
}

std::optional<tp::WireType> wire_type_of(const std::string& name) {
  for (tp::WireType t : {tp::WireType::task_space_state, tp::WireType::session_announce, tp::WireType::monitor_report,
                         tp::WireType::clock_sync, tp::WireType::operator_command})
    if (name == tp::wire_type_name(t)) return t;
  return std::nullopt;
}

// A recording made before channels carried a qos_class: the class of the type.
const char* default_qos_class(tp::WireType t) {
  switch (t) {
    case tp::WireType::task_space_state:
      return tp::kQosState;
    case tp::WireType::session_announce:
      return tp::kQosAnnounce;
    case tp::WireType::monitor_report:
      return tp::kQosMonitor;
    case tp::WireType::clock_sync:
      return tp::kQosClockSync;
    case tp::WireType::operator_command:
      return tp::kQosCommand;
  }
  return tp::kQosState;
}

// What one side publishes: its state, announce and monitor, and its half of the clock exchange
// (the leader asks, the follower answers).
std::set<std::string> side_topics(const std::string& side) {
  namespace t = tp::topics;
  if (side == "leader") return {t::kLeaderState, t::kLeaderAnnounce, t::kLeaderMonitor, t::kClockRequest};
  return {t::kFollowerState, t::kFollowerAnnounce, t::kFollowerMonitor, t::kClockReply};
}

std::int64_t now_ns(clockid_t c) {
  timespec ts{};
  clock_gettime(c, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void sleep_until_mono(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = t_ns / 1'000'000'000;
  ts.tv_nsec = t_ns % 1'000'000'000;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (runtime::shutdown_requested()) return;
  }
}

// One DDS writer of the replay with what it counts.
struct Output {
  const PlannedChannel* plan{nullptr};
  std::optional<tp::Writer<tp::TaskSpaceState>> state;
  std::optional<tp::Writer<tp::SessionAnnounce>> announce;
  std::optional<tp::Writer<tp::MonitorReport>> monitor;
  std::optional<tp::Writer<tp::ClockSync>> clock;
  std::optional<tp::Writer<tp::OperatorCommand>> command;
  SeqContinuation seq;
  std::uint64_t published{0}, decode_failures{0}, write_failures{0};

  [[nodiscard]] std::int32_t matched() const {
    if (state) return state->matched();
    if (announce) return announce->matched();
    if (monitor) return monitor->matched();
    if (command) return command->matched();
    return clock ? clock->matched() : 0;
  }
};

void open_writer(tp::Participant& part, const tp::TopicQos& q, Output& out) {
  const std::string& topic = out.plan->dds_topic;
  switch (out.plan->type) {
    case tp::WireType::task_space_state:
      out.state.emplace(part.make_writer<tp::TaskSpaceState>(topic, q));
      break;
    case tp::WireType::session_announce:
      out.announce.emplace(part.make_writer<tp::SessionAnnounce>(topic, q));
      break;
    case tp::WireType::monitor_report:
      out.monitor.emplace(part.make_writer<tp::MonitorReport>(topic, q));
      break;
    case tp::WireType::clock_sync:
      out.clock.emplace(part.make_writer<tp::ClockSync>(topic, q));
      break;
    case tp::WireType::operator_command:
      out.command.emplace(part.make_writer<tp::OperatorCommand>(topic, q));
      break;
  }
}

// Decodes one recorded sample, moves its stamps and seq onto the replay's timeline, writes it.
void publish(Output& out, const record::MessageView& msg, const Timeline& tl, bool restamp) {
  const std::span<const std::uint8_t> cdr = msg.data;
  auto stamp = [&](std::int64_t& t) {
    if (restamp) t = tl.restamp(t, msg.log_time_ns);
  };
  bool decoded = false, written = false;
  switch (out.plan->type) {
    case tp::WireType::task_space_state: {
      tp::TaskSpaceState m;
      if ((decoded = tp::decode_cdr(cdr, m))) {
        stamp(m.stamp_ns);
        m.seq = out.seq.map(m.seq);
        written = out.state->write(m);
      }
      break;
    }
    case tp::WireType::session_announce: {
      tp::SessionAnnounce m;
      if ((decoded = tp::decode_cdr(cdr, m))) written = out.announce->write(m);
      break;
    }
    case tp::WireType::monitor_report: {
      tp::MonitorReport m;
      if ((decoded = tp::decode_cdr(cdr, m))) {
        stamp(m.stamp_ns);
        m.seq = out.seq.map(m.seq);
        written = out.monitor->write(m);
      }
      break;
    }
    case tp::WireType::clock_sync: {
      tp::ClockSync m;
      if ((decoded = tp::decode_cdr(cdr, m))) {
        stamp(m.t1_ns);
        stamp(m.t2_ns);
        stamp(m.t3_ns);
        m.id = out.seq.map(m.id);
        written = out.clock->write(m);
      }
      break;
    }
    case tp::WireType::operator_command: {  // a recorded browser session drives a live --input browser leader
      tp::OperatorCommand m;
      if ((decoded = tp::decode_cdr(cdr, m))) {
        stamp(m.stamp_ns);
        m.seq = out.seq.map(m.seq);
        written = out.command->write(m);
      }
      break;
    }
  }
  if (!decoded)
    ++out.decode_failures;
  else if (!written)
    ++out.write_failures;
  else
    ++out.published;
}

double percentile(std::vector<std::int64_t>& v, double p) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(
      std::min<double>(static_cast<double>(v.size() - 1), p * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return static_cast<double>(v[k]) * 1e-6;
}

}  // namespace

std::string make_plan(const record::McapReader& reader, const ReplayOptions& o, Plan& out) {
  out = Plan{};
  const std::set<std::string> wanted_side = o.side.empty() ? std::set<std::string>{} : side_topics(o.side);
  std::set<std::string> known;
  for (const auto& [id, c] : reader.channels()) {
    if (c.message_encoding != "cdr") continue;
    std::string type_name = meta(c, "dds_type");
    if (type_name.empty()) {
      const auto s = reader.schemas().find(c.schema_id);
      if (s != reader.schemas().end()) type_name = s->second.name;
    }
    const auto type = wire_type_of(type_name);
    if (!type) continue;  // not a teleop type: nothing here can publish it
    PlannedChannel p;
    p.channel_id = id;
    p.mcap_topic = c.topic;
    p.dds_topic = meta(c, "dds_topic").empty() ? c.topic : meta(c, "dds_topic");
    p.type = *type;
    p.qos_class = meta(c, "qos_class").empty() ? default_qos_class(*type) : meta(c, "qos_class");
    const std::string d = meta(c, "domain");
    p.source_domain = d.empty() ? -1 : std::atoi(d.c_str());
    known.insert(p.dds_topic);
    if (!o.topics.empty() && std::find(o.topics.begin(), o.topics.end(), p.dds_topic) == o.topics.end() &&
        std::find(o.topics.begin(), o.topics.end(), p.mcap_topic) == o.topics.end())
      continue;
    if (!wanted_side.empty() && !wanted_side.count(p.dds_topic)) continue;
    if (o.from_domain && p.source_domain != *o.from_domain) continue;
    bool counted = false;
    if (reader.statistics()) {
      const auto& counts = reader.statistics()->channel_message_counts;
      const auto it = counts.find(id);
      counted = true;
      p.recorded = it == counts.end() ? 0 : it->second;
    }
    // A channel the recorder opened but never received on (ping, clock) gets no writer unless asked for.
    if (counted && p.recorded == 0 && o.topics.empty()) continue;
    out.channels.push_back(std::move(p));
  }
  auto known_list = [&] {
    std::string s;
    for (const auto& k : known) s += " " + k;
    return s.empty() ? std::string(" (none)") : s;
  };
  for (const std::string& t : o.topics) {
    const bool found = std::any_of(out.channels.begin(), out.channels.end(),
                                   [&](const PlannedChannel& p) { return p.dds_topic == t || p.mcap_topic == t; });
    if (!found)
      return "--topic " + t + " is not in the selection from " + o.file + "; recorded teleop topics:" + known_list();
  }
  if (out.channels.empty())
    return "nothing to replay from " + o.file + " with these filters; recorded teleop topics:" + known_list();
  // One DDS topic from two sources (the two sides of a relay): which one to publish is the user's choice.
  std::map<std::string, std::set<int>> domains;
  for (const auto& p : out.channels) domains[p.dds_topic].insert(p.source_domain);
  for (const auto& [topic, ds] : domains) {
    if (ds.size() < 2) continue;
    std::string list;
    for (int d : ds) list += (list.empty() ? "" : " and ") + std::to_string(d);
    return topic + " was recorded from domains " + list + " (both sides of a relay): choose one with --from-domain";
  }
  if (!reader.statistics() || reader.statistics()->message_count == 0) return o.file + " holds no messages";
  const std::uint64_t first = reader.statistics()->message_start_time;
  const std::uint64_t last = reader.statistics()->message_end_time;
  out.window_start_ns = first + static_cast<std::uint64_t>(std::llround(o.start_s * 1e9));
  out.window_end_ns = o.end_s > 0 ? first + static_cast<std::uint64_t>(std::llround(o.end_s * 1e9)) : last + 1;
  if (out.window_start_ns >= out.window_end_ns || out.window_start_ns > last) {
    char b[160];
    std::snprintf(b, sizeof b, "the window --start %.3f --end %.3f s is empty (the recording spans %.3f s)", o.start_s,
                  o.end_s, static_cast<double>(last - first) * 1e-9);
    return b;
  }
  return "";
}

namespace {

// A live peer discards what it gets before its reader matched: wait for one per topic.
void wait_for_readers(const std::vector<Output>& outs, const ReplayOptions& o, const Controls& controls) {
  const auto wait_end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.wait_match_s);
  while (std::chrono::steady_clock::now() < wait_end && !runtime::shutdown_requested() && !controls.quit.load()) {
    if (std::all_of(outs.begin(), outs.end(), [](const Output& w) { return w.matched() > 0; })) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::string unmatched;
  for (const auto& w : outs)
    if (w.matched() == 0) unmatched += " " + w.plan->dds_topic;
  if (!o.quiet && !unmatched.empty())
    std::fprintf(stderr, "teleop_replay: no reader yet of%s (publishing anyway)\n", unmatched.c_str());
}

// The passes over the recording on one timeline: pacing, pause and step, loops.
class Player {
 public:
  Player(const record::McapReader& reader, const Plan& plan, const ReplayOptions& o, Controls& controls,
         std::vector<Output>& outs)
      : reader_(reader),
        plan_(plan),
        o_(o),
        controls_(controls),
        outs_(outs),
        tl_(plan.window_start_ns, o.rate, now_ns(CLOCK_MONOTONIC), now_ns(CLOCK_REALTIME)),
        window_s_(static_cast<double>(plan.window_end_ns - plan.window_start_ns) * 1e-9) {
    for (std::size_t i = 0; i < plan.channels.size(); ++i) by_channel_[plan.channels[i].channel_id] = i;
    std::vector<std::string> topics;
    for (const auto& p : plan.channels) topics.push_back(p.mcap_topic);
    filter_ = record::MessageFilter{topics, plan.window_start_ns, plan.window_end_ns};
    if (o.paused) controls.paused.store(true);
  }

  // Every pass until the end (--loop), a signal, quit or a read error (exit_code 1).
  void run(int& exit_code) {
    for (;;) {
      std::uint64_t last_log = plan_.window_start_ns;
      const bool any = pass(last_log, exit_code);
      ++passes_;
      if (stopped_ != "end" || !any) break;
      if (o_.loops != 0 && passes_ >= o_.loops) break;
      // The next pass starts one millisecond (recorded) after this one's last message.
      tl_.shift(tl_.deadline(last_log) - tl_.deadline(plan_.window_start_ns) +
                static_cast<std::int64_t>(std::llround(1e6 / o_.rate)));
    }
  }

  [[nodiscard]] nlohmann::json summary() {
    nlohmann::json chans = nlohmann::json::array();
    std::uint64_t published = 0;
    for (const auto& w : outs_) {
      published += w.published;
      chans.push_back({{"topic", w.plan->dds_topic},
                       {"recorded_as", w.plan->mcap_topic},
                       {"source_domain", w.plan->source_domain},
                       {"recorded", w.plan->recorded},
                       {"published", w.published},
                       {"decode_failures", w.decode_failures},
                       {"write_failures", w.write_failures},
                       {"seq_rebased", w.seq.rebased()},
                       {"matched", w.matched()}});
    }
    nlohmann::json j = {{"file", o_.file},
                        {"dds", tp::to_string(o_.vendor)},
                        {"domain", o_.domain},
                        {"rate", o_.rate},
                        {"restamp", o_.restamp},
                        {"window_s", window_s_},
                        {"passes", passes_},
                        {"messages", handled_},
                        {"published", published},
                        {"stopped", stopped_},
                        {"lateness_ms",
                         {{"p50", percentile(lateness_, 0.5)},
                          {"p99", percentile(lateness_, 0.99)},
                          {"max", percentile(lateness_, 1.0)}}},
                        {"channels", chans}};
    if (!error_.empty()) j["error"] = error_;
    return j;
  }

 private:
  // One pass over the window; false when it held no message at all.
  bool pass(std::uint64_t& last_log, int& exit_code) {
    record::MessageCursor cursor = reader_.messages(filter_);
    record::MessageView m;
    bool any = false;
    while (stopped_ == "end") {
      if (!cursor.next(m)) break;
      any = true;
      last_log = m.log_time_ns;
      const auto it = by_channel_.find(m.channel->id);
      if (it == by_channel_.end()) continue;
      if (!wait_due(m.log_time_ns)) break;
      publish(outs_[it->second], m, tl_, o_.restamp);
      lateness_.push_back(now_ns(CLOCK_MONOTONIC) - tl_.deadline(m.log_time_ns));
      ++handled_;
      if (!o_.quiet && std::chrono::steady_clock::now() >= progress_at_) {
        progress_at_ += std::chrono::seconds(5);
        std::fprintf(stderr, "teleop_replay: pass %d, %.1f s of %.1f s, %llu messages\n", passes_ + 1,
                     static_cast<double>(m.log_time_ns - plan_.window_start_ns) * 1e-9, window_s_,
                     static_cast<unsigned long long>(handled_));
      }
    }
    if (!cursor.status().ok) {
      error_ = cursor.status().error;
      stopped_ = "error";
      exit_code = 1;
    }
    return any;
  }

  // Waits for the instant of a message logged at log_ns; a pause freezes the timeline where it
  // is, a step makes the message due at once. False: stop (a signal or quit).
  bool wait_due(std::uint64_t log_ns) {
    for (;;) {
      if (runtime::shutdown_requested()) stopped_ = "signal";
      if (controls_.quit.load()) stopped_ = "quit";
      if (stopped_ != "end") return false;
      const std::int64_t now = now_ns(CLOCK_MONOTONIC);
      if (controls_.paused.load()) {
        if (!frozen_) {
          frozen_ = true;
          frozen_at_ = now;
        }
        tl_.shift(now - frozen_at_);
        frozen_at_ = now;
        if (controls_.steps.load() > 0) {
          controls_.steps.fetch_sub(1);
          tl_.shift(now - tl_.deadline(log_ns));  // the stepped message is due now
          return true;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        continue;
      }
      frozen_ = false;
      const std::int64_t due = tl_.deadline(log_ns);
      if (now >= due) return true;
      sleep_until_mono(std::min(due, now + 50'000'000));  // wake at least every 50 ms for commands
    }
  }

  const record::McapReader& reader_;
  const Plan& plan_;
  const ReplayOptions& o_;
  Controls& controls_;
  std::vector<Output>& outs_;
  std::map<std::uint16_t, std::size_t> by_channel_;
  record::MessageFilter filter_;
  Timeline tl_;
  double window_s_;
  std::vector<std::int64_t> lateness_;
  std::string stopped_ = "end", error_;
  int passes_ = 0;
  std::uint64_t handled_ = 0;
  bool frozen_ = false;
  std::int64_t frozen_at_ = 0;
  std::chrono::steady_clock::time_point progress_at_ = std::chrono::steady_clock::now() + std::chrono::seconds(5);
};

}  // namespace

std::string run_replay(const record::McapReader& reader, const Plan& plan, const ReplayOptions& o, Controls& controls,
                       int& exit_code) {
  exit_code = 0;
  tp::ParticipantOptions po;
  po.vendor = o.vendor;
  po.domain_id = o.domain;
  po.name = "teleop_replay";
  tp::Participant part(po);
  std::vector<Output> outs(plan.channels.size());
  for (std::size_t i = 0; i < plan.channels.size(); ++i) {
    outs[i].plan = &plan.channels[i];
    open_writer(part, o.qos.at(plan.channels[i].qos_class), outs[i]);
  }
  wait_for_readers(outs, o, controls);
  Player player(reader, plan, o, controls, outs);
  player.run(exit_code);
  // Reliable samples still in flight are delivered before the writers go away.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  return player.summary().dump();
}

}  // namespace teleop::replay
