// Child processes for the node integration tests: spawn with output to a file, wait with a
// timeout (then SIGKILL), signal. Every test kills what it started, by pid.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace teleop::test {

class Proc {
 public:
  Proc(const std::vector<std::string>& argv, const std::string& log) {
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = open(log.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      std::vector<char*> a;
      for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
      a.push_back(nullptr);
      execvp(a[0], a.data());
      _exit(127);
    }
  }
  ~Proc() {
    if (pid_ > 0 && !done_) {
      kill(pid_, SIGKILL);
      (void)wait_for(std::chrono::seconds(5));
    }
  }
  Proc(const Proc&) = delete;
  Proc& operator=(const Proc&) = delete;
  void signal(int sig) const {
    if (pid_ > 0 && !done_) kill(pid_, sig);
  }
  // Exit code, or -1 on timeout (the process is then killed), 128+sig when signalled.
  int wait_for(std::chrono::seconds timeout) {
    if (done_) return rc_;
    const auto until = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      int st = 0;
      const pid_t r = waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        done_ = true;
        rc_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        return rc_;
      }
      if (std::chrono::steady_clock::now() > until) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &st, 0);
        done_ = true;
        rc_ = -1;
        return rc_;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

 private:
  pid_t pid_ = -1;
  bool done_ = false;
  int rc_ = -1;
};

inline std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

inline nlohmann::json load_json(const std::string& path) { return nlohmann::json::parse(slurp(path)); }

inline std::string fresh_dir(const std::string& name) {
  const std::string d = std::string(TELEOP_TEST_TMP) + "/" + name + "-" + std::to_string(getpid());
  std::system(("rm -rf '" + d + "' && mkdir -p '" + d + "'").c_str());
  return d;
}

}  // namespace teleop::test
