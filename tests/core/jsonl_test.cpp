#include "core/jsonl.h"

#include <gtest/gtest.h>

#include <thread>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "testing/support.h"

namespace smartway::core {
namespace {
using nlohmann::json;

constexpr auto messageOf = smartway::testing::messageOf<InputError>;

TEST(Jsonl, AppendedRecordsReadBackInOrder) {
  smartway::testing::TempDir dir;
  {
    JsonlAppender out(dir / "a.jsonl");
    for (int i = 0; i < 3; ++i) out.append({{"i", i}});
  }
  JsonlAppender(dir / "a.jsonl").append({{"i", 3}});  // appends, keeps what is there
  const auto values = readJsonl(dir / "a.jsonl", "a record");
  ASSERT_EQ(values.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(values[i].at("i"), i);
  JsonlAppender(dir / "a.jsonl", JsonlAppender::Open::kTruncate).append({{"i", 9}});
  EXPECT_EQ(readJsonl(dir / "a.jsonl", "a record").size(), 1u);
  EXPECT_TRUE(readJsonl(dir / "missing.jsonl", "a record").empty());
}

TEST(Jsonl, ATornLastLineIsDroppedAndCutOnlyWhenAsked) {
  smartway::testing::TempDir dir;
  const auto file = dir / "e.jsonl";
  const std::string whole = "{\"i\": 0}\n\n{\"i\": 1}\n", torn = whole + "{\"i\": 2, \"pa";
  smartway::testing::writeText(file, torn);
  EXPECT_EQ(readJsonl(file, "a record").size(), 2u);
  EXPECT_EQ(readFile(file), torn);  // kSkip leaves the file alone
  EXPECT_EQ(readJsonl(file, "a record", TornTail::kTruncate).size(), 2u);
  EXPECT_EQ(readFile(file), whole);
  JsonlAppender(file).append({{"i", 2}});
  EXPECT_EQ(readJsonl(file, "a record").back().at("i"), 2);
}

TEST(Jsonl, ABadLineOrRecordNamesTheFileAndTheLine) {
  smartway::testing::TempDir dir;
  const auto file = dir / "e.jsonl";
  smartway::testing::writeText(file, "{\"TL\": 1}\n{oops}\n{\"TL\": 2}\n");
  auto message = messageOf([&] { readJsonl(file, "an episode record"); });
  EXPECT_NE(message.find("e.jsonl line 2 is not an episode record"), std::string::npos) << message;
  smartway::testing::writeText(file, "{\"TL\": 1}\n{\"TL\": \"oops\"}\n");
  message = messageOf([&] {
    readJsonl(file, "an episode record", [](const json& j, int) { j.at("TL").get<double>(); });
  });
  EXPECT_NE(message.find("e.jsonl line 2 is not an episode record"), std::string::npos) << message;
}

TEST(Jsonl, ConcurrentAppendsKeepEveryLineWhole) {
  smartway::testing::TempDir dir;
  {
    JsonlAppender out(dir / "c.jsonl");
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
      threads.emplace_back([&, t] {
        for (int i = 0; i < 25; ++i)
          out.append({{"t", t}, {"i", i}, {"pad", std::string(300, 'x')}});
      });
    for (auto& t : threads) t.join();
  }
  EXPECT_EQ(readJsonl(dir / "c.jsonl", "a record").size(), 100u);
}

}  // namespace
}  // namespace smartway::core
