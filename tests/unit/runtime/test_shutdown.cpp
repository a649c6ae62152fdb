#include <gtest/gtest.h>

#include <csignal>

#include "teleop/runtime/shutdown.hpp"

TEST(Shutdown, SigtermSetsTheFlagInsteadOfKilling) {
  teleop::runtime::install_shutdown_handlers();
  EXPECT_FALSE(teleop::runtime::shutdown_requested());
  std::raise(SIGTERM);
  EXPECT_TRUE(teleop::runtime::shutdown_requested());
  EXPECT_EQ(teleop::runtime::shutdown_signal(), SIGTERM);
}
