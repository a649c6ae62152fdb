#include "teleop/runtime/shutdown.hpp"

#include <atomic>
#include <csignal>

namespace teleop::runtime {

namespace {
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "signal flag must be lock-free");

extern "C" void on_signal(int sig) { g_signal.store(sig, std::memory_order_relaxed); }
}  // namespace

void install_shutdown_handlers() noexcept {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking wait returns EINTR and sees the flag
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool shutdown_requested() noexcept { return g_signal.load(std::memory_order_relaxed) != 0; }
int shutdown_signal() noexcept { return g_signal.load(std::memory_order_relaxed); }
void request_shutdown() noexcept { g_signal.store(-1, std::memory_order_relaxed); }

}  // namespace teleop::runtime
