// Shared by the campaign's fuzz targets (tests/fuzz/campaign): a scratch directory for the
// loaders that take a path, the contract check on what a loader throws, and the
// structure-aware YAML mutator (TELEOP_FUZZ_YAML_MUTATOR()).
//
// The contract every YAML loader is held to: it returns a result, or it throws its documented
// error type with a message that starts with the file's name ("<file>: <field>: <why>").
// A yaml-cpp exception getting out, another type, or a message that does not name the file is
// reported and aborts, so libFuzzer records the input as a crash.
#pragma once

#include <yaml-cpp/yaml.h>

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <string_view>
#include <typeinfo>
#include <vector>

extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t max_size);

namespace teleop::fuzz {

[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "\n==FUZZ FINDING== %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

// A per-process scratch directory (tmpfs when there is one); files are overwritten per input.
inline const std::string& scratch_dir() {
  static const std::string dir = [] {
    std::string base =
        access("/dev/shm", W_OK) == 0 ? "/dev/shm" : (std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp");
    std::string templ = base + "/teleop-fuzz-XXXXXX";
    std::vector<char> buf(templ.begin(), templ.end());
    buf.push_back('\0');
    if (!mkdtemp(buf.data())) finding("cannot create a scratch directory under " + base);
    return std::string(buf.data());
  }();
  static const bool cleanup = [] {
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch_dir(), ec);
    });
    return true;
  }();
  (void)cleanup;
  return dir;
}

