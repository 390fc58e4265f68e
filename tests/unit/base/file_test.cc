// Whole-file reads and atomic writes: what a caller sees on success and on each failure.
#include "base/file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace uavfarm::base {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A fresh directory of its own per test, removed afterwards.
class FileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::path(::testing::TempDir()) / "file_test-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add);
    fs::remove_all(dir_);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::vector<std::string> Entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    return names;
  }

  fs::path dir_;
};

TEST_F(FileTest, ReadFileReturnsTheBytesUnchanged) {
  const std::string bytes("a\r\nb\0c\xff", 7);
  std::ofstream(Path("f"), std::ios::binary) << bytes;
  absl::StatusOr<std::string> read = ReadFile(Path("f"));
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(*read, bytes);
}

TEST_F(FileTest, ReadFileOfAnEmptyFileIsEmpty) {
  std::ofstream(Path("empty"));
  absl::StatusOr<std::string> read = ReadFile(Path("empty"));
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(*read, "");
}

TEST_F(FileTest, ReadFileOfAMissingFileIsNotFoundNamingThePath) {
  absl::StatusOr<std::string> read = ReadFile(Path("missing.textproto"));
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(read.status().message(), absl::StrCat(Path("missing.textproto"), ": no such file"));
}

TEST_F(FileTest, ReadFileOfADirectoryNamesThePathAndTheReason) {
  absl::StatusOr<std::string> read = ReadFile(dir_.string());
  ASSERT_FALSE(read.ok());
  EXPECT_THAT(read.status().message(),
              HasSubstr(absl::StrCat(dir_.string(), ": cannot read: Is a directory")));
}

TEST_F(FileTest, WriteFileAtomicallyCreatesAndReplacesAndLeavesNoTemporaryFile) {
  ASSERT_TRUE(WriteFileAtomically(Path("out.csv"), "first\n").ok());
  EXPECT_EQ(*ReadFile(Path("out.csv")), "first\n");
  ASSERT_TRUE(WriteFileAtomically(Path("out.csv"), "second, longer\n").ok());
  EXPECT_EQ(*ReadFile(Path("out.csv")), "second, longer\n");
  ASSERT_TRUE(WriteFileAtomically(Path("out.csv"), "").ok());
  EXPECT_EQ(*ReadFile(Path("out.csv")), "");
  EXPECT_THAT(Entries(), ::testing::ElementsAre("out.csv"));
}

TEST_F(FileTest, WriteFileAtomicallyGivesTheUsualModeOfANewFile) {
  const mode_t umask_was = ::umask(022);
  ASSERT_TRUE(WriteFileAtomically(Path("report.md"), "x").ok());
  ::umask(umask_was);
  struct stat st;
  ASSERT_EQ(::stat(Path("report.md").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
}

TEST_F(FileTest, WriteFileAtomicallyIntoAMissingDirectoryFailsNamingThePath) {
  const std::string path = Path("no/such/dir/out.txt");
  absl::Status s = WriteFileAtomically(path, "x");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(s.message(), HasSubstr(absl::StrCat(path, ": ")));
  EXPECT_THAT(s.message(), HasSubstr("No such file or directory"));
}

TEST_F(FileTest, WriteFileAtomicallyKeepsTheOldFileWhenTheDirectoryIsNotWritable) {
  if (::geteuid() == 0) GTEST_SKIP() << "root may write into a read-only directory";
  ASSERT_TRUE(WriteFileAtomically(Path("suite.textproto"), "old").ok());
  fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec);
  absl::Status s = WriteFileAtomically(Path("suite.textproto"), "new");
  fs::permissions(dir_, fs::perms::owner_all);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), absl::StatusCode::kPermissionDenied);
  EXPECT_THAT(s.message(), HasSubstr(Path("suite.textproto")));
  EXPECT_THAT(s.message(), HasSubstr("Permission denied"));
  EXPECT_EQ(*ReadFile(Path("suite.textproto")), "old");
  EXPECT_THAT(Entries(), ::testing::ElementsAre("suite.textproto"));
}

TEST_F(FileTest, WriteFileAtomicallyOverADirectoryFailsAndRemovesTheTemporaryFile) {
  // The rename is what fails here: the temporary file was written and must not stay behind.
  fs::create_directory(Path("taken"));
  std::ofstream(Path("taken/inside"));
  absl::Status s = WriteFileAtomically(Path("taken"), "x");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr(absl::StrCat(Path("taken"), ": cannot replace: ")));
  EXPECT_THAT(Entries(), ::testing::ElementsAre("taken"));
  EXPECT_TRUE(fs::exists(Path("taken/inside")));
}

}  // namespace
}  // namespace uavfarm::base
