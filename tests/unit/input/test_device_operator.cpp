#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "teleop/input/browser_reader.hpp"
#include "teleop/input/device_operator.hpp"
#include "teleop/input/device_reader.hpp"
#include "teleop/testing/alloc_counter.hpp"
#include "teleop/transport/topics.hpp"

using teleop::input::CommandKind;
using teleop::input::CommandShaper;
using teleop::input::DeviceOperator;
using teleop::input::DeviceSample;
using teleop::input::OperatorGains;
using teleop::input::ShaperConfig;
using teleop::model::VecX;
using teleop::runtime::LatestSlot;

namespace {

ShaperConfig config3() {
  ShaperConfig c;
  c.task_dim = 3;
  for (int i = 0; i < 3; ++i) c.routes[static_cast<std::size_t>(i)] = {i, 1.0};
  c.workspace_min = VecX::Constant(3, -1.0);
  c.workspace_max = VecX::Constant(3, 1.0);
  return c;
}

DeviceSample pushing_x(bool engage) {
  DeviceSample s;
  s.connected = true;
  s.axes[0] = 1.0f;
  s.buttons = engage ? 1u : 0u;
  return s;
}

// The loop's side, 20,000 ticks: the allocations this thread made; the forces' sum in `sink`.
// pause_every > 0 sleeps 0.1 ms every that many ticks, to let another thread's publisher in.
std::uint64_t loop_allocations(DeviceOperator& op, double& sink, int pause_every = 0) {
  const VecX X = VecX::Zero(3), Xdot = VecX::Zero(3);
  teleop::testing::AllocationScope scope;
  for (int i = 0; i < 20000; ++i) {
    op.tick(0.001);
    sink += op.force(0.0, X, Xdot)[0];
    if (pause_every > 0 && i % pause_every == 0) std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  return scope.count();
}

}  // namespace

TEST(DeviceOperator, SpringPullsTheTipToTheTargetWithOperatorDamping) {
  LatestSlot<DeviceSample> slot;
  DeviceOperator op(slot, CommandShaper(config3(), VecX::Zero(3)), OperatorGains{350.0, 80.0, 25.0, 40.0});
  slot.publish(pushing_x(false));
  op.tick(0.001);
  for (int i = 0; i < 300; ++i) {  // engaged long enough for the hold damping to blend out
    slot.publish(pushing_x(true));
    op.tick(0.001);
  }
  const VecX X = VecX::Zero(3), Xdot = VecX::Constant(3, 0.01);
  const VecX f = op.force(0.0, X, Xdot);
  EXPECT_NEAR(f[0], 350.0 * op.shaper().target()[0] - 80.0 * 0.01, 1e-9);
  EXPECT_NEAR(f[1], -80.0 * 0.01, 1e-12);
}

TEST(DeviceOperator, HoldAddsDampingAndForceIsSaturated) {
  LatestSlot<DeviceSample> slot;
  DeviceOperator op(slot, CommandShaper(config3(), VecX::Zero(3)), OperatorGains{350.0, 80.0, 25.0, 40.0});
  op.tick(0.001);  // nothing from the device: lost, hold weight 1
  const VecX f = op.force(0.0, VecX::Zero(3), VecX::Constant(3, 0.1));
  EXPECT_NEAR(f[0], -(80.0 + 40.0) * 0.1, 1e-12);
  const VecX g = op.force(0.0, VecX::Constant(3, -1.0), VecX::Zero(3));  // 350 N asked
  EXPECT_DOUBLE_EQ(g[0], 25.0);
}

TEST(DeviceOperator, ForceCommandActsOnTheTipDirectly) {
  LatestSlot<DeviceSample> slot;
  ShaperConfig c = config3();
  c.kind = CommandKind::force;
  c.scale = 5.0;
  c.rate_max = 1000.0;
  DeviceOperator op(slot, CommandShaper(c, VecX::Zero(3)), OperatorGains{0.0, 0.0, 25.0, 40.0});
  slot.publish(pushing_x(false));
  op.tick(0.001);
  for (int i = 0; i < 300; ++i) {
    slot.publish(pushing_x(true));
    op.tick(0.001);
  }
  const VecX f = op.force(0.0, VecX::Constant(3, 0.3), VecX::Zero(3));
  EXPECT_NEAR(f[0], 5.0, 1e-9);
  EXPECT_DOUBLE_EQ(f[1], 0.0);
}

// The loop's side of the hand-off: with a device thread publishing as fast as it can, the
// tick (slot take + shaper) and the force never touch the heap.
TEST(DeviceOperator, LoopReadPathAllocatesNothingWhileTheDeviceThreadPublishes) {
  LatestSlot<DeviceSample> slot;
  DeviceOperator op(slot, CommandShaper(config3(), VecX::Zero(3)), OperatorGains{350.0, 80.0, 25.0, 40.0});
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> published{0};
  std::thread device([&] {
    for (std::uint64_t i = 0; !stop.load(); ++i) {
      DeviceSample s = pushing_x((i / 1000) % 2 == 1);  // engage and release in turns
      s.seq = i;
      slot.publish(s);
      published.fetch_add(1);
    }
  });
  while (published.load() < 10) std::this_thread::yield();
  double sink = 0.0;
  const std::uint64_t allocations = loop_allocations(op, sink);
  stop = true;
  device.join();
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(op.samples(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

// The same with --input browser's reader: its DDS listener publishes every command it takes
// while the loop ticks a pointing-device shaper (the clutch path), allocation-free.
TEST(DeviceOperator, LoopReadPathAllocatesNothingWhileTheBrowserReaderTakesCommands) {
  namespace tp = teleop::transport;
  teleop::input::BrowserLink link;
  link.vendor = tp::Vendor::cyclonedds;
  link.domain = 98;  // no other test uses it
  link.qos = tp::default_qos_profile().at(tp::kQosCommand);
  teleop::input::BrowserReader reader({}, link, 3);
  ShaperConfig c = config3();
  c.absolute = true;
  DeviceOperator op(reader.slot(), CommandShaper(c, VecX::Zero(3)), OperatorGains{350.0, 80.0, 25.0, 40.0});
  tp::ParticipantOptions po;
  po.vendor = tp::Vendor::cyclonedds;
  po.domain_id = link.domain;
  tp::Participant part(po);
  auto writer = part.make_writer<tp::OperatorCommand>(tp::topics::kOperatorCommand, link.qos);
  ASSERT_TRUE(writer.wait_for_match(std::chrono::seconds(20)));
  std::atomic<bool> stop{false};
  std::thread page([&] {
    for (std::uint64_t i = 1; !stop.load(); ++i) {
      tp::OperatorCommand cmd;
      cmd.source_id = 1;
      cmd.seq = i;
      cmd.stamp_ns = tp::realtime_ns();
      cmd.dim = 3;
      cmd.target = {1e-5 * static_cast<double>(i % 1000), 0.0, 0.0};
      cmd.engaged = (i / 500) % 2 == 1 ? 1 : 0;  // engage and release in turns
      (void)writer.write(cmd);
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  while (reader.accepted() < 10) std::this_thread::yield();
  double sink = 0.0;
  const std::uint64_t allocations = loop_allocations(op, sink, 4);
  stop = true;
  page.join();
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(op.samples(), 100u);
  EXPECT_GT(op.shaper().engagements(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

// Below libevdev only the missing-device path can run on a machine without input devices:
// a node that is not there (or not an evdev node) is a disconnect, retried, never an error.
TEST(GamepadReader, MissingOrNonEvdevNodeIsADisconnectAndRetried) {
  const teleop::sim::InputSpec spec;
  const auto setup = teleop::input::resolve_device(spec, teleop::input::DeviceKind::gamepad, VecX::Zero(3), "test");
  for (const char* node : {"/nonexistent/input/event99", "/dev/null"}) {
    teleop::input::ReaderOptions ro;
    ro.device = node;
    ro.retry_ms = 5;
    auto reader = teleop::input::open_device_reader(setup, ro);
    DeviceSample s;
    std::uint64_t seen = 0;
    while (seen < 3) {  // three attempts published
      if (reader->slot().take(&s)) {
        EXPECT_FALSE(s.connected) << node;
        ++seen;
      }
      std::this_thread::yield();
    }
    EXPECT_EQ(reader->connects(), 0u) << node;
  }
}
