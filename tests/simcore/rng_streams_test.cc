// Random streams by purpose (simcore/src/rng.h): the platoon's purposes share
// the base stream in their fixed order, and a purpose of its own stream never
// shifts them.
#include <gtest/gtest.h>

#include <set>

#include "rng.h"
#include "simcore/params.h"
#include "simcore/platoon.h"

namespace simcore {
namespace {

TEST(IterationStreamsTest, BasePurposesShareTheIterationStream) {
  IterationStreams streams(99);
  Rng reference(99);
  for (StreamPurpose p :
       {StreamPurpose::kVehicles, StreamPurpose::kGeometry,
        StreamPurpose::kDrivers, StreamPurpose::kIcvPlacement}) {
    for (int i = 0; i < 5; ++i)
      EXPECT_EQ(streams.For(p).Next(), reference.Next());
  }
}

TEST(IterationStreamsTest, OwnStreamsAreIndependentOfTheBaseStream) {
  IterationStreams with(7), without(7);
  // Draws of later purposes in between, and many of them.
  for (int i = 0; i < 1000; ++i) with.For(StreamPurpose::kFleetClasses).Next();
  with.For(StreamPurpose::kV2vLoss).Next();
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(with.For(StreamPurpose::kVehicles).Next(),
              without.For(StreamPurpose::kVehicles).Next());
  }
  // Each own stream starts elsewhere than the base stream and the others.
  std::set<uint64_t> firsts;
  firsts.insert(Rng(7).Next());
  for (uint8_t key = kFirstOwnStream; key < kFirstOwnStream + kOwnStreams;
       ++key) {
    firsts.insert(Rng(IterationStreams::OwnSeed(7, key)).Next());
  }
  EXPECT_EQ(firsts.size(), 1u + kOwnStreams);
  // And depends on the iteration's seed.
  EXPECT_NE(IterationStreams::OwnSeed(7, kFirstOwnStream),
            IterationStreams::OwnSeed(8, kFirstOwnStream));
}

// The platoon is drawn as it always was: one stream, in section 2's order.
TEST(IterationStreamsTest, PlatoonDrawsKeepTheirOrder) {
  const Params params;
  const Platoon p = DrawPlatoon(params, 42, 3);
  Rng rng(static_cast<uint64_t>(p.stream_seed));
  for (int i = 0; i < p.n; ++i) {
    EXPECT_EQ(p.mass_kg[i], rng.Uniform(params.vehicle.mass_kg.min,
                                        params.vehicle.mass_kg.max));
  }
}

}  // namespace
}  // namespace simcore
