// teleop_replay's clock and commands without DDS: the schedule and stamp map, pauses and loop
// passes moving it, seq continuing where the recorded one does not increase, stdin commands.
#include <gtest/gtest.h>

#include "commands.hpp"
#include "timeline.hpp"

namespace {

using teleop::replay::Controls;
using teleop::replay::SeqContinuation;
using teleop::replay::Timeline;

constexpr std::uint64_t kT0 = 1'797'000'000'000'000'000ULL;  // a recorded CLOCK_REALTIME instant

TEST(ReplayTimeline, DeadlinesFollowTheLogTimesScaledByTheRate) {
  const Timeline at1(kT0, 1.0, 5'000, 9'000);
  EXPECT_EQ(at1.deadline(kT0), 5'000);
  EXPECT_EQ(at1.deadline(kT0 + 1'000'003), 5'000 + 1'000'003) << "rate 1 keeps the spacing to the nanosecond";
  const Timeline at2(kT0, 2.0, 0, 0);
  EXPECT_EQ(at2.deadline(kT0 + 1'000'000), 500'000);
  const Timeline half(kT0, 0.5, 0, 0);
  EXPECT_EQ(half.deadline(kT0 + 1'000'000), 2'000'000);
}

TEST(ReplayTimeline, StampsKeepTheirRecordedAgeAtTheMessagesReplayInstant) {
  Timeline tl(kT0, 2.0, 0, 4'000'000'000'000'000'000LL);
  const std::uint64_t log = kT0 + 10'000'000;
  const std::int64_t stamp = static_cast<std::int64_t>(log) - 300'000'000;  // recorded behind a 0.3 s relay
  EXPECT_EQ(tl.restamp(stamp, log), 4'000'000'000'000'000'000LL + 5'000'000 - 300'000'000);
  EXPECT_EQ(tl.restamp(0, log), 0) << "an unset stamp stays unset";
  tl.shift(1'000);
  EXPECT_EQ(tl.deadline(log), 5'001'000) << "a pause moves deadlines and stamps alike";
  EXPECT_EQ(tl.restamp(stamp, log), 4'000'000'000'000'000'000LL + 5'001'000 - 300'000'000);
}

TEST(ReplaySeq, ContinuesAtLastPlusOneWhereverTheRecordedSeqDoesNotIncrease) {
  SeqContinuation s;
  EXPECT_EQ(s.map(5), 5u);
  EXPECT_EQ(s.map(6), 6u);
  EXPECT_EQ(s.map(9), 9u) << "a gap in the recording stays a gap";
  EXPECT_EQ(s.map(5), 10u) << "the next loop pass";
  EXPECT_EQ(s.map(6), 11u);
  EXPECT_EQ(s.map(1), 12u) << "a recorded writer that restarted";
  EXPECT_EQ(s.map(1), 13u) << "a duplicate";
  EXPECT_EQ(s.rebased(), 3u);
}

TEST(ReplayCommands, PauseStepAndQuit) {
  Controls c;
  EXPECT_TRUE(apply_command("p", c));
  EXPECT_TRUE(c.paused.load());
  EXPECT_TRUE(apply_command("pause", c));
  EXPECT_FALSE(c.paused.load()) << "p toggles";
  EXPECT_TRUE(apply_command("s 100", c));
  EXPECT_TRUE(c.paused.load()) << "a step pauses";
  EXPECT_EQ(c.steps.load(), 100);
  EXPECT_TRUE(apply_command("step", c));
  EXPECT_EQ(c.steps.load(), 101);
  EXPECT_FALSE(apply_command("s -3", c));
  EXPECT_FALSE(apply_command("jump", c));
  EXPECT_FALSE(c.quit.load());
  EXPECT_TRUE(apply_command("q", c));
  EXPECT_TRUE(c.quit.load());
}

}  // namespace
