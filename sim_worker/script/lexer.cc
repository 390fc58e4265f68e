#include "sim_worker/script/lexer.h"

#include <algorithm>
#include <charconv>
#include <cstring>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "base/utf8.h"

namespace uavfarm::script {
namespace {

bool IsNameStart(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}
bool IsNameChar(char c) { return IsNameStart(c) || (c >= '0' && c <= '9'); }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }
bool IsHex(char c) {
  return IsDigit(c) || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
}
int HexValue(char c) {
  if (IsDigit(c)) return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return c - 'A' + 10;
}

// Decodes one UTF-8 sequence at s[i] for error messages; returns the code point (or the byte).
uint32_t DecodeUtf8At(absl::string_view s, size_t i, size_t* length) {
  unsigned char c = static_cast<unsigned char>(s[i]);
  int n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC0 ? 2 : 1;
  if (n == 1 || i + static_cast<size_t>(n) > s.size()) {
    *length = 1;
    return c;
  }
  uint32_t cp = c & (0xFF >> (n + 1));
  for (int k = 1; k < n; ++k) {
    unsigned char cc = static_cast<unsigned char>(s[i + static_cast<size_t>(k)]);
    if ((cc & 0xC0) != 0x80) {
      *length = 1;
      return c;
    }
    cp = (cp << 6) | (cc & 0x3F);
  }
  *length = static_cast<size_t>(n);
  return cp;
}

class Lexer {
 public:
  explicit Lexer(absl::string_view src) : src_(src) {}

  LexResult Run() {
    // A UTF-8 byte order mark opens the file, as Python allows; it is not part of line 1.
    if (absl::StartsWith(src_, "\xEF\xBB\xBF")) {
      pos_ = 3;
      line_start_ = 3;
    }
    if (const size_t nul = src_.find('\0'); nul != absl::string_view::npos) {
      return FailResult(ErrorType::kSyntaxError, "source code cannot contain null bytes",
                        LineOf(nul));
    }
    // Strings are UTF-8 throughout (what a script prints goes into results whose text fields
    // must be valid UTF-8), so source that is not is refused, as CPython refuses it.
    if (const size_t bad = base::FirstInvalidUtf8(src_); bad != absl::string_view::npos) {
      return FailResult(
          ErrorType::kSyntaxError,
          absl::StrFormat("(unicode error) 'utf-8' codec can't decode byte 0x%02x at offset %d",
                          static_cast<unsigned char>(src_[bad]), bad),
          LineOf(bad));
    }
    indents_.push_back(0);
    result_.tokens.reserve(src_.size() / 2 + 8);
    while (pos_ < src_.size()) {
      if (at_line_start_ && brackets_.empty()) {
        if (!HandleIndentation()) return std::move(result_);
        if (pos_ >= src_.size()) break;
      }
      char c = src_[pos_];
      if (c == ' ' || c == '\t' || c == '\f') {
        ++pos_;
        continue;
      }
      if (c == '#') {
        while (pos_ < src_.size() && src_[pos_] != '\n' && src_[pos_] != '\r') ++pos_;
        continue;
      }
      if (c == '\n' || c == '\r') {
        ConsumeNewline();
        if (brackets_.empty()) {
          if (line_has_tokens_) Emit(TokenKind::kNewline, "", line_ - 1, 0);
          line_has_tokens_ = false;
          at_line_start_ = true;
        }
        continue;
      }
      if (c == '\\') {
        ++pos_;
        if (pos_ >= src_.size()) {
          return FailResult(ErrorType::kSyntaxError, "unexpected EOF while parsing", line_);
        }
        if (src_[pos_] == '\n' || src_[pos_] == '\r') {
          ConsumeNewline();
          continue;
        }
        return FailResult(ErrorType::kSyntaxError,
                    "unexpected character after line continuation character", line_);
      }
      bool ok = true;
      if (IsNameStart(c)) {
        ok = LexNameOrString();
      } else if (IsDigit(c) || (c == '.' && pos_ + 1 < src_.size() && IsDigit(src_[pos_ + 1]))) {
        ok = LexNumber();
      } else if (c == '"' || c == '\'') {
        ok = LexString(pos_, "");
      } else if (static_cast<unsigned char>(c) >= 0x80) {
        size_t len = 0;
        uint32_t cp = DecodeUtf8At(src_, pos_, &len);
        std::string ch(src_.substr(pos_, len));
        return FailResult(ErrorType::kSyntaxError,
                    absl::StrFormat("invalid character '%s' (U+%04X)", ch, cp), line_);
      } else {
        ok = LexOperator();
      }
      if (!ok) return std::move(result_);
    }
    if (!brackets_.empty()) {
      std::vector<Token> tokens = std::move(result_.tokens);
      LexResult r = FailResult(
          ErrorType::kSyntaxError,
          absl::StrCat("'", std::string(1, brackets_.back().ch), "' was never closed"),
          brackets_.back().line);
      r.tokens = std::move(tokens);  // Parse() looks for an earlier error in them, as CPython.
      return r;
    }
    if (line_has_tokens_) Emit(TokenKind::kNewline, "", line_, 0);
    // CPython places the end of input on the file's last line, not on the empty one after a
    // final newline ("def f():\n" is an IndentationError on line 1).
    const int eof_line = !src_.empty() && src_.back() == '\n' && line_ > 1 ? line_ - 1 : line_;
    while (indents_.size() > 1) {
      indents_.pop_back();
      Emit(TokenKind::kDedent, "", eof_line, 0);
    }
    Emit(TokenKind::kEnd, "", eof_line, 0);
    return std::move(result_);
  }

