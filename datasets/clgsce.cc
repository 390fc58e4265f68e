#include "datasets/clgsce.h"

#include <cmath>
#include <filesystem>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "base/file.h"
#include "datasets/suite_io.h"

namespace uavfarm::datasets {
namespace {

// Splits on '\n' and drops one trailing '\r' per line, so CRLF and LF files read the same;
// a UTF-8 byte order mark before the first line is not part of it.
std::vector<absl::string_view> SplitLines(absl::string_view text) {
  absl::ConsumePrefix(&text, "\xEF\xBB\xBF");
  std::vector<absl::string_view> lines = absl::StrSplit(text, '\n');
  for (absl::string_view& line : lines) {
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  }
  // A final newline leaves one empty piece that is not a line.
  if (!lines.empty() && lines.back().empty()) lines.pop_back();
  return lines;
}

absl::Status LineError(absl::string_view file, size_t line, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat(file, ":", line, ": ", what));
}

}  // namespace

absl::StatusOr<std::vector<std::string>> ParseTaskLines(absl::string_view text,
                                                        absl::string_view file) {
  if (absl::Status s = CheckUtf8Text(text, file); !s.ok()) return s;
  std::vector<absl::string_view> lines = SplitLines(text);
  while (!lines.empty() && absl::StripAsciiWhitespace(lines.back()).empty()) lines.pop_back();
  if (lines.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(file, ": empty file; expected one task description per line"));
  }
  std::vector<std::string> tasks;
  tasks.reserve(lines.size());
  for (size_t i = 0; i < lines.size(); ++i) {
    absl::string_view task = absl::StripAsciiWhitespace(lines[i]);
    if (task.empty()) {
      return LineError(file, i + 1, "blank line between tasks; expected a task description");
    }
    tasks.emplace_back(task);
  }
  return tasks;
}

absl::StatusOr<std::vector<std::vector<v1::Action>>> ParseGroundTruth(absl::string_view text,
                                                                      absl::string_view file) {
  std::vector<absl::string_view> lines = SplitLines(text);
  std::vector<std::vector<v1::Action>> tasks;
  std::vector<v1::Action> current;
  bool open = false;  // True while rows have been read since the last separator.
  size_t last_row_line = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    const size_t line_no = i + 1;
    std::vector<absl::string_view> cols =
        absl::StrSplit(lines[i], absl::ByAnyChar(" \t"), absl::SkipEmpty());
    if (cols.empty()) continue;  // Blank lines carry nothing in this format.
    if (cols.size() != 5) {
      return LineError(file, line_no,
                       absl::StrFormat("expected 5 columns (`1 dx dy dz dyaw` or the separator "
                                       "`2 2 2 2 2`), found %d",
                                       cols.size()));
    }
    double v[5];
    for (int c = 0; c < 5; ++c) {
      if (!absl::SimpleAtod(cols[c], &v[c]) || !std::isfinite(v[c])) {
        return LineError(file, line_no,
                         absl::StrFormat("column %d: '%s' is not a finite number", c + 1,
                                         std::string(cols[c])));
      }
    }
    if (cols[0] == "2") {
      if (!(v[1] == 2 && v[2] == 2 && v[3] == 2 && v[4] == 2)) {
        return LineError(file, line_no, "a row starting with 2 must be the separator `2 2 2 2 2`");
      }
      if (!open) {
        return LineError(file, line_no, "separator closes a task with no action rows");
      }
      tasks.push_back(std::move(current));
      current.clear();
      open = false;
      continue;
    }
    if (cols[0] != "1") {
      return LineError(file, line_no,
                       absl::StrCat("first column is '", cols[0],
                                    "'; expected 1 (an action row) or 2 (the separator)"));
    }
    v1::Action action;
    action.set_dx(v[1]);
    action.set_dy(v[2]);
    action.set_dz(v[3]);
    action.set_dyaw(v[4]);
    current.push_back(action);
    open = true;
    last_row_line = line_no;
  }
  if (open) {
    return LineError(file, last_row_line,
                     "task not closed: expected the separator `2 2 2 2 2` after its last row");
  }
  if (tasks.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(file, ": empty file; expected rows `1 dx dy dz dyaw` and separators"));
  }
  return tasks;
}

