// --dds / --domain (repeatable) and --dds2 / --domain2 on a command line (sources.hpp).
#pragma once

#include <CLI/CLI.hpp>

#include "sources.hpp"

namespace teleop::record_tool {

// second_is: what the second source is to this tool, for its --help.
inline void add_source_options(CLI::App& app, SourceArgs& a, const std::string& second_is) {
  app.add_option("--dds", a.dds,
                 "DDS vendor of a source, fastdds|cyclonedds (repeatable, paired with --domain; default fastdds)")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  app.add_option("--domain", a.domains,
                 "DDS domain of a source (repeatable, the n-th pairs with the n-th --dds; default 0)")
      ->check(CLI::Range(0, 230));
  app.add_option("--dds2", a.dds2, "vendor of a second source (" + second_is + ")")
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  app.add_option("--domain2", a.domain2, "domain of the second source")->check(CLI::Range(0, 230));
}

}  // namespace teleop::record_tool