 private:
  struct Bracket {
    char ch;
    int line = 0;
  };

  // Records the first error; helpers return false after it, Run() returns the result.
  bool Fail(ErrorType type, std::string message, int line) {
    if (result_.ok) {
      result_.ok = false;
      result_.error = ScriptError{type, std::move(message), line};
      result_.tokens.clear();
    }
    return false;
  }
  LexResult FailResult(ErrorType type, std::string message, int line) {
    Fail(type, std::move(message), line);
    return std::move(result_);
  }

  void Emit(TokenKind kind, std::string text, int line, int column) {
    Token t;
    t.kind = kind;
    t.line = line;
    t.column = column;
    if (kind == TokenKind::kOp) t.tag = PackOp(text);
    if (kind == TokenKind::kName) t.keyword = IsPythonKeyword(text);
    t.text = std::move(text);
    result_.tokens.push_back(std::move(t));
  }

  // 1-based line of the byte at `offset`.
  int LineOf(size_t offset) const {
    return 1 + static_cast<int>(std::count(src_.begin(), src_.begin() + offset, '\n'));
  }
  int Column() const { return static_cast<int>(pos_ - line_start_) + 1; }

  void ConsumeNewline() {
    if (src_[pos_] == '\r' && pos_ + 1 < src_.size() && src_[pos_ + 1] == '\n') ++pos_;
    ++pos_;
    ++line_;
    line_start_ = pos_;
  }

