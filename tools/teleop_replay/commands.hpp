// Commands typed on stdin while teleop_replay runs, one per line: p (pause/resume), s [N]
// (step N messages while paused), q (quit). Read by a thread that polls stdin, so a replay
// without a terminal (stdin /dev/null, closed) simply has none.
#pragma once

#include "replay.hpp"

#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

namespace teleop::replay {

// Applies one command line; false when it is not a command (the caller says so).
inline bool apply_command(const std::string& line, Controls& c) {
  std::string cmd = line.substr(0, line.find_first_of(" \t"));
  if (cmd == "p" || cmd == "pause" || cmd == "resume") {
    c.paused.store(!c.paused.load());
    return true;
  }
  if (cmd == "s" || cmd == "step") {
    const auto arg = line.find_first_not_of(" \t", cmd.size());
    const int n = arg == std::string::npos ? 1 : std::atoi(line.c_str() + arg);
    if (n <= 0) return false;
    c.paused.store(true);
    c.steps.fetch_add(n);
    return true;
  }
  if (cmd == "q" || cmd == "quit") {
    c.quit.store(true);
    return true;
  }
  return false;
}

class CommandReader {
 public:
  explicit CommandReader(Controls& c) : thread_([this, &c] { run(c); }) {}
  ~CommandReader() {
    stop_.store(true);
    thread_.join();
  }
  CommandReader(const CommandReader&) = delete;
  CommandReader& operator=(const CommandReader&) = delete;

 private:
  void run(Controls& c) {
    std::string line;
    char buf[256];
    while (!stop_.load()) {
      pollfd p{STDIN_FILENO, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      const ssize_t n = read(STDIN_FILENO, buf, sizeof buf);
      if (n <= 0) return;  // EOF or no stdin: no commands
      for (ssize_t i = 0; i < n; ++i) {
        if (buf[i] != '\n') {
          line.push_back(buf[i]);
          continue;
        }
        if (!line.empty() && !apply_command(line, c))
          std::fprintf(stderr, "teleop_replay: unknown command \"%s\" (p: pause/resume, s [N]: step, q: quit)\n",
                       line.c_str());
        else if (!line.empty())
          std::fprintf(stderr, "teleop_replay: %s\n", c.quit.load() ? "quit" : c.paused.load() ? "paused" : "playing");
        line.clear();
      }
    }
  }
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace teleop::replay
