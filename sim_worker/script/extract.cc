#include "sim_worker/script/extract.h"

#include <algorithm>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "sim_worker/script/parser.h"

namespace uavfarm::script {
namespace {

struct FencedBlock {
  std::string info;  // Lower-cased language tag, "" when untagged.
  std::string body;
};

bool IsPythonTag(const std::string& tag) {
  return tag == "python" || tag == "py" || tag == "python3" || tag == "py3";
}

std::vector<FencedBlock> FindFencedBlocks(absl::string_view reply) {
  std::vector<FencedBlock> blocks;
  size_t pos = 0;
  while (true) {
    size_t open = reply.find("```", pos);
    if (open == absl::string_view::npos) break;
    size_t content = open + 3;
    while (content < reply.size() && reply[content] == '`') ++content;  // ```` fences
    size_t close = reply.find("```", content);
    absl::string_view inside = reply.substr(
        content, close == absl::string_view::npos ? absl::string_view::npos : close - content);
    FencedBlock b;
    // Info string: the rest of the opening line when it is a single word.
    size_t eol = inside.find('\n');
    absl::string_view first = inside.substr(0, eol);
    absl::string_view word = absl::StripAsciiWhitespace(first);
    bool is_tag = eol != absl::string_view::npos && !word.empty() &&
                  std::all_of(word.begin(), word.end(), [](char c) {
                    return absl::ascii_isalnum(static_cast<unsigned char>(c)) || c == '+' ||
                           c == '-' || c == '_' || c == '.';
                  });
    if (is_tag) {
      b.info = absl::AsciiStrToLower(word);
      inside.remove_prefix(eol + 1);
    } else if (eol != absl::string_view::npos && word.empty()) {
      inside.remove_prefix(eol + 1);
    }
    b.body = std::string(inside);
    blocks.push_back(std::move(b));
    if (close == absl::string_view::npos) break;
    pos = close + 3;
    while (pos < reply.size() && reply[pos] == '`') ++pos;
  }
  return blocks;
}

// Removes the indentation common to all non-blank lines.
std::string Dedent(absl::string_view text) {
  std::vector<absl::string_view> lines = absl::StrSplit(text, '\n');
  size_t common = std::string::npos;
  for (absl::string_view l : lines) {
    size_t n = l.find_first_not_of(" \t");
    if (n == absl::string_view::npos) continue;
    common = std::min(common, n);
  }
  if (common == std::string::npos || common == 0) return std::string(text);
  std::vector<std::string> out;
  for (absl::string_view l : lines) {
    out.emplace_back(l.size() >= common ? l.substr(common) : absl::StripLeadingAsciiWhitespace(l));
  }
  return absl::StrJoin(out, "\n");
}

bool StartsWithWord(absl::string_view s, absl::string_view word) {
  if (s.substr(0, word.size()) != word) return false;
  return s.size() == word.size() ||
         !(absl::ascii_isalnum(static_cast<unsigned char>(s[word.size()])) || s[word.size()] == '_');
}

// Opening minus closing brackets on a line, outside strings and comments.
int BracketBalance(absl::string_view line) {
  int balance = 0;
  char quote = 0;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quote != 0) {
      if (c == '\\') {
        ++i;
      } else if (c == quote) {
        quote = 0;
      }
      continue;
    }
    if (c == '#') break;
    if (c == '\'' || c == '"') quote = c;
    if (c == '(' || c == '[' || c == '{') ++balance;
    if (c == ')' || c == ']' || c == '}') --balance;
  }
  return balance;
}