  // At the start of a logical line: measures indentation, skips blank and comment-only lines,
  // and emits INDENT/DEDENT.
  bool HandleIndentation() {
    while (true) {
      int col = 0;
      while (pos_ < src_.size()) {
        char c = src_[pos_];
        if (c == ' ') {
          ++col;
        } else if (c == '\t') {
          col = (col / 8 + 1) * 8;
        } else if (c == '\f') {
          col = 0;
        } else {
          break;
        }
        ++pos_;
      }
      if (pos_ >= src_.size()) return true;
      char c = src_[pos_];
      if (c == '#') {
        while (pos_ < src_.size() && src_[pos_] != '\n' && src_[pos_] != '\r') ++pos_;
        if (pos_ >= src_.size()) return true;
        c = src_[pos_];
      }
      if (c == '\n' || c == '\r') {
        ConsumeNewline();
        continue;
      }
      if (c == '\\' && pos_ + 1 < src_.size() &&
          (src_[pos_ + 1] == '\n' || src_[pos_ + 1] == '\r')) {
        // A continuation right at the indentation: the logical line goes on.
        ++pos_;
        ConsumeNewline();
        continue;
      }
      at_line_start_ = false;
      if (col > indents_.back()) {
        if (static_cast<int>(indents_.size()) > kMaxIndentDepth) {
          Fail(ErrorType::kIndentationError, "too many levels of indentation", line_);
          return false;
        }
        indents_.push_back(col);
        Emit(TokenKind::kIndent, "", line_, 1);
      } else {
        while (col < indents_.back()) {
          indents_.pop_back();
          Emit(TokenKind::kDedent, "", line_, 1);
        }
        if (col != indents_.back()) {
          Fail(ErrorType::kIndentationError,
               "unindent does not match any outer indentation level", line_);
          return false;
        }
      }
      return true;
    }
  }

  bool LexNameOrString() {
    size_t start = pos_;
    while (pos_ < src_.size() && IsNameChar(src_[pos_])) ++pos_;
    absl::string_view word = src_.substr(start, pos_ - start);
    if (pos_ < src_.size() && (src_[pos_] == '"' || src_[pos_] == '\'') && word.size() <= 2) {
      std::string prefix;
      bool valid = true;
      for (char ch : word) {
        char l = static_cast<char>(ch | 0x20);
        if ((l != 'r' && l != 'u' && l != 'f' && l != 'b') ||
            prefix.find(l) != std::string::npos) {
          valid = false;
        }
        prefix.push_back(l);
      }
      if (valid && !(prefix.size() == 2 && prefix.find('u') != std::string::npos)) {
        return LexString(start, prefix);
      }
    }
    line_has_tokens_ = true;
    Emit(TokenKind::kName, std::string(word), line_, static_cast<int>(start - line_start_) + 1);
    return true;
  }

