// Loading protobuf text format (specs, suites, gateway and synthetic configs) with errors a
// user can act on: InvalidArgument "FILE:LINE:COLUMN: message", lines and columns from 1, the
// first error the parser finds (later ones are usually its consequences), instead of
// protobuf's log output.
#ifndef UAVFARM_BASE_TEXTPROTO_H_
#define UAVFARM_BASE_TEXTPROTO_H_

#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "google/protobuf/message.h"

namespace uavfarm::base {

// Parses `text` into `*message`, replacing what it held. `file` names the text in the error
// (a path, or a description such as "built-in synthetic defaults").
absl::Status ParseTextProto(absl::string_view text, absl::string_view file,
                            google::protobuf::Message* message);

// Like ParseTextProto, but merges into `*message` as protobuf's text format does: fields the
// text sets replace singular fields and extend repeated ones, and the others keep their values.
// A field set to its default value in the text still overrides.
absl::Status MergeTextProto(absl::string_view text, absl::string_view file,
                            google::protobuf::Message* message);

// Reads the file at `path` (base::ReadFile's errors) and parses it, naming `path` in errors.
absl::Status ReadTextProto(const std::string& path, google::protobuf::Message* message);

}  // namespace uavfarm::base

#endif  // UAVFARM_BASE_TEXTPROTO_H_
