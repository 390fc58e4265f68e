// Whole-file reads and atomic whole-file writes, the two ways the farm touches files it does not
// stream: specs, suites, configs, prompts and secrets are read whole; reports, suites, figures
// and port files are written whole, so a reader sees either the old file or the new one.
//
// Errors name the path and the operating system's reason, and carry the absl code that the
// errno maps to (absl::ErrnoToStatusCode): NotFound for a missing file, PermissionDenied for
// one that may not be opened, and so on.
#ifndef UAVFARM_BASE_FILE_H_
#define UAVFARM_BASE_FILE_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace uavfarm::base {

// The bytes of the file at `path`, unchanged (no newline translation). A missing file is
// NotFound "PATH: no such file"; a file that may not be opened is "PATH: cannot open: REASON",
// and one that cannot be read (a directory, an I/O error) "PATH: cannot read: REASON".
absl::StatusOr<std::string> ReadFile(const std::string& path);

// Replaces the file at `path` with `contents`, all or nothing. The bytes go to a temporary file
// in the same directory (so the rename cannot cross a file system), are flushed and fsync'ed,
// and the temporary file is renamed over `path`. On any failure `path` is left as it was (absent
// or with its old contents), the temporary file is removed, and the error names `path` and the
// reason. The new file has mode 0666 less the umask, like any file the process creates.
//
// The directory is not fsync'ed: after a crash `path` holds the old or the new contents, never
// a mix, but a rename just done may be lost.
absl::Status WriteFileAtomically(const std::string& path, absl::string_view contents);

}  // namespace uavfarm::base

#endif  // UAVFARM_BASE_FILE_H_
