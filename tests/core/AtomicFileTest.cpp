#include <gtest/gtest.h>

#include "../TestUtil.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"

namespace pipescan::test {
namespace {

TEST(AtomicFile, WritesWholeFileAndLeavesNoTemporary) {
  TempDir dir;
  const auto path = dir.path() / "sub" / "a.txt";
  core::writeFileAtomic(path, "hello");
  EXPECT_EQ(readText(path), "hello");
  int entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(path.parent_path())) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1);
}

TEST(AtomicFile, UncommittedWriteLeavesOldContentAndNoTemporary) {
  TempDir dir;
  const auto path = dir.path() / "a.txt";
  core::writeFileAtomic(path, "old");
  {
    core::AtomicFile file(path);
    core::writeFileAtomic(file.tempPath(), "half-written");
    // No commit: an error path.
  }
  EXPECT_EQ(readText(path), "old");
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp-" + std::to_string(::getpid())));
}

TEST(AtomicFile, ReadFileOfMissingFileNamesIt) {
  try {
    core::readFile("/nonexistent/x.yaml");
    FAIL() << "no exception";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/x.yaml");
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.yaml"), std::string::npos);
  }
}

TEST(InputError, FormatsFileLineReason) {
  EXPECT_STREQ(core::InputError("bad", "a.yaml", 7).what(), "a.yaml:7: bad");
  EXPECT_STREQ(core::InputError("bad", "a.yaml").what(), "a.yaml: bad");
  EXPECT_STREQ(core::InputError("bad").what(), "bad");
}

}  // namespace
}  // namespace pipescan::test
