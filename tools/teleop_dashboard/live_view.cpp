// The page's decimated frames (see live_view.hpp).
#include "live_view.hpp"

#include "teleop/transport/topics.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace teleop::dashboard {

namespace tp = transport;
using nlohmann::json;

namespace {

int find_channel(const LiveCapture& c, std::size_t source, const char* topic) {
  const auto& chans = c.channels();
  for (std::size_t i = 0; i < chans.size(); ++i)
    if (chans[i]->source == source && chans[i]->spec.dds_topic == topic) return static_cast<int>(i);
  return -1;
}

json position(const StateStream* s) {
  if (s == nullptr || !s->have) return nullptr;
  json a = json::array();
  for (std::size_t k = 0; k < std::min<std::size_t>(s->last.dim, tp::kTaskDimMax); ++k) a.push_back(s->last.x[k]);
  return a;
}

json distance(const StateStream* a, const StateStream* b) {
  if (a == nullptr || b == nullptr || !a->have || !b->have) return nullptr;
  double d2 = 0;
  for (std::size_t k = 0; k < std::min<std::size_t>(a->last.dim, tp::kTaskDimMax); ++k)
    d2 += (a->last.x[k] - b->last.x[k]) * (a->last.x[k] - b->last.x[k]);
  return std::sqrt(d2);
}

json mean_delay_ms(const StateStream& s) {
  return s.window.count > 0 ? json(1e3 * s.window.delay_sum_s / static_cast<double>(s.window.count)) : json(nullptr);
}

// Ticks the sender did not publish: its seq is its tick on the deadline grid, so a gap on its own
// domain is a missed deadline (the loop caught up), not a loss.
std::uint64_t missed_ticks(const StateStream& s) { return s.last.seq - s.first_seq + 1 - s.total; }

// The sender's loop as its own domain sees it: lateness = receive time - nominal tick time (the
// stamp sits on the grid), so its spread within a frame is the loop's jitter plus DDS latency.
json loop(StateStream* s) {
  if (s == nullptr || !s->have) return nullptr;
  const std::uint64_t missed = missed_ticks(*s);
  json j = {{"missed_ticks", missed - s->missed_at_frame}, {"missed_total", missed}, {"period_ns", s->last.period_ns}};
  s->missed_at_frame = missed;
  if (s->window.count > 0) {
    j["lateness_us_mean"] = 1e6 * s->window.delay_sum_s / static_cast<double>(s->window.count);
    j["lateness_us_max"] = 1e6 * s->window.delay_max_s;
    j["jitter_us"] = 1e6 * (s->window.delay_max_s - s->window.delay_min_s);
  } else {
    j["lateness_us_mean"] = j["lateness_us_max"] = j["jitter_us"] = nullptr;
  }
  return j;
}

// One direction: the one-way delay of the relayed stream (receive time - the sender's stamp, both
// wall clocks) and the samples the sender published (seen on its own domain) that never reached
// the receiver's domain. Without a relayed stream (one source): the delay of the direct one, no loss.
json link(StateStream* direct, StateStream* relayed, LinkTally& t) {
  if (relayed == nullptr) {
    if (direct == nullptr || !direct->have) return nullptr;
    return {{"delay_ms", mean_delay_ms(*direct)},
            {"loss", nullptr},
            {"lost_total", nullptr},
            {"sent_total", nullptr},
            {"seq", direct->last.seq}};
  }
  if (!relayed->have || direct == nullptr || !direct->have) return nullptr;
  const std::uint64_t last = relayed->last.seq;
  if (!t.started) {
    t.started = true;
    t.settled = std::max<std::uint64_t>({direct->first_seq, relayed->first_seq, 1}) - 1;
  }
  const std::uint64_t keep = SeqRing::kSize / 2;
  while (last > keep && t.settled < last - keep) {
    ++t.settled;
    t.sent += direct->seen.has(t.settled);
    t.got += relayed->seen.has(t.settled);
  }
  std::int64_t sent = t.sent, got = t.got;
  for (std::uint64_t q = t.settled + 1; q <= last; ++q) {
    sent += direct->seen.has(q);
    got += relayed->seen.has(q);
  }
  const std::int64_t lost = sent - got;  // < 0 only while the direct copy is still on its way
  json j = {{"delay_ms", mean_delay_ms(*relayed)},
            {"lost_total", std::max<std::int64_t>(0, lost)},
            {"sent_total", sent},
            {"seq", last}};
  const std::int64_t dsent = sent - t.sent_at_frame;
  j["loss"] = dsent > 0
                  ? json(std::clamp(static_cast<double>(lost - t.lost_at_frame) / static_cast<double>(dsent), 0.0, 1.0))
                  : json(nullptr);
  t.sent_at_frame = sent;
  t.lost_at_frame = lost;
  return j;
}

// MonitorReport.storage = {V_1, V_2, z^T Q z, ||z||, bound radius, late rate, lambda, dissipation ratio}.
json monitor(const MonitorStream* m) {
  if (m == nullptr || !m->have) return nullptr;
  const auto& r = m->last;
  return {{"mode", r.mode},
          {"v1", r.storage[0]},
          {"v2", r.storage[1]},
          {"z", r.storage[3]},
          {"radius", r.storage[4]},
          {"late_rate", r.storage[5]},
          {"lambda", r.storage[6]},
          {"dissipation", r.storage[7]},
          {"flags", r.violation_flags},
          {"violations", r.violation_count},
          {"transitions", r.transition_count},
          {"cause", r.last_transition_cause}};
}

}  // namespace

