// Result values for the MCAP writer and reader: every call that can fail returns one,
// so nothing throws out of the recording path (a full disk must not take a node down).
#pragma once

#include <string>
#include <utility>

namespace teleop::record {

struct [[nodiscard]] Status {
  bool ok = true;
  std::string error;  // for reader errors it starts with "byte <offset>: "

  static Status success() { return {}; }
  static Status failure(std::string message) { return {false, std::move(message)}; }
  explicit operator bool() const { return ok; }
};

// A value or the reason there is none (C++20 has no std::expected).
template <class T>
struct [[nodiscard]] Result {
  T value{};
  Status status;

  explicit operator bool() const { return status.ok; }
};

}  // namespace teleop::record
