// The scenario loaders' YAML reader (private to sim/): a mapping with its dotted path that
// remembers which keys were read, so finish() rejects the rest by name, and every error reads
// "<file>: <dotted.key>: <why>" (ScenarioError).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "teleop/sim/scenario.hpp"

namespace teleop::sim::detail {

// A YAML mapping with its dotted path; remembers which keys were read so finish() can
// reject the rest by name.
class Reader {
 public:
  Reader(YAML::Node n, std::string path, const std::string& file)
      : n_(std::move(n)), path_(std::move(path)), file_(file) {
    if (!n_.IsMap()) fail("", "expected a mapping");
  }

  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw ScenarioError(file_ + ": " + join(key) + ": " + why);
  }
  std::string join(const std::string& key) const {
    if (key.empty()) return path_.empty() ? "<root>" : path_;
    return path_.empty() ? key : path_ + "." + key;
  }

  bool has(const std::string& key) {
    used_.insert(key);
    return static_cast<bool>(n_[key]);
  }

  template <class T>
  T as(const YAML::Node& node, const std::string& key, const char* what) const {
    T v;
    try {
      v = node.as<T>();
    } catch (const YAML::Exception&) {
      fail(key, std::string("expected ") + what);
    }
    // yaml-cpp reads .nan and .inf as numbers; no scenario field means either (a limit that is
    // off is left out), and a NaN would pass every range check below (it compares false).
    if constexpr (std::is_same_v<T, double>) {
      if (!std::isfinite(v)) fail(key, std::string("expected ") + what + ", got a non-finite value");
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      for (std::size_t i = 0; i < v.size(); ++i)
        if (!std::isfinite(v[i])) fail(key, "entry " + std::to_string(i) + " is not a finite number");
    }
    return v;
  }

  double num(const std::string& key, double def) { return has(key) ? as<double>(n_[key], key, "a number") : def; }
  double num(const std::string& key) {
    if (!has(key)) fail(key, "required key missing");
    return as<double>(n_[key], key, "a number");
  }
  int integer(const std::string& key, int def) { return has(key) ? as<int>(n_[key], key, "an integer") : def; }
  bool boolean(const std::string& key, bool def) { return has(key) ? as<bool>(n_[key], key, "true or false") : def; }
  std::string str(const std::string& key, const std::string& def) {
    return has(key) ? as<std::string>(n_[key], key, "a string") : def;
  }
  std::string str(const std::string& key) {
    if (!has(key)) fail(key, "required key missing");
    return as<std::string>(n_[key], key, "a string");
  }
  std::vector<std::string> strings(const std::string& key) {
    if (!has(key)) return {};
    return as<std::vector<std::string>>(n_[key], key, "a list of strings");
  }
  std::vector<double> list(const std::string& key) {
    if (!has(key)) return {};
    if (!n_[key].IsSequence()) fail(key, "expected a list of numbers");
    return as<std::vector<double>>(n_[key], key, "a list of numbers");
  }
  // A number (applied to every entry) or a list of exactly n numbers.
  std::vector<double> scalar_or_list(const std::string& key, int n) {
    if (!has(key)) fail(key, "required key missing");
    const YAML::Node v = n_[key];
    if (v.IsScalar()) return std::vector<double>(static_cast<std::size_t>(n), as<double>(v, key, "a number or a list"));
    auto l = as<std::vector<double>>(v, key, "a number or a list of numbers");
    if (static_cast<int>(l.size()) != n)
      fail(key, "expected " + std::to_string(n) + " entries, got " + std::to_string(l.size()));
    return l;
  }
  Reader sub(const std::string& key) {
    if (!has(key)) fail(key, "required section missing");
    if (!n_[key].IsMap()) fail(key, "expected a mapping");
    return Reader(n_[key], join(key), file_);
  }
  std::optional<Reader> opt_sub(const std::string& key) {
    if (!has(key) || n_[key].IsNull()) return std::nullopt;
    return sub(key);
  }
  std::vector<YAML::Node> seq(const std::string& key) {
    if (!has(key)) return {};
    if (!n_[key].IsSequence()) fail(key, "expected a list");
    std::vector<YAML::Node> out;
    for (const auto& e : n_[key]) out.push_back(e);
    return out;
  }
  Reader item(const YAML::Node& node, const std::string& key, std::size_t i) const {
    if (!node.IsMap()) fail(key + "." + std::to_string(i), "expected a mapping");
    return Reader(node, join(key) + "." + std::to_string(i), file_);
  }
  const std::string& file() const { return file_; }
  // An open mapping of name -> number (the consumer checks the names).
  std::map<std::string, double> num_map(const std::string& key) {
    std::map<std::string, double> out;
    if (!has(key) || n_[key].IsNull()) return out;
    if (!n_[key].IsMap()) fail(key, "expected a mapping of name: number");
    for (const auto& kv : n_[key]) {
      if (!kv.first.IsScalar()) fail(key, "expected plain names as keys");
      const auto k = kv.first.as<std::string>();
      out[k] = as<double>(kv.second, key + "." + k, "a number");
    }
    return out;
  }

  void finish() const {
    for (const auto& kv : n_) {
      if (!kv.first.IsScalar()) fail("", "expected plain names as keys (a key is a list or a map)");
      const auto k = kv.first.as<std::string>();
      if (!used_.count(k)) fail(k, "unknown key");
    }
  }

 private:
  YAML::Node n_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> used_;
};

// A YAML document whose root must be a mapping; errors name the file (ScenarioError).
inline YAML::Node load_root_mapping(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(file + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw ScenarioError(file + ": <root>: expected a mapping");
  return root;
}

// The whole file as text, or ScenarioError "<file>: cannot open".
inline std::string read_text_file(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw ScenarioError(file + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace teleop::sim::detail
