// Extraction of the script from an LLM reply.
//
// Rules, in order (docs/interpreter.md has examples):
//  1. Fenced blocks. Every ``` ... ``` pair is a block (as the published extract_python_code's
//     regex finds them, fences may sit anywhere, not only at line starts; an unterminated last
//     fence runs to the end). A block's info string is the word right after the opening fence.
//     Blocks tagged python/py/python3/py3 are used when there is at least one; otherwise the
//     untagged blocks. Blocks tagged with another language (bash, json, text, output, ...) are
//     never used. The chosen blocks, each with its info string removed and its common
//     indentation stripped, are joined with "\n" in reply order.
//  2. No usable fence: the whole reply when it parses as a script and has a code-like line
//     (rule 3) or a one-line compound statement ("while True: pass").
//  3. Otherwise the span from the first to the last code-like line (imports, assignments,
//     calls, def/for/if/while headers, `#` comments, indented lines), which drops prose before
//     and after the code; lines consisting only of a quote mark (the prompt's examples wrap
//     answers in "...") are dropped.
//     A line holding a NUL byte counts as code-like: it is kept, and the lexer reports it.
//  4. Nothing code-like: NotFound "no code found in reply".
// A UTF-8 byte order mark at the start of the reply is dropped first.
#ifndef UAVFARM_SIM_WORKER_SCRIPT_EXTRACT_H_
#define UAVFARM_SIM_WORKER_SCRIPT_EXTRACT_H_

#include <string>

#include "absl/strings/string_view.h"
#include <string_view>

#include "absl/status/statusor.h"

namespace uavfarm::script {

struct ExtractedCode {
  enum class Source { kFencedPython, kFencedUntagged, kWholeReply, kCodeLines };
  std::string code;
  Source source;
  int blocks = 0;  // Fenced blocks joined (0 for bare code).
};

absl::StatusOr<ExtractedCode> ExtractCode(absl::string_view reply);

}  // namespace uavfarm::script

#endif  // UAVFARM_SIM_WORKER_SCRIPT_EXTRACT_H_
