// SIGINT/SIGTERM turn into a flag the loops poll, so a node can hold or vent before it
// exits instead of dying mid-tick.
#pragma once

namespace teleop::runtime {

// Installs handlers for SIGINT and SIGTERM (idempotent).
void install_shutdown_handlers() noexcept;
// True once a shutdown signal arrived. Async-signal-safe flag read.
[[nodiscard]] bool shutdown_requested() noexcept;
// The signal number that requested shutdown (0 if none).
[[nodiscard]] int shutdown_signal() noexcept;
// For tests and for nodes that decide to stop on their own.
void request_shutdown() noexcept;

}  // namespace teleop::runtime
