// --input browser: the dashboard's page as a pointing device. Its "thread" is the DDS listener
// of rt/teleop/operator/command: each command that passes the checks (finite, dimension,
// range, increasing seq per writer, not stale) is published into the same lock-free slot as
// the other devices, as a target position with the dead-man in button bit 0. Rejects are
// counted by reason; silence is the shaper's timeout (the page sends 20..50 Hz while it has control).
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>

#include "teleop/input/device_reader.hpp"
#include "teleop/transport/participant.hpp"

namespace teleop::input {

class BrowserReader final : public DeviceReader {
 public:
  // Joins the link's domain with its own participant. Throws std::runtime_error when DDS refuses.
  BrowserReader(ReaderOptions o, BrowserLink browser, int task_dim);
  ~BrowserReader() override;  // prints the accepted and rejected counts on stderr
  [[nodiscard]] const char* kind() const noexcept override { return "browser"; }

  [[nodiscard]] std::uint64_t accepted() const noexcept { return accepted_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t stale() const noexcept { return stale_.load(std::memory_order_relaxed); }
  // Rejected by the transport's checks (non_finite, bad_dimension, out_of_range, old_seq, ...).
  [[nodiscard]] std::uint64_t rejected(transport::RejectReason r) const noexcept { return reader_->rejects().count(r); }
  [[nodiscard]] std::int32_t matched() const noexcept { return reader_->matched(); }

 private:
  void run() override {}  // never started: the DDS listener publishes
  void on_command(const transport::OperatorCommand& c) noexcept;

  BrowserLink link_;
  std::optional<transport::Participant> participant_;
  std::optional<transport::Reader<transport::OperatorCommand>> reader_;
  std::atomic<std::uint64_t> accepted_{0}, stale_{0};
  std::uint32_t source_id_ = 0;  // DDS thread only (the reader serialises its callbacks)
  bool have_source_ = false;
};

}  // namespace teleop::input
