#include "runs/navigators.h"

#include <gtest/gtest.h>

namespace smartway::runs {
namespace {
using namespace smartway::nav;

TEST(RunNavigators, TheRegistryHoldsEveryType) {
  for (const auto& entry : kNavigatorTypeNames) {
    ASSERT_TRUE(navigators().has(entry.value)) << entry.name;
    EXPECT_NE(std::string(navigators().at(entry.value).summary), "");
  }
  const auto mllm = navigators().needs(NavigatorConfig::ofType(NavigatorType::kMllm));
  EXPECT_TRUE(mllm.llm && mllm.tags && mllm.history);
  EXPECT_FALSE(mllm.simulator);
  EXPECT_EQ(mllm.images, CandidateImages::kFacing);  // style plus
  auto smartway = NavigatorConfig::ofType(NavigatorType::kMllm);
  smartway.style = PromptStyle::kSmartway;
  EXPECT_EQ(navigators().needs(smartway).images, CandidateImages::kNearestView);
  smartway.images = false;
  EXPECT_EQ(navigators().needs(smartway).images, CandidateImages::kNone);
}

TEST(RunNavigators, TheTaggerAndClientAreMadeOnlyWhenNeeded) {
  llm::ClientConfig offline_llm;  // never dialled: setting up makes no request
  offline_llm.api_key_env = "";
  offline_llm.cache = llm::CacheMode::kOff;
  const auto oracle = setUpNavigators(NavigatorConfig::ofType(NavigatorType::kOracle), offline_llm);
  EXPECT_EQ(oracle.tagger, nullptr);
  EXPECT_EQ(oracle.context.llm, nullptr);
  EXPECT_EQ(oracle.make()->name(), "oracle");

  const auto landmark =
      setUpNavigators(NavigatorConfig::ofType(NavigatorType::kLandmark), offline_llm);
  ASSERT_NE(landmark.tagger, nullptr);
  EXPECT_EQ(landmark.context.llm, nullptr);
  EXPECT_TRUE(landmark.make()->needs().tags);

  auto mllm_config = NavigatorConfig::ofType(NavigatorType::kMllm);
  const auto mllm = setUpNavigators(mllm_config, offline_llm, "traces");
  ASSERT_NE(mllm.tagger, nullptr);
  ASSERT_NE(mllm.context.llm, nullptr);
  EXPECT_EQ(mllm.context.trace_dir, "traces");
  EXPECT_EQ(mllm.make()->name(), "mllm");
}

}  // namespace
}  // namespace smartway::runs