  bool LexNumber() {
    size_t start = pos_;
    int column = Column();
    auto invalid = [&](const char* what) {
      Fail(ErrorType::kSyntaxError, what, line_);
      return false;
    };
    if (src_[pos_] == '0' && pos_ + 1 < src_.size() &&
        std::strchr("xXoObB", src_[pos_ + 1]) != nullptr && src_[pos_ + 1] != '\0') {
      char base_char = static_cast<char>(src_[pos_ + 1] | 0x20);
      int base = base_char == 'x' ? 16 : base_char == 'o' ? 8 : 2;
      pos_ += 2;
      uint64_t value = 0;
      int digits = 0;
      bool overflow = false;
      while (pos_ < src_.size()) {
        char c = src_[pos_];
        if (c == '_') {
          ++pos_;
          continue;
        }
        int d = 0;
        if (IsHex(c)) {
          d = HexValue(c);
        } else if (IsNameChar(c)) {
          d = 99;
        } else {
          break;
        }
        if (d >= base) return invalid("invalid digit in integer literal");
        if (value > (UINT64_MAX - static_cast<uint64_t>(d)) / static_cast<uint64_t>(base)) {
          overflow = true;
        }
        value = value * static_cast<uint64_t>(base) + static_cast<uint64_t>(d);
        ++digits;
        ++pos_;
      }
      if (digits == 0) return invalid("invalid integer literal");
      if (overflow || value > static_cast<uint64_t>(INT64_MAX)) {
        return invalid("integer literal too large (ints are 64-bit here)");
      }
      EmitNumber(TokenKind::kInt, static_cast<int64_t>(value), 0, column);
      return true;
    }
    std::string digits;
    bool is_float = false;
    auto eat_digits = [&]() {
      bool any = false;
      while (pos_ < src_.size() && (IsDigit(src_[pos_]) || src_[pos_] == '_')) {
        if (src_[pos_] != '_') {
          digits.push_back(src_[pos_]);
          any = true;
        }
        ++pos_;
      }
      return any;
    };
    eat_digits();
    if (pos_ < src_.size() && src_[pos_] == '.') {
      is_float = true;
      digits.push_back('.');
      ++pos_;
      eat_digits();
    }
    if (pos_ < src_.size() && (src_[pos_] == 'e' || src_[pos_] == 'E')) {
      size_t save = pos_;
      std::string save_digits = digits;
      digits.push_back('e');
      ++pos_;
      if (pos_ < src_.size() && (src_[pos_] == '+' || src_[pos_] == '-')) {
        digits.push_back(src_[pos_]);
        ++pos_;
      }
      if (!eat_digits()) {
        pos_ = save;
        digits = save_digits;
      } else {
        is_float = true;
      }
    }
    if (pos_ < src_.size() && (src_[pos_] == 'j' || src_[pos_] == 'J')) {
      return invalid("complex numbers are not supported");
    }
    if (pos_ < src_.size() && IsNameChar(src_[pos_])) return invalid("invalid decimal literal");
    if (is_float) {
      double d = 0;
      auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), d);
      if (ec == std::errc::result_out_of_range) {
        // from_chars reports overflow/underflow; Python gives inf or 0.0.
        d = digits.find("e-") != std::string::npos ? 0.0 : HUGE_VAL;
      } else if (ec != std::errc() || ptr != digits.data() + digits.size()) {
        return invalid("invalid decimal literal");
      }
      EmitNumber(TokenKind::kFloat, 0, d, column);
      return true;
    }
    if (digits.size() > 1 && digits[0] == '0' &&
        digits.find_first_not_of('0') != std::string::npos) {
      return invalid(
          "leading zeros in decimal integer literals are not permitted; use an 0o prefix for "
          "octal integers");
    }
    uint64_t value = 0;
    for (char c : digits) {
      uint64_t d = static_cast<uint64_t>(c - '0');
      if (value > (static_cast<uint64_t>(INT64_MAX) - d) / 10) {
        return invalid("integer literal too large (ints are 64-bit here)");
      }
      value = value * 10 + d;
    }
    (void)start;
    EmitNumber(TokenKind::kInt, static_cast<int64_t>(value), 0, column);
    return true;
  }

  void EmitNumber(TokenKind kind, int64_t i, double d, int column) {
    line_has_tokens_ = true;
    Emit(kind, "", line_, column);
    result_.tokens.back().int_value = i;
    result_.tokens.back().float_value = d;
  }

  // `start` is where the prefix (if any) begins; pos_ is at the opening quote.
  bool LexString(size_t start, const std::string& prefix) {
    int start_line = line_;
    int column = static_cast<int>(start - line_start_) + 1;
    if (prefix.find('b') != std::string::npos) {
      Fail(ErrorType::kSyntaxError, "bytes literals are not supported", line_);
      return false;
    }
    bool raw = prefix.find('r') != std::string::npos;
    bool fstring = prefix.find('f') != std::string::npos;
    char quote = src_[pos_];
    bool triple = pos_ + 2 < src_.size() && src_[pos_ + 1] == quote && src_[pos_ + 2] == quote;
    pos_ += triple ? 3 : 1;
    size_t body_start = pos_;
    int body_line = line_;
    while (true) {
      if (pos_ >= src_.size()) {
        Fail(ErrorType::kSyntaxError,
             absl::StrCat(triple ? "unterminated triple-quoted string literal"
                                 : "unterminated string literal",
                          " (detected at line ", line_, ")"),
             start_line);
        return false;
      }
      char c = src_[pos_];
      if (c == '\\') {
        if (pos_ + 1 < src_.size() && (src_[pos_ + 1] == '\n' || src_[pos_ + 1] == '\r')) {
          ++pos_;
          ConsumeNewline();
        } else {
          pos_ += 2;
        }
        continue;
      }
      if (c == '\n' || c == '\r') {
        if (!triple) {
          Fail(ErrorType::kSyntaxError,
               absl::StrCat("unterminated string literal (detected at line ", line_, ")"),
               start_line);
          return false;
        }
        ConsumeNewline();
        continue;
      }
      if (c == quote) {
        if (!triple) break;
        if (pos_ + 2 < src_.size() && src_[pos_ + 1] == quote && src_[pos_ + 2] == quote) break;
      }
      ++pos_;
    }
    absl::string_view body = src_.substr(body_start, pos_ - body_start);
    pos_ += triple ? 3 : 1;
    line_has_tokens_ = true;
    if (fstring) {
      Emit(TokenKind::kFString, std::string(body), start_line, column);
      result_.tokens.back().raw = raw;
      result_.tokens.back().body_line = body_line;
      return true;
    }
    std::string value;
    if (raw) {
      value = std::string(body);
    } else {
      std::string error;
      if (!DecodeEscapes(body, &value, &error)) {
        Fail(ErrorType::kSyntaxError, error, start_line);
        return false;
      }
    }
    Emit(TokenKind::kString, std::move(value), start_line, column);
    return true;
  }

  bool LexOperator() {
    int column = Column();
    char c0 = src_[pos_];
    char c1 = pos_ + 1 < src_.size() ? src_[pos_ + 1] : '\0';
    char c2 = pos_ + 2 < src_.size() ? src_[pos_ + 2] : '\0';
    size_t len = 1;
    if (c2 == '=' && c1 == c0 && (c0 == '*' || c0 == '/' || c0 == '<' || c0 == '>')) {
      len = 3;  // **= //= <<= >>=
    } else if (c0 == '.' && c1 == '.' && c2 == '.') {
      len = 3;
    } else if (c1 == '=' && std::strchr("=!<>+-*/%&|^:", c0) != nullptr) {
      len = 2;  // == != <= >= += -= *= /= %= &= |= ^= :=
    } else if ((c1 == c0 && (c0 == '*' || c0 == '/' || c0 == '<' || c0 == '>')) ||
               (c0 == '-' && c1 == '>')) {
      len = 2;  // ** // << >> ->
    }
    if (len > 1) {
      line_has_tokens_ = true;
      Emit(TokenKind::kOp, std::string(src_.substr(pos_, len)), line_, column);
      pos_ += len;
      return true;
    }
    char c = src_[pos_];
    if (std::strchr("+-*/%@&|^~<>()[]{},:.;=", c) == nullptr) {
      if (c == '!' || c == '$' || c == '?' || c == '`') {
        Fail(ErrorType::kSyntaxError, "invalid syntax", line_);
      } else {
        Fail(ErrorType::kSyntaxError,
             absl::StrFormat("invalid non-printable character U+%04X", static_cast<int>(c)), line_);
      }
      return false;
    }
    if (c == '(' || c == '[' || c == '{') {
      if (brackets_.size() >= 200) {
        Fail(ErrorType::kSyntaxError, "too many nested parentheses", line_);
        return false;
      }
      brackets_.push_back({c, line_});
    } else if (c == ')' || c == ']' || c == '}') {
      if (brackets_.empty()) {
        Fail(ErrorType::kSyntaxError, absl::StrCat("unmatched '", std::string(1, c), "'"),
             line_);
        return false;
      }
      char open = brackets_.back().ch;
      char expected = open == '(' ? ')' : open == '[' ? ']' : '}';
      if (c != expected) {
        Fail(ErrorType::kSyntaxError,
             absl::StrCat("closing parenthesis '", std::string(1, c),
                          "' does not match opening parenthesis '", std::string(1, open), "'",
                          brackets_.back().line != line_
                              ? absl::StrCat(" on line ", brackets_.back().line)
                              : ""),
             line_);
        return false;
      }
      brackets_.pop_back();
    }
    ++pos_;
    line_has_tokens_ = true;
    Emit(TokenKind::kOp, std::string(1, c), line_, column);
    return true;
  }

  absl::string_view src_;
  size_t pos_ = 0;
  size_t line_start_ = 0;
  int line_ = 1;
  bool at_line_start_ = true;
  bool line_has_tokens_ = false;
  std::vector<int> indents_;
  std::vector<Bracket> brackets_;
  LexResult result_;
};

}  // namespace