v1::Complexity ClgsceAdvancedComplexity(int number) {
  // From PAPER_NOTES: inferred from Table I's counts and average steps.
  switch (number) {
    case 1: case 11: case 12:
      return v1::COMPLEXITY_LOW;
    case 2: case 3: case 4: case 5: case 6: case 13: case 14: case 15: case 17:
      return v1::COMPLEXITY_MEDIUM;
    case 9: case 10: case 19: case 20:
      return v1::COMPLEXITY_HIGH;
    case 7: case 8: case 16: case 18:
      return v1::COMPLEXITY_VERY_HIGH;
    default:
      return v1::COMPLEXITY_UNSPECIFIED;
  }
}

absl::StatusOr<v1::Suite> LoadClgsceSuite(const std::string& directory, const std::string& set) {
  bool known = false;
  for (absl::string_view s : kClgsceSets) known |= (s == set);
  if (!known) {
    return absl::InvalidArgumentError(
        absl::StrCat("unknown CLGSCE set '", set, "'; expected basic or advanced"));
  }
  std::error_code ec;
  if (!std::filesystem::is_directory(directory, ec)) {
    return absl::NotFoundError(
        absl::StrCat(directory, ": not a directory; expected a CLGSCE layout with task_sets/ "
                                "and ground_truth/"));
  }
  const std::string task_path = absl::StrCat(directory, "/task_sets/", set, ".txt");
  const std::string gt_path = absl::StrCat(directory, "/ground_truth/", set, ".txt");
  absl::StatusOr<std::string> task_text = base::ReadFile(task_path);
  if (!task_text.ok()) return task_text.status();
  absl::StatusOr<std::string> gt_text = base::ReadFile(gt_path);
  if (!gt_text.ok()) return gt_text.status();

  absl::StatusOr<std::vector<std::string>> texts = ParseTaskLines(*task_text, task_path);
  if (!texts.ok()) return texts.status();
  absl::StatusOr<std::vector<std::vector<v1::Action>>> truths =
      ParseGroundTruth(*gt_text, gt_path);
  if (!truths.ok()) return truths.status();
  if (texts->size() != truths->size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s has %d tasks but %s has %d ground-truth blocks; expected the same count", task_path,
        texts->size(), gt_path, truths->size()));
  }

  // The lines as Python's readlines() returns them in text mode (universal newlines).
  std::vector<std::string> python_lines;
  {
    const std::string text = absl::StrReplaceAll(*task_text, {{"\r\n", "\n"}, {"\r", "\n"}});
    size_t start = 0;
    while (start < text.size()) {
      size_t end = text.find('\n', start);
      end = end == std::string::npos ? text.size() : end + 1;
      python_lines.push_back(text.substr(start, end - start));
      start = end;
    }
  }

  v1::Suite suite;
  suite.set_name(absl::StrCat("clgsce/", set));
  suite.set_source(absl::StrCat(directory, " (", set, ")"));
  suite.set_license("Apache-2.0 (CLGSCE authors)");
  for (size_t i = 0; i < texts->size(); ++i) {
    const int number = static_cast<int>(i) + 1;
    v1::Task* task = suite.add_tasks();
    task->set_id(absl::StrCat(set, "/", number));
    task->set_text((*texts)[i]);
    if (i < python_lines.size() && python_lines[i] != absl::StrCat((*texts)[i], "\n")) {
      (*task->mutable_labels())[kClgscePublishedLineLabel] = python_lines[i];
    }
    for (const v1::Action& a : (*truths)[i]) *task->add_ground_truth() = a;
    if (set == "advanced") task->set_complexity(ClgsceAdvancedComplexity(number));
    // The published runner resets the vehicle to [0, 0, -10] facing north before every task.
    task->mutable_start()->set_z(-10);
    task->set_start_airborne(true);
  }
  return suite;
}

std::string FormatGroundTruth(const std::vector<std::vector<v1::Action>>& tasks) {
  std::string out;
  for (const auto& task : tasks) {
    for (const v1::Action& a : task) {
      absl::StrAppend(&out, "1 ", a.dx(), " ", a.dy(), " ", a.dz(), " ", a.dyaw(), "\n");
    }
    absl::StrAppend(&out, "2 2 2 2 2\n");
  }
  return out;
}

}  // namespace uavfarm::datasets
