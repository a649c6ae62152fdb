// Helpers shared by the transport integration tests: per-process topic names (ctest runs each
// test in its own process, possibly in parallel), vendor pairings, polling with a timeout.
#pragma once

#include "teleop/transport/participant.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

namespace teleop::transport::testing {

using namespace std::chrono_literals;

inline constexpr int kTestDomain = 42;

inline std::string unique_topic(const std::string& base) {
  return "rt/test/transport/" + base + "/" + std::to_string(::getpid());
}

inline ParticipantOptions options(Vendor v, int domain = kTestDomain) {
  ParticipantOptions o;
  o.vendor = v;
  o.domain_id = domain;
  o.name = std::string("test_") + to_string(v);
  return o;
}

// Reliable, transient-local, deep history: the late side of an asymmetric match still gets it all.
inline TopicQos reliable_qos(std::int32_t depth = 64) {
  TopicQos q;
  q.reliability = Reliability::reliable;
  q.durability = Durability::transient_local;
  q.history = HistoryKind::keep_last;
  q.depth = depth;
  q.deadline_ns = kInfinite;
  q.liveliness = LivelinessKind::automatic;
  q.lease_ns = kInfinite;
  return q;
}

struct Pairing {
  Vendor writer;
  Vendor reader;
};
inline std::vector<Pairing> all_pairings() {
  return {{Vendor::fastdds, Vendor::fastdds},
          {Vendor::cyclonedds, Vendor::cyclonedds},
          {Vendor::fastdds, Vendor::cyclonedds},
          {Vendor::cyclonedds, Vendor::fastdds}};
}
inline std::string pairing_name(const ::testing::TestParamInfo<Pairing>& p) {
  return std::string(to_string(p.param.writer)) + "_to_" + to_string(p.param.reader);
}

template <class T>
[[nodiscard]] bool take_within(Reader<T>& r, T& out, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (r.try_take(out)) return true;
    std::this_thread::sleep_for(1ms);
  }
  return false;
}

template <class Pred>
[[nodiscard]] bool eventually(Pred pred, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(2ms);
  }
  return pred();
}

// Keeps every event a participant queued, so a test can look for one among others.
class EventLog {
 public:
  explicit EventLog(Participant& p) : p_(p) {}
  [[nodiscard]] bool wait_for(EventKind kind, const std::string& topic, std::chrono::milliseconds timeout,
                              Event* found = nullptr) {
    return wait_for_if([&](const Event& e) { return e.kind == kind && topic == e.topic.data(); }, timeout, found);
  }
  template <class Pred>
  [[nodiscard]] bool wait_for_if(Pred pred, std::chrono::milliseconds timeout, Event* found = nullptr) {
    return eventually(
        [&] {
          Event e;
          while (p_.poll_event(e)) seen_.push_back(e);
          for (const Event& s : seen_) {
            if (pred(s)) {
              if (found) *found = s;
              return true;
            }
          }
          return false;
        },
        timeout);
  }

 private:
  Participant& p_;
  std::vector<Event> seen_;
};

}  // namespace teleop::transport::testing
