// Start-up helpers for typed YAML parsing with "<file>: <field>: <reason>" errors,
// shared by the link-profile and monitor/supervisor loaders. Throw std::runtime_error.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <ios>
#include <optional>
#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>

namespace teleop::delay::yaml {

// Where we are: file name and dotted field path, for error messages.
struct Ctx {
  const std::string& file;
  std::string field;
  [[nodiscard]] Ctx sub(const std::string& key) const { return Ctx{file, field.empty() ? key : field + "." + key}; }
  [[noreturn]] void error(const std::string& why) const { throw std::runtime_error(file + ": " + field + ": " + why); }
};

inline void check_keys(const YAML::Node& n, const Ctx& c, std::initializer_list<const char*> allowed) {
  if (!n.IsMap()) c.error("expected a map");
  for (const auto& kv : n) {
    if (!kv.first.IsScalar()) c.error("expected a map with plain keys (a key is a list or a map)");
    const auto key = kv.first.as<std::string>();
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      c.sub(key).error("unknown field (allowed: " + list + ")");
    }
  }
}

inline double as_double(const YAML::Node& n, const Ctx& c) {
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) c.error("must be finite");
    return v;
  } catch (const YAML::Exception&) {
    c.error("expected a number");
  }
}

inline std::optional<double> opt_double(const YAML::Node& m, const Ctx& c, const char* key) {
  if (const auto n = m[key]) return as_double(n, c.sub(key));
  return std::nullopt;
}

// Bound on any time these loaders read (11.6 days): the consumers turn times into int64 ns and
// add them to clock stamps (~1.8e18 ns), which must not overflow.
inline constexpr double kMaxTimeS = 1e6;

// A time given as `<key>_s` or `<key>_ms`; returns seconds.
inline std::optional<double> opt_time(const YAML::Node& m, const Ctx& c, const std::string& key) {
  const auto ns = m[key + "_s"];
  const auto nms = m[key + "_ms"];
  if (ns && nms) c.sub(key + "_s").error("give either " + key + "_s or " + key + "_ms, not both");
  const bool in_s = static_cast<bool>(ns);
  if (!ns && !nms) return std::nullopt;
  const Ctx cf = c.sub(key + (in_s ? "_s" : "_ms"));
  const double s = in_s ? as_double(ns, cf) : as_double(nms, cf) * 1e-3;
  if (std::abs(s) > kMaxTimeS) cf.error("must be within +-1e6 s");
  return s;
}

inline double nonneg(double v, const Ctx& c) {
  if (v < 0.0) c.error("must be >= 0");
  return v;
}

inline double positive(double v, const Ctx& c) {
  if (!(v > 0.0)) c.error("must be > 0");
  return v;
}

inline double prob(const YAML::Node& m, const Ctx& c, const char* key, double def) {
  const auto v = opt_double(m, c, key);
  if (!v) return def;
  if (*v < 0.0 || *v > 1.0) c.sub(key).error("probability must be in [0, 1]");
  return *v;
}

inline bool as_bool(const YAML::Node& n, const Ctx& c) {
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    c.error("expected true or false");
  }
}

inline std::optional<bool> opt_bool(const YAML::Node& m, const Ctx& c, const char* key) {
  if (const auto n = m[key]) return as_bool(n, c.sub(key));
  return std::nullopt;
}

inline std::string as_string(const YAML::Node& n, const Ctx& c) {
  if (!n.IsScalar()) c.error("expected a string");
  return n.as<std::string>();
}

inline std::uint64_t as_count(const YAML::Node& n, const Ctx& c) {
  try {
    return n.as<std::uint64_t>();
  } catch (const YAML::Exception&) {
    c.error("expected a non-negative integer");
  }
}

// A directory is refused before yaml-cpp opens it: reading one makes libstdc++ throw
// ios_base::failure from inside yaml-cpp's stream constructor, which names no file and leaks the
// stream's buffer (LeakSanitizer, the fuzz campaign's rig target).
inline void refuse_directory(const std::string& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw std::runtime_error(file + ": is a directory, not a file");
}

// Loads a file (every YAML loader of the project reads its file here): "<file>: cannot open
// file", "<file>: line N: <msg>" for a parse error, "<file>: cannot read: ..." for a read error
// below the parser, "<file>: is a directory, not a file".
inline YAML::Node load_file(const std::string& file) {
  refuse_directory(file);
  try {
    return YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(file + ": cannot open file");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  } catch (const std::ios_base::failure& e) {
    throw std::runtime_error(file + ": cannot read: " + e.what());
  }
}

// The node at a dotted path (e.g. "scenario.link"); error if absent.
inline YAML::Node at_path(const YAML::Node& root, const std::string& file, const std::string& path) {
  YAML::Node n = root;
  std::size_t start = 0;
  while (!path.empty()) {
    const auto dot = path.find('.', start);
    const auto key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    const YAML::Node& cn = n;
    if (!cn.IsMap() || !cn[key]) throw std::runtime_error(file + ": " + path + ": section not found");
    n.reset(cn[key]);  // reset: operator= would overwrite the parent node's content
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return n;
}

}  // namespace teleop::delay::yaml
