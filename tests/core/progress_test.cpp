#include "core/progress.h"

#include <gtest/gtest.h>

namespace smartway::core {
namespace {

TEST(Progress, FormatsDurations) {
  EXPECT_EQ(formatDuration(5), "0:05");
  EXPECT_EQ(formatDuration(125), "2:05");
  EXPECT_EQ(formatDuration(3723), "1:02:03");
  EXPECT_EQ(formatDuration(-1), "?");
}

TEST(Progress, LineShowsCountPercentRateAndEta) {
  Progress p("render", 200, "pano", 1e9);
  p.advance(50);
  const std::string line = p.line();
  EXPECT_NE(line.find("render 50/200 (25.0%)"), std::string::npos) << line;
  EXPECT_NE(line.find("pano/s"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA"), std::string::npos) << line;
  EXPECT_EQ(p.done(), 50);
  p.finish();
}

}  // namespace
}  // namespace smartway::core