bool DecodeEscapes(absl::string_view body, std::string* out, std::string* error) {
  out->clear();
  out->reserve(body.size());
  for (size_t i = 0; i < body.size(); ++i) {
    char c = body[i];
    if (c != '\\' || i + 1 >= body.size()) {
      out->push_back(c);
      continue;
    }
    char e = body[++i];
    switch (e) {
      case '\n': break;
      case '\r':
        if (i + 1 < body.size() && body[i + 1] == '\n') ++i;
        break;
      case '\\': out->push_back('\\'); break;
      case '\'': out->push_back('\''); break;
      case '"': out->push_back('"'); break;
      case 'a': out->push_back('\a'); break;
      case 'b': out->push_back('\b'); break;
      case 'f': out->push_back('\f'); break;
      case 'n': out->push_back('\n'); break;
      case 'r': out->push_back('\r'); break;
      case 't': out->push_back('\t'); break;
      case 'v': out->push_back('\v'); break;
      case 'x':
      case 'u':
      case 'U': {
        int n = e == 'x' ? 2 : e == 'u' ? 4 : 8;
        uint32_t cp = 0;
        for (int k = 0; k < n; ++k) {
          if (i + 1 >= body.size() || !IsHex(body[i + 1])) {
            *error = absl::StrFormat("(unicode error) truncated \\%c escape", e);
            return false;
          }
          cp = cp * 16 + static_cast<uint32_t>(HexValue(body[++i]));
        }
        if (cp > 0x10FFFF) {
          *error = "(unicode error) illegal Unicode character";
          return false;
        }
        base::AppendUtf8(static_cast<char32_t>(cp), out);
        break;
      }
      case 'N':
        *error = "\\N{...} escapes are not supported";
        return false;
      default:
        if (e >= '0' && e <= '7') {
          uint32_t cp = static_cast<uint32_t>(e - '0');
          for (int k = 0; k < 2 && i + 1 < body.size() && body[i + 1] >= '0' &&
                          body[i + 1] <= '7';
               ++k) {
            cp = cp * 8 + static_cast<uint32_t>(body[++i] - '0');
          }
          base::AppendUtf8(static_cast<char32_t>(cp), out);
        } else {
          // Unknown escapes keep the backslash, as Python does.
          out->push_back('\\');
          out->push_back(e);
        }
    }
  }
  return true;
}

LexResult Tokenize(absl::string_view source) { return Lexer(source).Run(); }

bool IsPythonKeyword(absl::string_view w) {
  if (w.size() < 2 || w.size() > 8) return false;
  switch (w[0]) {
    case 'F': return w == "False";
    case 'N': return w == "None";
    case 'T': return w == "True";
    case 'a': return w == "and" || w == "as" || w == "assert" || w == "async" || w == "await";
    case 'b': return w == "break";
    case 'c': return w == "class" || w == "continue";
    case 'd': return w == "def" || w == "del";
    case 'e': return w == "elif" || w == "else" || w == "except";
    case 'f': return w == "finally" || w == "for" || w == "from";
    case 'g': return w == "global";
    case 'i': return w == "if" || w == "import" || w == "in" || w == "is";
    case 'l': return w == "lambda";
    case 'n': return w == "nonlocal" || w == "not";
    case 'o': return w == "or";
    case 'p': return w == "pass";
    case 'r': return w == "raise" || w == "return";
    case 't': return w == "try";
    case 'w': return w == "while" || w == "with";
    case 'y': return w == "yield";
    default: return false;
  }
}

}  // namespace uavfarm::script
