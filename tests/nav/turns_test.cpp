#include "nav/turns.h"

#include <gtest/gtest.h>

#include "core/geometry.h"

namespace smartway::nav {
namespace {

double deg(double d) { return core::degToRad(d); }

TEST(Turns, EachPurposeKeepsItsOwnBands) {
  // The same bearing, three purposes: the prompt's 75 deg bound, the generator's 115.
  EXPECT_EQ(turnWords(kPromptTurns, deg(100)), "turn sharp right");
  EXPECT_EQ(turnWords(kInstructionTurns, deg(100)), "right");
  EXPECT_EQ(turnWords(kInstructionTurns, deg(-10)), "straight");
  EXPECT_EQ(turnWords(kInstructionTurns, deg(-45)), "slight left");
  EXPECT_EQ(turnWords(kInstructionTurns, deg(149)), "sharp right");
  EXPECT_EQ(turnWords(kInstructionTurns, deg(150)), "around");
  EXPECT_EQ(turnWords(kPromptTurns, deg(-181)), "turn around");  // wrapped to 179
  EXPECT_EQ(turnWords(kPromptTurns, deg(-361)), "go forward");   // wrapped to -1
}

TEST(Turns, SmartwayBandsFollowUpstreamsBounds) {
  EXPECT_STREQ(turnBandWords(kSmartwayTurns, 0), "forward");
  EXPECT_STREQ(turnBandWords(kSmartwayTurns, 29.9), "forward");
  EXPECT_STREQ(turnBandWords(kSmartwayTurns, 30), "slight_left");
  EXPECT_STREQ(turnBandWords(kSmartwayTurns, 150), "around");
  EXPECT_STREQ(turnBandWords(kSmartwayTurns, 210), "around");  // [150, 210] closed
  EXPECT_STREQ(turnBandWords(kSmartwayTurns, 210.001), "sharp_right");
  EXPECT_STREQ(turnBandWords(kSmartwayTurns, 270), "slight_right");
  EXPECT_STREQ(turnBandWords(kSmartwayTurns, 330), "forward");
  EXPECT_STREQ(turnBandWords(kSmartwayTurns, 360), "forward");
}

TEST(Turns, LandmarkTurnWordsPointAtTheirBearings) {
  EXPECT_TRUE(turnWordMatches("left", deg(-31)));
  EXPECT_FALSE(turnWordMatches("left", deg(-29.5)));
  EXPECT_FALSE(turnWordMatches("left", deg(90)));
  EXPECT_TRUE(turnWordMatches("right", deg(170)));
  EXPECT_TRUE(turnWordMatches("straight", deg(0)));
  EXPECT_TRUE(turnWordMatches("straight", deg(-29)));
  EXPECT_FALSE(turnWordMatches("straight", deg(30.5)));
  EXPECT_TRUE(turnWordMatches("around", deg(-136)));
  EXPECT_FALSE(turnWordMatches("around", deg(134.5)));
  EXPECT_FALSE(turnWordMatches("sideways", deg(0)));
  EXPECT_EQ(firstTurnWord({"go", "past", "then", "right", "left"}), "right");
  EXPECT_EQ(firstTurnWord({"go", "ahead"}), "");
}

}  // namespace
}  // namespace smartway::nav
