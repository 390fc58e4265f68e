#include "base/textproto.h"

#include <climits>

#include "absl/strings/str_cat.h"
#include "base/file.h"
#include "google/protobuf/io/tokenizer.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "google/protobuf/text_format.h"

namespace uavfarm::base {
namespace {

// Keeps the parser's first error as `FILE:LINE:COLUMN: message` (the parser counts from 0).
class FirstError : public google::protobuf::io::ErrorCollector {
 public:
  explicit FirstError(absl::string_view file) : file_(file) {}
  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    if (first_.empty()) first_ = absl::StrCat(file_, ":", line + 1, ":", column + 1, ": ", message);
  }
  void AddWarning(int, google::protobuf::io::ColumnNumber, const std::string&) override {}

  absl::Status ToStatus(const google::protobuf::Message& message) const {
    if (!first_.empty()) return absl::InvalidArgumentError(first_);
    return absl::InvalidArgumentError(
        absl::StrCat(file_, ": not a ", message.GetDescriptor()->full_name()));
  }

 private:
  const absl::string_view file_;
  std::string first_;
};

absl::Status Load(absl::string_view text, absl::string_view file, bool merge,
                  google::protobuf::Message* message) {
  google::protobuf::TextFormat::Parser parser;
  FirstError errors(file);
  parser.RecordErrorsTo(&errors);
  // ArrayInputStream takes an int size; texts beyond 2 GiB are not configs.
  if (text.size() > static_cast<size_t>(INT_MAX)) {
    return absl::InvalidArgumentError(absl::StrCat(file, ": too large for text format"));
  }
  google::protobuf::io::ArrayInputStream input(text.data(), static_cast<int>(text.size()));
  const bool ok = merge ? parser.Merge(&input, message) : parser.Parse(&input, message);
  return ok ? absl::OkStatus() : errors.ToStatus(*message);
}

}  // namespace

absl::Status ParseTextProto(absl::string_view text, absl::string_view file,
                            google::protobuf::Message* message) {
  return Load(text, file, /*merge=*/false, message);
}

absl::Status MergeTextProto(absl::string_view text, absl::string_view file,
                            google::protobuf::Message* message) {
  return Load(text, file, /*merge=*/true, message);
}

absl::Status ReadTextProto(const std::string& path, google::protobuf::Message* message) {
  absl::StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) return text.status();
  return ParseTextProto(*text, path, message);
}

}  // namespace uavfarm::base
