// Reading and writing suites in the project's native format and from a SuiteRef.
//
// The native format is the text format of the uavfarm.v1.Suite message, so a suite file can be
// read, diffed and edited by hand. Reading validates what a loaded suite must satisfy (a name,
// unique non-empty task ids, non-empty text, finite ground-truth numbers) and reports the first
// problem with the file and the task it is in.
#ifndef UAVFARM_DATASETS_SUITE_IO_H_
#define UAVFARM_DATASETS_SUITE_IO_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "uavfarm/v1/task.pb.h"

namespace uavfarm::datasets {

// Parses a native suite from text; `file` names the source in error messages.
absl::StatusOr<v1::Suite> ParseNativeSuite(const std::string& text, const std::string& file);

// Reads a native suite file.
absl::StatusOr<v1::Suite> ReadNativeSuite(const std::string& path);

// Writes a suite as text format, atomically (temporary file, then rename).
absl::Status WriteNativeSuite(const v1::Suite& suite, const std::string& path);

// Checks the invariants every suite must hold; the error names the suite and task.
absl::Status ValidateSuite(const v1::Suite& suite);

// Loads whatever a SuiteRef points at.
absl::StatusOr<v1::Suite> LoadSuite(const v1::SuiteRef& ref);

// Task files are UTF-8 text (task texts travel in protobuf strings, which must be UTF-8; one
// byte that is not would make every episode of the task unreadable). InvalidArgument
// "FILE:LINE: byte 0xFF at offset N (column C) is not UTF-8 ..." names the first bad byte;
// offsets and columns count bytes from 1.
absl::Status CheckUtf8Text(absl::string_view text, absl::string_view file);

}  // namespace uavfarm::datasets

#endif  // UAVFARM_DATASETS_SUITE_IO_H_
