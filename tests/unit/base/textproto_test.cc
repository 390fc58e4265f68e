// Text-format loading: the message it yields, and errors a user can find in the file.
#include "base/textproto.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "uavfarm/v1/task.pb.h"

namespace uavfarm::base {
namespace {

using ::testing::HasSubstr;

TEST(TextProto, ParsesAMessage) {
  v1::Task task;
  task.set_family("stale");
  ASSERT_TRUE(ParseTextProto("id: \"advanced/7\"\ntext: \"fly up\"\nground_truth { dz: 2 }",
                             "t.textproto", &task)
                  .ok());
  EXPECT_EQ(task.id(), "advanced/7");
  EXPECT_EQ(task.text(), "fly up");
  ASSERT_EQ(task.ground_truth_size(), 1);
  EXPECT_EQ(task.ground_truth(0).dz(), 2);
  EXPECT_EQ(task.family(), "") << "parsing replaces what the message held";
}

TEST(TextProto, ErrorsNameFileLineAndColumnCountedFromOne) {
  v1::Task task;
  absl::Status s = ParseTextProto("id: \"a\"\n  txt: \"b\"\n", "suites/my.textproto", &task);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  // Protobuf places an unknown field's error at the token after its name (the ':').
  EXPECT_EQ(std::string(s.message()),
            "suites/my.textproto:2:6: Message type \"uavfarm.v1.Task\" has no field named \"txt\".");
}

TEST(TextProto, OnlyTheFirstErrorIsReported) {
  v1::Task task;
  absl::Status s = ParseTextProto("id: 1 2 3\nnope: 4\n", "f", &task);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(std::string(s.message()), ::testing::StartsWith("f:1:"));
  EXPECT_EQ(s.message().find('\n'), absl::string_view::npos) << s.message();
}

TEST(TextProto, MergeKeepsWhatTheTextDoesNotSetAndAppliesDefaultValues) {
  v1::Task task;
  task.set_id("kept");
  task.set_start_airborne(true);
  ASSERT_TRUE(MergeTextProto("start_airborne: false text: \"new\"", "over", &task).ok());
  EXPECT_EQ(task.id(), "kept");
  EXPECT_EQ(task.text(), "new");
  EXPECT_FALSE(task.start_airborne());
  absl::Status s = MergeTextProto("\n\nid: {", "over.textproto", &task);
  EXPECT_THAT(std::string(s.message()), ::testing::StartsWith("over.textproto:3:"));
}

TEST(TextProto, ReadTextProtoNamesThePathInParseAndReadErrors) {
  const std::string dir = ::testing::TempDir();
  const std::string path = absl::StrCat(dir, "/textproto_test-", ::getpid(), ".textproto");
  std::ofstream(path) << "id: \"x\"\n\ntext: oops\n";
  v1::Task task;
  absl::Status s = ReadTextProto(path, &task);
  std::filesystem::remove(path);
  EXPECT_THAT(std::string(s.message()), ::testing::StartsWith(absl::StrCat(path, ":3:7: ")));

  s = ReadTextProto(path, &task);
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(s.message(), absl::StrCat(path, ": no such file"));
}

}  // namespace
}  // namespace uavfarm::base