inline std::string write_file(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::string path = scratch_dir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) finding("cannot write " + path);
  return path;
}
inline std::string write_file(const std::string& name, std::string_view text) {
  return write_file(name, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

// TELEOP_FUZZ_VERBOSE=1: print each rejection (to see what a seed or a crash input hits).
inline bool verbose() {
  static const bool v = std::getenv("TELEOP_FUZZ_VERBOSE") != nullptr;
  return v;
}

// Copies the start (max_bytes, whole lines) of every file of src_dir into <scratch>/<rel>/, so
// relative paths in the seeds (a scenario's traces/...) resolve next to the scratch file.
inline void mirror_heads(const std::string& src_dir, const std::string& rel, std::size_t max_bytes = 2048) {
  std::error_code ec;
  const std::filesystem::path dst = std::filesystem::path(scratch_dir()) / rel;
  std::filesystem::create_directories(dst, ec);
  for (const auto& e : std::filesystem::directory_iterator(src_dir, ec)) {
    std::ifstream in(e.path());
    std::string text, line;
    while (std::getline(in, line) && text.size() + line.size() + 1 <= max_bytes) text += line + "\n";
    std::ofstream(dst / e.path().filename()) << text;
  }
}

// The message of a loader's error must start with the file's name (or a prefix of it, e.g.
// the scratch directory when the loader reads a second file next to the first).
inline void require_names_file(const std::exception& e, const std::string& prefix) {
  const std::string_view what = e.what();
  if (what.substr(0, prefix.size()) != prefix)
    finding(std::string("error does not name the file '") + prefix + "' (" + typeid(e).name() +
            "): " + std::string(what));
}

// The documented error type E (and its message) is fine; anything else is a finding.
// Usage: expect_error<QosConfigError>(path, [&] { (void)load_qos_profile(path); });
template <class E, class F>
bool expect_error(const std::string& file_prefix, F&& f) {
  try {
    f();
    return true;
  } catch (const YAML::Exception& e) {
    finding(std::string("yaml-cpp exception escaped the loader (") + typeid(e).name() + "): " + e.what());
  } catch (const E& e) {
    require_names_file(e, file_prefix);
    if (verbose()) std::fprintf(stderr, "rejected: %s\n", e.what());
    return false;
  } catch (const std::exception& e) {
    finding(std::string("unexpected exception type ") + typeid(e).name() + ": " + e.what());
  } catch (...) {
    finding("unexpected non-std exception");
  }
}

// ---------------------------------------------------------------------------------------------
// Structure-aware YAML mutation. The input is parsed with yaml-cpp; one to three edits are made
// on the node tree (replace a scalar, rename a key, delete an entry, insert a key, copy a
// subtree elsewhere, change a node's kind, duplicate a list entry) and the tree is emitted again
// (block or flow style). Keys and values come from the target's libFuzzer dictionary (-dict=,
// read in LLVMFuzzerInitialize) and from every scalar seen in inputs mutated so far. Inputs
// that do not parse, and one call in four, get libFuzzer's own byte-level mutation instead,
// so the syntax level is explored too.

class YamlMutator {
 public:
  static YamlMutator& instance() {
    static YamlMutator m;
    return m;
  }

  // Reads `-dict=FILE` from the fuzzer's arguments: every "token" of the dictionary.
  void init_from_args(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
      std::string_view a = argv[i];
      if (a.substr(0, 6) == "-dict=") load_dict(std::string(a.substr(6)));
    }
    for (const char* v : {"",
                          "0",
                          "-1",
                          "1",
                          "0.5",
                          "1e308",
                          "-1e308",
                          "1e-320",
                          "1e309",
                          "18446744073709551616",
                          "9223372036854775807",
                          "-9223372036854775808",
                          "2147483648",
                          "4294967296",
                          ".inf",
                          "-.inf",
                          ".nan",
                          "~",
                          "null",
                          "true",
                          "false",
                          "yes",
                          "0x10",
                          "0o17",
                          "1_000",
                          "+12",
                          "-0",
                          "abc",
                          "infinite",
                          "auto",
                          "a.b",
                          "../x"})
      add_value(v);
  }

  std::size_t mutate(std::uint8_t* data, std::size_t size, std::size_t max_size, unsigned seed) {
    rng_.seed(seed);
    if (size == 0 || pick(4) == 0) return LLVMFuzzerMutate(data, size, max_size);
    std::string out;
    try {
      YAML::Node root = YAML::Load(std::string(reinterpret_cast<const char*>(data), size));
      nodes_.clear();
      if (!collect(root, 0)) return LLVMFuzzerMutate(data, size, max_size);  // cyclic or too deep
      const int edits = 1 + pick(3);
      for (int i = 0; i < edits; ++i) {
        edit(root);
        nodes_.clear();
        if (!collect(root, 0)) return LLVMFuzzerMutate(data, size, max_size);
      }
      YAML::Emitter e;
      if (pick(4) == 0) {
        e.SetMapFormat(YAML::Flow);
        e.SetSeqFormat(YAML::Flow);
      }
      e << root;
      if (!e.good()) return LLVMFuzzerMutate(data, size, max_size);
      out = e.c_str();
    } catch (...) {
      return LLVMFuzzerMutate(data, size, max_size);
    }
    if (out.empty() || out.size() > max_size) return LLVMFuzzerMutate(data, size, max_size);
    std::memcpy(data, out.data(), out.size());
    return out.size();
  }

 private:
  int pick(int n) { return static_cast<int>(rng_() % static_cast<unsigned>(n)); }
  template <class T>
  const T& any(const std::vector<T>& v) {
    return v[static_cast<std::size_t>(rng_() % v.size())];
  }

  void load_dict(const std::string& file) {
    std::ifstream in(file);
    for (std::string line; std::getline(in, line);) {
      const auto q = line.find('"');
      const auto e = line.rfind('"');
      if (line.empty() || line[0] == '#' || q == std::string::npos || e <= q) continue;
      std::string tok;
      for (std::size_t i = q + 1; i < e; ++i) {
        if (line[i] == '\\' && i + 1 < e) {
          ++i;
          if (line[i] == 'x' && i + 2 < e) {
            tok += static_cast<char>(std::stoi(line.substr(i + 1, 2), nullptr, 16));
            i += 2;
            continue;
          }
        }
        tok += line[i];
      }
      bool ident = !tok.empty();
      for (char c : tok) ident = ident && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
      if (ident) keys_.push_back(tok);
      add_value(tok);
    }
  }
  void add_value(const std::string& v) {
    if (values_.size() < 8192) values_.push_back(v);
  }

  // DFS over the tree; false when it is deeper than 64 (or cyclic, which yaml-cpp can build
  // from "&a [*a]"): such inputs get byte-level mutation only.
  bool collect(const YAML::Node& n, int depth) {
    if (depth > 64) return false;
    nodes_.push_back(n);
    if (n.IsScalar() && pick(16) == 0) add_value(n.Scalar());
    if (n.IsMap()) {
      for (const auto& kv : n) {
        if (kv.first.IsScalar() && pick(8) == 0 && keys_.size() < 8192) keys_.push_back(kv.first.Scalar());
        if (!collect(kv.second, depth + 1)) return false;
      }
    } else if (n.IsSequence()) {
      for (const auto& e : n)
        if (!collect(e, depth + 1)) return false;
    }
    return true;
  }

  std::string new_scalar(const std::string& old) {
    switch (pick(5)) {
      case 0: {  // byte-level edit of the old text
        std::string s = old.empty() ? std::string("0") : old;
        const std::size_t len = s.size();
        s.resize(len + 16);
        const std::size_t n = LLVMFuzzerMutate(reinterpret_cast<std::uint8_t*>(s.data()), len, s.size());
        s.resize(n);
        return s;
      }
      case 1: {  // a number near the old one
        char* end = nullptr;
        const double v = std::strtod(old.c_str(), &end);
        const double f[] = {-1.0, 10.0, 0.1, 1e6, 1e-6, 0.0, 1e300};
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.17g", (end != old.c_str() ? v : 1.0) * f[pick(7)]);
        return buf;
      }
      case 2:
        if (!keys_.empty()) return any(keys_);
        [[fallthrough]];
      default:
        return values_.empty() ? std::string("0") : any(values_);
    }
  }

  YAML::Node random_value() {
    switch (pick(6)) {
      case 0:
        return YAML::Clone(any(nodes_));
      case 1:
        return YAML::Node(YAML::NodeType::Map);
      case 2:
        return YAML::Node(YAML::NodeType::Sequence);
      case 3:
        return YAML::Node(YAML::NodeType::Null);
      default:
        return YAML::Node(new_scalar(""));
    }
  }

  void edit(YAML::Node& root) {
    YAML::Node n = any(nodes_);
    switch (pick(8)) {
      case 0:  // replace a scalar (or, if n is not one, any node) with a scalar
      case 1:
        n = YAML::Node(new_scalar(n.IsScalar() ? n.Scalar() : std::string()));
        break;
      case 2:  // rename a key of a mapping, keeping the order
        if (n.IsMap() && n.size() > 0) {
          const std::size_t victim = static_cast<std::size_t>(pick(static_cast<int>(n.size())));
          const std::string name = keys_.empty() ? new_scalar("") : any(keys_);
          YAML::Node m(YAML::NodeType::Map);
          std::size_t i = 0;
          for (const auto& kv : n) {
            if (i++ == victim)
              m[name] = kv.second;
            else
              m[kv.first] = kv.second;
          }
          n = m;
        }
        break;
      case 3:  // delete an entry of a mapping or a list
        if (n.IsMap() && n.size() > 0) {
          const std::size_t victim = static_cast<std::size_t>(pick(static_cast<int>(n.size())));
          YAML::Node m(YAML::NodeType::Map);
          std::size_t i = 0;
          for (const auto& kv : n)
            if (i++ != victim) m[kv.first] = kv.second;
          n = m;
        } else if (n.IsSequence() && n.size() > 0) {
          const std::size_t victim = static_cast<std::size_t>(pick(static_cast<int>(n.size())));
          YAML::Node s(YAML::NodeType::Sequence);
          for (std::size_t i = 0; i < n.size(); ++i)
            if (i != victim) s.push_back(n[i]);
          n = s;
        }
        break;
      case 4:  // insert a key (a schema key, usually) with some value
        if (n.IsMap() || n.IsNull()) {
          const std::string name = keys_.empty() ? new_scalar("") : any(keys_);
          n[name] = random_value();
        }
        break;
      case 5:  // copy a subtree over another node
        n = YAML::Clone(any(nodes_));
        break;
      case 6:  // change the kind of a node
        switch (pick(4)) {
          case 0: {
            YAML::Node s(YAML::NodeType::Sequence);
            s.push_back(YAML::Clone(n));
            n = s;
            break;
          }
          case 1: {
            YAML::Node m(YAML::NodeType::Map);
            m[keys_.empty() ? std::string("k") : any(keys_)] = YAML::Clone(n);
            n = m;
            break;
          }
          case 2:
            n = YAML::Node(YAML::NodeType::Null);
            break;
          default:
            n = YAML::Node(YAML::NodeType::Map);
            break;
        }
        break;
      default:  // duplicate or append a list entry
        if (n.IsSequence())
          n.push_back(n.size() > 0 && pick(2) ? YAML::Clone(n[n.size() - 1]) : random_value());
        else if (n.IsMap())
          n[new_scalar("")] = random_value();
        break;
    }
    (void)root;
  }

  std::minstd_rand rng_;
  std::vector<YAML::Node> nodes_;
  std::vector<std::string> keys_;
  std::vector<std::string> values_;
};

}  // namespace teleop::fuzz

// In a target's .cpp: the YAML mutator as libFuzzer's custom mutator, and the dictionary
// read at start-up. (With -dict= the same tokens also feed libFuzzer's byte-level mutations.)
#define TELEOP_FUZZ_YAML_MUTATOR()                                                                           \
  extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {                                             \
    teleop::fuzz::YamlMutator::instance().init_from_args(*argc, *argv);                                      \
    return 0;                                                                                                \
  }                                                                                                          \
  extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t max_size, \
                                                 unsigned int seed) {                                        \
    return teleop::fuzz::YamlMutator::instance().mutate(data, size, max_size, seed);                         \
  }
