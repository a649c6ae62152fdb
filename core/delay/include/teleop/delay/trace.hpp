// Trace replay input: a text file of per-sample delays, read once at start-up.
// One entry per line: a number with an optional unit (ms by default; "us", "ms", "s"),
// or "lost" / "-" for a sample that never arrives. '#' starts a comment; blank lines
// are skipped. Errors name the file and the line.
#pragma once

#include <istream>
#include <string>
#include <vector>

namespace teleop::delay {

// Delays in seconds, lost samples as -1. Throws std::runtime_error("<file>:<line>: <reason>").
[[nodiscard]] std::vector<double> load_trace(const std::string& path);
// Same, from a stream; `name` is used in the messages.
[[nodiscard]] std::vector<double> parse_trace(std::istream& in, const std::string& name);

}  // namespace teleop::delay
