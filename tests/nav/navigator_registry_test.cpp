#include "nav/navigator_registry.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "core/errors.h"

namespace smartway::nav {
namespace {

TEST(NavigatorRegistry, OfflineNavigatorsDeclareWhatTheyNeed) {
  const auto registry = offlineNavigators();
  for (const auto type : {NavigatorType::kRandom, NavigatorType::kOracle, NavigatorType::kLandmark})
    EXPECT_TRUE(registry.has(type)) << navigatorTypeName(type);
  EXPECT_FALSE(registry.has(NavigatorType::kMllm));  // the mllm layer's entry

  const auto random = registry.needs(NavigatorConfig::ofType(NavigatorType::kRandom));
  EXPECT_FALSE(random.tags || random.history || random.llm || random.simulator);
  EXPECT_EQ(random.images, CandidateImages::kNone);
  const auto oracle = registry.needs(NavigatorConfig::ofType(NavigatorType::kOracle));
  EXPECT_TRUE(oracle.simulator);
  EXPECT_FALSE(oracle.tags);
  const auto landmark = registry.needs(NavigatorConfig::ofType(NavigatorType::kLandmark));
  EXPECT_TRUE(landmark.tags);
  EXPECT_FALSE(landmark.llm || landmark.simulator);
}

TEST(NavigatorRegistry, AMadeNavigatorKeepsItsEntrysNeeds) {
  const auto registry = offlineNavigators();
  const auto config = NavigatorConfig::ofType(NavigatorType::kLandmark);
  const auto navigator = registry.make(config);
  EXPECT_EQ(navigator->name(), "landmark");
  EXPECT_TRUE(navigator->needs().tags);
  EXPECT_EQ(navigator->needs().images, registry.needs(config).images);
}

TEST(NavigatorRegistry, AnUnregisteredTypeIsAnInputErrorNamingIt) {
  const auto registry = offlineNavigators();
  try {
    registry.make(NavigatorConfig::ofType(NavigatorType::kMllm));
    FAIL() << "mllm is not an offline navigator";
  } catch (const core::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("mllm"), std::string::npos) << what;
    EXPECT_NE(what.find("random, oracle, landmark"), std::string::npos) << what;
  }
}

TEST(NavigatorRegistry, TwiceRegisteredOrWithoutItsLlmIsABug) {
  auto registry = offlineNavigators();
  EXPECT_THROW(registry.add(registry.at(NavigatorType::kRandom)), std::logic_error);
  NavigatorEntry needs_llm = registry.at(NavigatorType::kRandom);
  needs_llm.type = NavigatorType::kMllm;
  needs_llm.needs = [](const NavigatorConfig&) {
    NavigatorNeeds needs;
    needs.llm = true;
    return needs;
  };
  registry.add(needs_llm);
  EXPECT_THROW(registry.make(NavigatorConfig::ofType(NavigatorType::kMllm)), std::logic_error);
}

}  // namespace
}  // namespace smartway::nav
