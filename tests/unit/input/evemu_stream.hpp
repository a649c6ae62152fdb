// Reads an evemu-record text file (the format of `evemu-record`, used for the recorded
// gamepad streams under data/): absinfo lines "A: code min max ..." and event lines
// "E: sec.usec type code value" into input_event records.
#pragma once

#include <linux/input.h>

#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "teleop/input/gamepad_mapping.hpp"

namespace teleop::testing {

struct EvemuStream {
  std::map<unsigned, input::AbsRange> ranges;
  std::vector<input_event> events;
};

inline EvemuStream read_evemu(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  EvemuStream s;
  std::string line;
  while (std::getline(in, line)) {
    if (const auto h = line.find('#'); h != std::string::npos) line.erase(h);
    std::istringstream ls(line);
    std::string tag;
    if (!(ls >> tag)) continue;
    if (tag == "A:") {
      std::string code;
      int mn = 0, mx = 0;
      ls >> code >> mn >> mx;
      s.ranges[static_cast<unsigned>(std::stoul(code, nullptr, 16))] = input::AbsRange{mn, mx};
    } else if (tag == "E:") {
      std::string t, type, code;
      int value = 0;
      ls >> t >> type >> code >> value;
      input_event ev{};
      const auto dot = t.find('.');
      ev.input_event_sec = std::stol(t.substr(0, dot));
      ev.input_event_usec = std::stol(t.substr(dot + 1));
      ev.type = static_cast<__u16>(std::stoul(type, nullptr, 16));
      ev.code = static_cast<__u16>(std::stoul(code, nullptr, 16));
      ev.value = value;
      s.events.push_back(ev);
    }
  }
  return s;
}

}  // namespace teleop::testing
