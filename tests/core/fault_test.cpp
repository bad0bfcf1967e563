#include "core/fault.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "core/atomic_file.h"
#include "testing/support.h"

namespace smartway::core {
namespace {
namespace fs = std::filesystem;

// Runs `body` in a child process with SMARTWAY_KILL_AT=`spec` (read once per process, so only a
// fresh process sees it); returns the signal that ended the child, 0 if it exited.
template <typename Body>
int inChild(const std::string& spec, Body body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("SMARTWAY_KILL_AT", spec.c_str(), 1);
    body();
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFSIGNALED(status) ? WTERMSIG(status) : 0;
}

TEST(Fault, KillsOnTheNthPassOfTheNamedPointOnly) {
  smartway::testing::TempDir dir;
  const auto passes = dir / "passes";
  auto count = [&](const char* point) {
    return [=] {
      for (int i = 1; i <= 5; ++i) {
        killPoint("other");
        killPoint(point);
        std::ofstream(passes) << i;  // survived pass i
      }
    };
  };
  EXPECT_EQ(inChild("step@3", count("step")), SIGKILL);
  EXPECT_EQ(readFile(passes), "2");
  EXPECT_EQ(inChild("step", count("step")), SIGKILL);  // default: the first pass
  EXPECT_EQ(readFile(passes), "2");  // not overwritten: it died before pass 1 ended
  EXPECT_EQ(inChild("append:*@2", count("append:episodes.jsonl")), SIGKILL);
  EXPECT_EQ(readFile(passes), "1");
  EXPECT_EQ(inChild("append:x", count("append:episodes.jsonl")), 0);  // no match: runs to the end
  EXPECT_EQ(readFile(passes), "5");
  EXPECT_EQ(inChild("", count("step")), 0);
}

TEST(Fault, AKillMidWriteLeavesTheOldFileAndAHalfTemporary) {
  smartway::testing::TempDir dir;
  smartway::testing::writeText(
      dir / "f.txt", "old");  // not writeFileAtomic: this process must not read the variable yet
  const std::string fresh(1000, 'n');
  EXPECT_EQ(inChild("write:f.txt", [&] { writeFileAtomic(dir / "f.txt", fresh); }), SIGKILL);
  EXPECT_EQ(readFile(dir / "f.txt"), "old");
  int temporaries = 0;
  for (const auto& e : fs::directory_iterator(dir.path()))
    if (e.path().filename().string().find(".f.txt.tmp.") == 0) {
      ++temporaries;
      EXPECT_EQ(fs::file_size(e.path()), 500u);  // half of it was on disk
    }
  EXPECT_EQ(temporaries, 1);
  EXPECT_EQ(inChild("renamed:f.txt", [&] { writeFileAtomic(dir / "f.txt", fresh); }), SIGKILL);
  EXPECT_EQ(readFile(dir / "f.txt"), fresh);  // the kill came after the rename
}

TEST(Fault, AStreamIsKilledOnceHalfOfWhatItExpectsIsOnDisk) {
  smartway::testing::TempDir dir;
  const std::string chunk(300, 'c');
  auto stream = [&] {
    writeStreamAtomic(dir / "g.bin", 1000, [&](const ByteSink& sink) {
      for (int i = 0; i < 4; ++i) sink(chunk.data(), chunk.size());
    });
  };
  EXPECT_EQ(inChild("write:g.bin", stream), SIGKILL);
  EXPECT_FALSE(fs::exists(dir / "g.bin"));
  for (const auto& e : fs::directory_iterator(dir.path()))
    EXPECT_EQ(fs::file_size(e.path()), 600u);  // the chunk that crossed 500 bytes, not the next
}

}  // namespace
}  // namespace smartway::core
