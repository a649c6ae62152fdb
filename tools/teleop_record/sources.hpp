// The DDS sources of a tool that listens to every teleop topic (teleop_record, teleop_dashboard):
// --dds / --domain pairs (repeatable) and --dds2 / --domain2, resolved and checked in one place.
#pragma once

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "teleop/transport/participant.hpp"

namespace teleop::record_tool {

struct Source {
  transport::Vendor vendor{transport::Vendor::fastdds};
  int domain{0};
};

// The options as given (source_options.hpp adds them to a command line).
struct SourceArgs {
  std::vector<std::string> dds;  // fastdds | cyclonedds, already checked by the command line
  std::vector<int> domains;
  std::string dds2;
  int domain2 = -1;
};

// Appends the sources to `out` (default: fastdds domain 0); "" or why the options are refused.
[[nodiscard]] inline std::string resolve_sources(SourceArgs a, std::vector<Source>& out) {
  if (a.dds.empty()) a.dds.push_back("fastdds");
  if (a.domains.empty()) a.domains.assign(a.dds.size(), 0);
  if (a.domains.size() != a.dds.size())
    return "give one --domain per --dds (" + std::to_string(a.dds.size()) + " --dds, " +
           std::to_string(a.domains.size()) + " --domain)";
  for (std::size_t i = 0; i < a.dds.size(); ++i) out.push_back({*transport::parse_vendor(a.dds[i]), a.domains[i]});
  if (!a.dds2.empty() || a.domain2 >= 0) {
    if (a.dds2.empty() || a.domain2 < 0) return "--dds2 and --domain2 go together";
    out.push_back({*transport::parse_vendor(a.dds2), a.domain2});
  }
  std::set<std::pair<int, int>> seen;
  for (const auto& s : out)
    if (!seen.insert({static_cast<int>(s.vendor), s.domain}).second)
      return "source " + std::string(transport::to_string(s.vendor)) + " domain " + std::to_string(s.domain) +
             " given twice";
  return "";
}

}  // namespace teleop::record_tool
