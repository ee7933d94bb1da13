#include "core/framework/random.h"

#include <gtest/gtest.h>

namespace counterpoise {
namespace {

TEST(RandomStreams, SameSeedAndNameGiveTheSameSequence) {
  auto a = RandomStreams(42).Stream("ft.wrist_right");
  auto b = RandomStreams(42).Stream("ft.wrist_right");
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a(), b());
}

TEST(RandomStreams, NamesAndSeedsGiveDifferentSequences) {
  auto a = RandomStreams(42).Stream("ft.wrist_right");
  auto b = RandomStreams(42).Stream("ft.wrist_left");
  auto c = RandomStreams(43).Stream("ft.wrist_right");
  int same_ab = 0, same_ac = 0;
  for (int i = 0; i < 100; ++i) {
    const auto x = a();
    same_ab += x == b();
    same_ac += x == c();
  }
  EXPECT_EQ(same_ab, 0);
  EXPECT_EQ(same_ac, 0);
}

TEST(RandomStreams, AStreamDoesNotDependOnWhichOthersWereDrawn) {
  RandomStreams streams(5);
  auto first = streams.Stream("encoder");
  const auto expected = first();
  auto other = streams.Stream("imu");
  for (int i = 0; i < 1000; ++i) other();
  EXPECT_EQ(streams.Stream("encoder")(), expected);
}

}  // namespace
}  // namespace counterpoise