LiveView::LiveView(const LiveCapture& capture, std::size_t history_frames)
    : capture_(capture),
      history_(std::max<std::size_t>(1, history_frames)),
      states_(capture.channels().size()),
      monitors_(capture.channels().size()),
      start_ns_(realtime_ns()) {
  namespace t = tp::topics;
  const std::size_t leader_src = 0;
  const std::size_t follower_src = capture.sources().size() > 1 ? 1 : 0;
  roles_.leader_state = find_channel(capture, leader_src, t::kLeaderState);
  roles_.follower_state = find_channel(capture, follower_src, t::kFollowerState);
  roles_.leader_monitor = find_channel(capture, leader_src, t::kLeaderMonitor);
  roles_.follower_monitor = find_channel(capture, follower_src, t::kFollowerMonitor);
  if (follower_src != leader_src) {
    roles_.leader_ref = find_channel(capture, leader_src, t::kFollowerState);    // the follower as the leader gets it
    roles_.follower_ref = find_channel(capture, follower_src, t::kLeaderState);  // the leader as the follower gets it
  }
}

void LiveView::on_sample(const Sample& s) {
  const Channel& ch = *capture_.channels()[s.channel];
  if (ch.spec.type == tp::WireType::task_space_state) {
    tp::TaskSpaceState m;
    if (!tp::decode_cdr(s.cdr(), m)) return;
    StateStream& st = states_[s.channel];
    if (st.have && m.seq <= st.last.seq) return;  // a restarted writer or a duplicate: not counted twice
    if (!st.have) st.first_seq = m.seq;
    const double delay_s = static_cast<double>(s.log_ns - m.stamp_ns) * 1e-9;
    StreamWindow& w = st.window;
    w.delay_min_s = w.count == 0 ? delay_s : std::min(w.delay_min_s, delay_s);
    w.delay_max_s = w.count == 0 ? delay_s : std::max(w.delay_max_s, delay_s);
    w.delay_sum_s += delay_s;
    ++w.count;
    st.have = true;
    st.last = m;
    st.seen.mark(m.seq);
    ++st.total;
  } else if (ch.spec.type == tp::WireType::monitor_report) {
    tp::MonitorReport m;
    if (!tp::decode_cdr(s.cdr(), m)) return;
    monitors_[s.channel].have = true;
    monitors_[s.channel].last = m;
  }
}

void LiveView::make_frame(std::int64_t now_ns) {
  auto state = [&](int i) -> StateStream* { return i < 0 ? nullptr : &states_[static_cast<std::size_t>(i)]; };
  auto mon = [&](int i) -> const MonitorStream* { return i < 0 ? nullptr : &monitors_[static_cast<std::size_t>(i)]; };
  StateStream* xl = state(roles_.leader_state);
  StateStream* xf = state(roles_.follower_state);
  StateStream* rl = state(roles_.leader_ref);
  StateStream* rf = state(roles_.follower_ref);
  json f;
  f["i"] = next_index_;
  f["t"] = static_cast<double>(now_ns - start_ns_) * 1e-9;
  f["xl"] = position(xl);
  f["xf"] = position(xf);
  f["rl"] = position(rl);
  f["rf"] = position(rf);
  f["seq_l"] = xl != nullptr && xl->have ? json(xl->last.seq) : json(nullptr);
  f["seq_f"] = xf != nullptr && xf->have ? json(xf->last.seq) : json(nullptr);
  f["sync_error"] = distance(xl, xf);
  f["tracking_error_f"] = distance(rf, xf);  // the follower against the reference it received
  f["tracking_error_l"] = distance(rl, xl);
  f["monitor_l"] = monitor(mon(roles_.leader_monitor));
  f["monitor_f"] = monitor(mon(roles_.follower_monitor));
  // Leader -> follower is the leader's state as it reached the follower's domain against the
  // leader's own; follower -> leader the mirror image.
  f["link_lf"] = link(xl, rf, tally_lf_);
  f["link_fl"] = link(xf, rl, tally_fl_);
  f["loop_l"] = loop(xl);
  f["loop_f"] = loop(xf);
  for (auto& st : states_) st.window = StreamWindow{};
  frames_.emplace_back(next_index_++, f.dump());
  while (frames_.size() > history_) frames_.pop_front();
}

std::string LiveView::json_since(std::int64_t since) const {
  // Frames are pre-serialized: a page at 20 Hz costs a string join, not a re-encode.
  std::string out = "{\"op\":\"frames\",\"last\":" + std::to_string(last_index()) + ",\"sources\":[";
  for (std::size_t i = 0; i < capture_.sources().size(); ++i) {
    const Source& s = capture_.sources()[i];
    out += (i ? ",\"" : "\"") + std::string(tp::to_string(s.vendor)) + "/d" + std::to_string(s.domain) + "\"";
  }
  out += "],\"received\":{";
  bool first = true;
  for (const auto& ch : capture_.channels()) {
    const std::uint64_t r = ch->received.load(std::memory_order_relaxed);
    if (r == 0) continue;
    out += (first ? "\"" : ",\"") + ch->topic + "\":" + std::to_string(r);
    first = false;
  }
  std::uint64_t dropped = 0;
  for (const auto& ch : capture_.channels()) dropped += ch->dropped.load(std::memory_order_relaxed);
  out += "},\"dropped\":" + std::to_string(dropped) + ",\"frames\":[";
  first = true;
  for (const auto& [index, text] : frames_) {
    if (index <= since) continue;
    if (!first) out += ",";
    out += text;
    first = false;
  }
  out += "]}";
  return out;
}

}  // namespace teleop::dashboard
