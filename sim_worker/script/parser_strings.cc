// The parser's string literals: adjacent-literal concatenation and f-strings (their literal
// parts, replacement fields parsed as sub-expressions, conversions and format specs).
#include <utility>

#include "absl/strings/str_cat.h"
#include "sim_worker/script/lexer.h"
#include "sim_worker/script/parser_internal.h"

namespace uavfarm::script::internal {

// Adjacent string literals concatenate; any f-string among them makes the whole an f-string.
ExprPtr Parser::ParseStrings() {
  int line = Line();
  bool any_f = false;
  size_t count = 0;
  while (Peek(count).kind == TokenKind::kString || Peek(count).kind == TokenKind::kFString) {
    if (Peek(count).kind == TokenKind::kFString) any_f = true;
    ++count;
  }
  if (!any_f) {
    std::string s;
    for (size_t i = 0; i < count; ++i) s += Advance().text;
    return Finish(std::make_unique<ConstExpr>(line, Value::Str(std::move(s))));
  }
  auto f = std::make_unique<FStringExpr>(line);
  for (size_t i = 0; i < count; ++i) {
    const Token& t = Advance();
    if (t.kind == TokenKind::kString) {
      FStringExpr::Part p;
      p.literal = t.text;
      f->parts.push_back(std::move(p));
    } else if (!ParseFStringBody(t.text, t.raw, t.body_line, f.get())) {
      return nullptr;
    }
  }
  return Finish(std::move(f));
}

bool Parser::AddLiteral(absl::string_view raw_text, bool raw, int line, FStringExpr* out) {
  if (raw_text.empty()) return true;
  FStringExpr::Part p;
  if (raw) {
    p.literal = std::string(raw_text);
  } else {
    std::string error;
    if (!DecodeEscapes(raw_text, &p.literal, &error)) {
      Fail(error, line);
      return false;
    }
  }
  out->parts.push_back(std::move(p));
  return true;
}

// Splits an f-string body into literal text and {expr!conv:spec} fields.
// Long (~145 lines) on purpose: one left-to-right scan whose position and bracket/quote state
// the field, conversion and nested-spec steps all advance; split up, they would pass that state
// back and forth.
bool Parser::ParseFStringBody(absl::string_view body, bool raw, int body_line, FStringExpr* out) {
  NestingGuard guard(this);
  if (!guard.ok()) {
    FailNesting();
    return false;
  }
  std::string literal;
  size_t i = 0;
  auto line_at = [&](size_t offset) {
    return body_line + static_cast<int>(std::count(body.begin(), body.begin() +
                                                   static_cast<std::ptrdiff_t>(offset), '\n'));
  };
  while (i < body.size()) {
    char c = body[i];
    if (c == '{' && i + 1 < body.size() && body[i + 1] == '{') {
      literal.push_back('{');
      i += 2;
      continue;
    }
    if (c == '}') {
      if (i + 1 < body.size() && body[i + 1] == '}') {
        literal.push_back('}');
        i += 2;
        continue;
      }
      Fail("f-string: single '}' is not allowed", line_at(i));
      return false;
    }
    if (c != '{') {
      literal.push_back(c);
      ++i;
      continue;
    }
    if (!AddLiteral(literal, raw, line_at(i), out)) return false;
    literal.clear();
    int field_line = line_at(i);
    // Find the end of the expression: top-level '}', '!' (not '!='), ':' or '=' (debug).
    size_t start = ++i;
    int depth = 0;
    char quote = 0;
    size_t end = absl::string_view::npos;
    bool debug = false;
    for (; i < body.size(); ++i) {
      char ch = body[i];
      if (quote != 0) {
        if (ch == quote) quote = 0;
        continue;
      }
      if (ch == '\'' || ch == '"') {
        quote = ch;
      } else if (ch == '(' || ch == '[' || ch == '{') {
        ++depth;
      } else if (ch == ')' || ch == ']' || ch == '}') {
        if (depth == 0) {
          if (ch == '}') {
            end = i;
            break;
          }
          Fail(absl::StrCat("f-string: unmatched '", std::string(1, ch), "'"), field_line);
          return false;
        }
        --depth;
      } else if (depth == 0 && ch == '!' && i + 1 < body.size() && body[i + 1] != '=') {
        end = i;
        break;
      } else if (depth == 0 && ch == ':') {
        end = i;
        break;
      } else if (depth == 0 && ch == '=' && i + 1 < body.size() &&
                 (body[i + 1] == '}' || body[i + 1] == '!' || body[i + 1] == ':') &&
                 i > start && absl::string_view("=!<>").find(body[i - 1]) ==
                                  absl::string_view::npos) {
        debug = true;
        end = i;
        break;
      }
    }
    if (end == absl::string_view::npos) {
      Fail(quote != 0 ? "f-string: unterminated string" : "f-string: expecting '}'",
           field_line);
      return false;
    }
    absl::string_view expr_text = body.substr(start, end - start);
    if (expr_text.find_first_not_of(" \t\r\n") == absl::string_view::npos) {
      Fail("f-string: empty expression not allowed", field_line);
      return false;
    }
    if (expr_text.find('\\') != absl::string_view::npos) {
      Fail("f-string expression part cannot include a backslash", field_line);
      return false;
    }
    if (expr_text.find('#') != absl::string_view::npos) {
      Fail("f-string expression part cannot include '#'", field_line);
      return false;
    }
    FStringExpr::Part part;
    part.expr = ParseSubExpression(expr_text, line_at(start));
    if (!part.expr) return false;
    i = end;
    if (debug) {
      part.debug_text = absl::StrCat(expr_text, "=");
      ++i;
    }
    if (i < body.size() && body[i] == '!') {
      if (i + 1 >= body.size() || absl::string_view("rsa").find(body[i + 1]) ==
                                      absl::string_view::npos) {
        Fail("f-string: invalid conversion character: expected 's', 'r', or 'a'", field_line);
        return false;
      }
      part.conversion = body[i + 1];
      i += 2;
    }
    if (i < body.size() && body[i] == ':') {
      // The spec runs to the matching '}' and may hold nested {fields}.
      size_t spec_start = ++i;
      int spec_depth = 0;
      for (; i < body.size(); ++i) {
        if (body[i] == '{') ++spec_depth;
        if (body[i] == '}') {
          if (spec_depth == 0) break;
          --spec_depth;
        }
      }
      if (i >= body.size()) {
        Fail("f-string: expecting '}'", field_line);
        return false;
      }
      part.spec = std::make_unique<FStringExpr>(field_line);
      if (!ParseFStringBody(body.substr(spec_start, i - spec_start), raw, line_at(spec_start),
                            part.spec.get())) {
        return false;
      }
      part.spec->depth = ComputeHeight(*part.spec);
    }
    if (i >= body.size() || body[i] != '}') {
      Fail("f-string: expecting '}'", field_line);
      return false;
    }
    ++i;
    if (debug && part.conversion == 0 && !part.spec) part.conversion = 'r';
    out->parts.push_back(std::move(part));
  }
  return AddLiteral(literal, raw, line_at(body.size()), out);
}

ExprPtr Parser::ParseSubExpression(absl::string_view text, int line) {
  std::string wrapped = absl::StrCat("(", text, ")");
  LexResult lexed = Tokenize(wrapped);
  if (!lexed.ok) {
    return Fail(absl::StrCat("f-string: ", lexed.error.message), line + lexed.error.line - 1);
  }
  Parser sub(std::move(lexed.tokens), line - 1, nesting_);
  sub.function_depth_ = function_depth_;
  ExprPtr e = sub.ParseStandaloneExpr();
  if (!e) {
    ScriptError err = sub.error();
    if (err.message.rfind("f-string", 0) != 0) {
      err.message = absl::StrCat("f-string: ", err.message);
    }
    return Fail(err.message, err.line, err.type);
  }
  return e;
}

}  // namespace uavfarm::script::internal