// A line that reads as Python rather than prose.
bool IsCodeLike(absl::string_view raw) {
  // No prose holds a NUL byte: the line is kept, so that the lexer reports it with its line
  // number rather than the byte silently costing the script a line.
  if (raw.find('\0') != absl::string_view::npos) return true;
  absl::string_view s = absl::StripAsciiWhitespace(raw);
  if (s.empty()) return false;
  if (s[0] == '#') return true;
  for (absl::string_view kw : {"import", "from", "def", "for", "while", "if", "elif", "return",
                              "print", "pass", "break", "continue", "global", "class", "with",
                              "raise"}) {
    if (StartsWithWord(s, kw)) {
      // "For each corner, the drone ..." is prose: code headers end with ':' or contain '('/'='.
      // A header cut off inside its brackets ("for i in range(4") is code that does not parse.
      if (kw == "for" || kw == "if" || kw == "while" || kw == "elif" || kw == "class" ||
          kw == "with") {
        return s.back() == ':' || BracketBalance(s) > 0;
      }
      // "raise the drone 2 m" is prose; `raise`, `raise ValueError(...)` are code.
      if (kw == "raise") {
        return s == "raise" || (s.size() > 6 && absl::ascii_isupper(static_cast<unsigned char>(s[6])));
      }
      if (kw == "from") return s.find(" import ") != absl::string_view::npos;
      if (kw == "import") return s.find(' ') == 6 && s.find_first_of(".,:;!?") == absl::string_view::npos
                                     ? true
                                     : s.find(" as ") != absl::string_view::npos;
      if (kw == "print") return s.size() > 5 && s[5] == '(';
      return true;
    }
  }
  if (s == "else:" || s == "try:" || s == "finally:") return true;
  if (s == "@staticmethod" || s == "@classmethod" || s == "@property") return true;
  if (StartsWithWord(s, "except") && s.back() == ':') return true;
  // identifier[.attr|[index]]* followed by '=' / augmented op / '('.
  size_t i = 0;
  if (!(absl::ascii_isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  while (i < s.size() && (absl::ascii_isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_' ||
                          s[i] == '.' || s[i] == ',' || s[i] == ' ' || s[i] == '[' || s[i] == ']')) {
    if (s[i] == ' ' && i + 1 < s.size() && absl::ascii_isalpha(static_cast<unsigned char>(s[i + 1])) &&
        i > 0 && s[i - 1] != ',') {
      return false;  // "word word": prose.
    }
    ++i;
  }
  if (i >= s.size()) return false;
  absl::string_view rest = s.substr(i);
  // A call, complete or cut off inside its brackets (`aw.fly_to([5, 0` at the end of a reply).
  if (rest[0] == '(') return s.back() == ')' || s.back() == ',' || s.back() == '(' ||
                             s.find('#') != absl::string_view::npos || BracketBalance(s) > 0;
  if (rest[0] == '=' && (rest.size() == 1 || rest[1] != '=')) return true;
  for (absl::string_view op : {"+=", "-=", "*=", "/=", "//=", "%=", "**="}) {
    if (rest.substr(0, op.size()) == op) return true;
  }
  return false;
}

// A compound statement with its body on the same line ("while True: pass"). Only asked of a
// reply that parses as a whole, so prose of the form "If so: ..." cannot get this far.
bool IsOneLineCompound(absl::string_view raw) {
  absl::string_view s = absl::StripAsciiWhitespace(raw);
  for (absl::string_view kw : {"for", "while", "if", "with", "def", "class", "try"}) {
    if (!StartsWithWord(s, kw)) continue;
    const size_t colon = s.find(':');
    return colon != absl::string_view::npos && colon + 1 < s.size() &&
           !absl::StripAsciiWhitespace(s.substr(colon + 1)).empty();
  }
  return false;
}

}  // namespace

absl::StatusOr<ExtractedCode> ExtractCode(absl::string_view reply) {
  // A byte order mark (editors and some servers put one first) is not part of the reply.
  absl::ConsumePrefix(&reply, "\xEF\xBB\xBF");
  std::vector<FencedBlock> blocks = FindFencedBlocks(reply);
  for (bool python_only : {true, false}) {
    std::vector<std::string> chosen;
    for (const FencedBlock& b : blocks) {
      if (python_only ? IsPythonTag(b.info) : b.info.empty()) chosen.push_back(Dedent(b.body));
    }
    bool any_code = std::any_of(chosen.begin(), chosen.end(), [](const std::string& c) {
      return !absl::StripAsciiWhitespace(c).empty();
    });
    if (any_code) {
      ExtractedCode out;
      out.code = absl::StrJoin(chosen, "\n");
      out.source = python_only ? ExtractedCode::Source::kFencedPython
                               : ExtractedCode::Source::kFencedUntagged;
      out.blocks = static_cast<int>(chosen.size());
      return out;
    }
  }
  // A reply whose only fences are tagged with other languages falls through to bare code
  // outside them.
  std::string bare(reply);
  if (!blocks.empty()) {
    size_t first = bare.find("```");
    bare = bare.substr(0, first);
  }
  if (!absl::StripAsciiWhitespace(bare).empty() && Parse(bare).ok) {
    bool has_code_line = false;
    for (absl::string_view l : absl::StrSplit(bare, '\n')) {
      has_code_line = has_code_line || IsCodeLike(l) || IsOneLineCompound(l);
    }
    if (has_code_line) {
      ExtractedCode out;
      out.code = bare;
      out.source = ExtractedCode::Source::kWholeReply;
      return out;
    }
  }
  std::vector<absl::string_view> lines = absl::StrSplit(bare, '\n');
  int first = -1, last = -1;
  for (int i = 0; i < static_cast<int>(lines.size()); ++i) {
    if (IsCodeLike(lines[static_cast<size_t>(i)])) {
      if (first < 0) first = i;
      last = i;
    }
  }
  if (first < 0) return absl::NotFoundError("no code found in reply");
  // Lines inside brackets the span leaves open belong to it: the rest of a bracketed list split
  // over lines, or of a reply cut off inside one (which must then fail to parse, not drop it).
  int balance = 0;
  for (int i = first; i <= last; ++i) balance += BracketBalance(lines[static_cast<size_t>(i)]);
  while (balance > 0 && last + 1 < static_cast<int>(lines.size())) {
    ++last;
    balance += BracketBalance(lines[static_cast<size_t>(last)]);
  }
  // Indented continuation lines right after the last code-like line belong to it.
  while (last + 1 < static_cast<int>(lines.size())) {
    absl::string_view next = lines[static_cast<size_t>(last + 1)];
    if (!next.empty() && (next[0] == ' ' || next[0] == '\t') &&
        !absl::StripAsciiWhitespace(next).empty()) {
      ++last;
    } else {
      break;
    }
  }
  std::vector<absl::string_view> kept;
  for (int i = first; i <= last; ++i) {
    absl::string_view t = absl::StripAsciiWhitespace(lines[static_cast<size_t>(i)]);
    if (t == "\"" || t == "'" || t == "\"\"\"" || t == "'''") continue;
    kept.push_back(lines[static_cast<size_t>(i)]);
  }
  ExtractedCode out;
  out.code = Dedent(absl::StrJoin(kept, "\n"));
  out.source = ExtractedCode::Source::kCodeLines;
  return out;
}

}  // namespace uavfarm::script
