// Trace parser (start-up only: exceptions and allocation allowed).
#include "teleop/delay/trace.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>

namespace teleop::delay {

namespace {
std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}
}  // namespace

std::vector<double> parse_trace(std::istream& in, const std::string& name) {
  std::vector<double> out;
  std::string line;
  int lineno = 0;
  auto fail = [&](const std::string& why) {
    throw std::runtime_error(name + ":" + std::to_string(lineno) + ": " + why);
  };
  while (std::getline(in, line)) {
    ++lineno;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    const std::string t = trim(line);
    if (t.empty()) continue;
    if (t == "lost" || t == "-") {
      out.push_back(-1.0);
      continue;
    }
    double v = 0.0;
    const char* first = t.data();
    const char* last = t.data() + t.size();
    const auto [ptr, ec] = std::from_chars(first, last, v);
    if (ec != std::errc() || ptr == first)
      fail("expected a delay (e.g. 12.5, 12.5ms, 800us, 0.3s) or 'lost', got '" + t + "'");
    const std::string unit = trim(std::string(ptr, last));
    double scale = 1e-3;
    if (unit.empty() || unit == "ms")
      scale = 1e-3;
    else if (unit == "us")
      scale = 1e-6;
    else if (unit == "s")
      scale = 1.0;
    else
      fail("unknown unit '" + unit + "' (use us, ms or s)");
    if (!std::isfinite(v) || v < 0.0) fail("delay must be finite and >= 0, got '" + t + "'");
    if (v * scale > 1e6) fail("delay must be at most 1e6 s, got '" + t + "'");  // as link profile times
    out.push_back(v * scale);
  }
  if (out.empty()) throw std::runtime_error(name + ": trace has no entries");
  return out;
}

std::vector<double> load_trace(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open trace file");
  return parse_trace(f, path);
}

}  // namespace teleop::delay
