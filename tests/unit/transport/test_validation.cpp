// Inbound validation: what is rejected, for which reason, and the per-writer seq check.
#include "teleop/transport/validation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace tp = teleop::transport;

namespace {
tp::TaskSpaceState valid_state() {
  tp::TaskSpaceState s;
  s.role = tp::Role::leader;
  s.dim = 3;
  s.x = {0.1, 0.2, 0.3};
  s.storage_count = 2;
  return s;
}
}  // namespace

TEST(TransportValidation, ValidStateIsAccepted) { EXPECT_FALSE(tp::check_content(valid_state(), {}).has_value()); }

TEST(TransportValidation, NanAndInfAnywhereAreNonFinite) {
  for (int field = 0; field < 6; ++field) {
    tp::TaskSpaceState s = valid_state();
    const double bad = field % 2 ? std::numeric_limits<double>::infinity() : std::nan("");
    if (field == 0) s.x[1] = bad;
    if (field == 1) s.xdot[2] = bad;
    if (field == 2) s.force[0] = bad;
    if (field == 3) s.storage[7] = bad;
    if (field >= 4) s.energy_in = bad;
    EXPECT_EQ(tp::check_content(s, {}), tp::RejectReason::non_finite) << field;
  }
}

TEST(TransportValidation, DimensionMustBeTwoOrThreeAndAsExpected) {
  tp::TaskSpaceState s = valid_state();
  for (std::uint8_t d : {0, 1, 4, 255}) {
    s.dim = d;
    EXPECT_EQ(tp::check_content(s, {}), tp::RejectReason::bad_dimension) << int(d);
  }
  s.dim = 2;
  EXPECT_FALSE(tp::check_content(s, {}).has_value());
  tp::ValidationRules r;
  r.expected_dim = 3;
  EXPECT_EQ(tp::check_content(s, r), tp::RejectReason::bad_dimension);
}

TEST(TransportValidation, RoleMustBeKnownAndAsExpected) {
  tp::TaskSpaceState s = valid_state();
  tp::ValidationRules r;
  r.expected_role = tp::Role::follower;
  EXPECT_EQ(tp::check_content(s, r), tp::RejectReason::wrong_role);
  s.role = static_cast<tp::Role>(7);
  EXPECT_EQ(tp::check_content(s, {}), tp::RejectReason::wrong_role);
}

TEST(TransportValidation, OptionalRangeBoundRejectsLargeValues) {
  tp::TaskSpaceState s = valid_state();
  s.force[2] = -1e4;
  EXPECT_FALSE(tp::check_content(s, {}).has_value());
  tp::ValidationRules r;
  r.max_abs = 100.0;
  EXPECT_EQ(tp::check_content(s, r), tp::RejectReason::out_of_range);
}

// E_in integrates the power into the channel, max(-p, 0): a negative value is not a state.
TEST(TransportValidation, NegativePassivityEnergyIsOutOfRange) {
  tp::TaskSpaceState s = valid_state();
  s.energy_in = 12.5;
  EXPECT_FALSE(tp::check_content(s, {}).has_value());
  s.energy_in = -1e-9;
  EXPECT_EQ(tp::check_content(s, {}), tp::RejectReason::out_of_range);
}

TEST(TransportValidation, ReportedDelayPeakMustBeFiniteAndNonNegative) {
  tp::MonitorReport m;
  m.role = tp::Role::leader;
  m.inbound_delay_peak_s = 0.41;
  EXPECT_FALSE(tp::check_content(m, {}).has_value());
  m.inbound_delay_peak_s = std::nan("");
  EXPECT_EQ(tp::check_content(m, {}), tp::RejectReason::non_finite);
  m.inbound_delay_peak_s = -0.001;
  EXPECT_EQ(tp::check_content(m, {}), tp::RejectReason::out_of_range);
}

TEST(TransportValidation, StorageCountAboveCapacityIsRejected) {
  tp::TaskSpaceState s = valid_state();
  s.storage_count = tp::kStorageTermsMax + 1;
  EXPECT_EQ(tp::check_content(s, {}), tp::RejectReason::bad_count);
}

TEST(TransportValidation, OtherTypesAreChecked) {
  tp::SessionAnnounce a;
  a.role = tp::Role::follower;
  a.dim = 2;
  EXPECT_FALSE(tp::check_content(a, {}).has_value());
  a.lambda = std::nan("");
  EXPECT_EQ(tp::check_content(a, {}), tp::RejectReason::non_finite);
  tp::MonitorReport m;
  m.role = tp::Role::leader;
  m.storage[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(tp::check_content(m, {}), tp::RejectReason::non_finite);
  tp::ClockSync c;
  EXPECT_EQ(tp::check_content(c, {}), tp::RejectReason::wrong_role);
}

TEST(TransportSeqTracker, DuplicateAndOldSeqAreRejectedPerWriter) {
  tp::SeqTracker t;
  EXPECT_FALSE(t.accept(1, 10).has_value());
  EXPECT_EQ(t.accept(1, 10), tp::RejectReason::duplicate_seq);
  EXPECT_EQ(t.accept(1, 9), tp::RejectReason::old_seq);
  EXPECT_FALSE(t.accept(1, 12).has_value());  // gaps are fine (loss)
  EXPECT_FALSE(t.accept(2, 1).has_value());   // another writer has its own sequence
  EXPECT_EQ(t.accept(1, 11), tp::RejectReason::old_seq);
  t.forget(1);
  EXPECT_FALSE(t.accept(1, 1).has_value());
}

TEST(TransportSeqTracker, MoreWritersThanSlotsStillTracksRecentOnes) {
  tp::SeqTracker t;
  for (std::uint64_t w = 0; w < 3 * tp::SeqTracker::kMaxWriters; ++w) EXPECT_FALSE(t.accept(w, 5).has_value());
  const std::uint64_t last = 3 * tp::SeqTracker::kMaxWriters - 1;
  EXPECT_EQ(t.accept(last, 5), tp::RejectReason::duplicate_seq);
}
