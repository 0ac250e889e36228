#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "../TestUtil.hpp"
#include "pipescan/core/AtomicFile.hpp"
#include "pipescan/core/Error.hpp"
#include "pipescan/core/OutputFolder.hpp"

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

TEST(OutputPath, ProblemsAreNamedAndGoodPathsPass) {
  TempDir dir;
  namespace fs = std::filesystem;
  using core::OutputKind;
  std::ofstream(dir.path() / "file") << "x";
  fs::create_directories(dir.path() / "folder");
  EXPECT_EQ(core::outputPathProblem(dir.path() / "new.pcd", OutputKind::kFile), "");
  EXPECT_EQ(core::outputPathProblem(dir.path() / "a" / "b" / "new", OutputKind::kFolder), "");
  EXPECT_EQ(core::outputPathProblem(dir.path() / "file", OutputKind::kFile), "");
  EXPECT_EQ(core::outputPathProblem(dir.path() / "folder", OutputKind::kFolder), "");
  EXPECT_EQ(core::outputPathProblem(dir.path() / "folder", OutputKind::kFile),
            "is a folder; give a file name");
  EXPECT_EQ(core::outputPathProblem(dir.path() / "file", OutputKind::kFolder),
            "is a file; give a folder");
  EXPECT_NE(core::outputPathProblem(dir.path() / "file" / "x.pcd", OutputKind::kFile)
                .find("is under " + (dir.path() / "file").string()),
            std::string::npos);
  EXPECT_NE(core::outputPathProblem(dir.path() / std::string(256, 'n'), OutputKind::kFile)
                .find("a name may have 255"),
            std::string::npos);
  ASSERT_EQ(::mkfifo((dir.path() / "fifo").c_str(), 0644), 0);
  EXPECT_NE(core::outputPathProblem(dir.path() / "fifo", OutputKind::kFile).find("never replaces"),
            std::string::npos);
}

TEST(AtomicFile, NeverReplacesWhatIsNotARegularFile) {
  TempDir dir;
  const auto fifo = dir.path() / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  EXPECT_THROW(core::writeFileAtomic(fifo, "bytes"), core::InputError);
  EXPECT_TRUE(std::filesystem::is_fifo(fifo));
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(e.path(), fifo) << "left " << e.path();
}

TEST(AtomicFile, InputFilesMustBeRegularAndWithinTheLimit) {
  TempDir dir;
  const auto file = dir.path() / "f.yaml";
  core::writeFileAtomic(file, std::string(100, 'x'));
  EXPECT_EQ(core::checkInputFile(file), 100u);
  EXPECT_EQ(core::readFile(file, 100).size(), 100u);
  auto reason = [](auto&& f) {
    try {
      f();
    } catch (const core::InputError& e) {
      return e.reason();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(reason([&] { core::readFile(file, 99); }).find("is 100 bytes, more than the 99"), 0u);
  EXPECT_EQ(reason([&] { core::readFile(dir.path()); }), "is a folder, not a file");
  EXPECT_EQ(reason([&] { core::readFile("/dev/zero"); }),
            "is not a regular file (a device, a pipe or a socket)");
  EXPECT_EQ(reason([&] { core::readFile(dir.path() / "missing"); }), "file not found");
}

}  // namespace
}  // namespace pipescan::test
