// Internal to the parser: the recursive-descent Parser that parser.cc (entry point, tree heights),
// parser_statements.cc, parser_expressions.cc and parser_strings.cc implement together. Not part
// of the library's public API.
#ifndef UAVFARM_SIM_WORKER_SCRIPT_PARSER_INTERNAL_H_
#define UAVFARM_SIM_WORKER_SCRIPT_PARSER_INTERNAL_H_

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "sim_worker/script/ast.h"
#include "sim_worker/script/errors.h"
#include "sim_worker/script/lexer.h"
#include "sim_worker/script/parser.h"

namespace uavfarm::script::internal {

// Height of a node from its children's heights (children are already finished).
int ComputeHeight(const Expr& e);

class Parser {
 public:
  Parser(std::vector<Token> tokens, int line_offset, int nesting)
      : tokens_(std::move(tokens)), line_offset_(line_offset), nesting_(nesting) {
    for (auto& t : tokens_) t.line += line_offset_;
  }

  bool ParseFile(Program* program) {
    while (!At(TokenKind::kEnd)) {
      if (!ParseStatement(&program->body)) return false;
    }
    return true;
  }

  // For f-string replacement fields: the tokens of "(expr)".
  ExprPtr ParseStandaloneExpr() {
    ExprPtr e = ParseTestListStarExpr();
    if (!e) return nullptr;
    if (At(TokenKind::kNewline)) Advance();
    if (!At(TokenKind::kEnd)) return Fail("f-string: invalid syntax");
    return e;
  }

  const ScriptError& error() const { return error_; }

 private:
  // ---- token helpers ----
  const Token& Peek(size_t ahead = 0) const {
    size_t i = std::min(pos_ + ahead, tokens_.size() - 1);
    return tokens_[i];
  }
  bool At(TokenKind k) const { return Peek().kind == k; }
  bool AtOp(const char* op, size_t ahead = 0) const {
    const Token& t = Peek(ahead);
    return t.kind == TokenKind::kOp && t.tag == PackOp(op);
  }
  bool AtKeyword(absl::string_view kw, size_t ahead = 0) const {
    const Token& t = Peek(ahead);
    return t.kind == TokenKind::kName && t.keyword && t.text == kw;
  }
  const Token& Advance() {
    const Token& t = tokens_[pos_];
    if (pos_ + 1 < tokens_.size()) ++pos_;
    return t;
  }
  bool AcceptOp(const char* op) {
    if (!AtOp(op)) return false;
    Advance();
    return true;
  }
  bool AcceptKeyword(absl::string_view kw) {
    if (!AtKeyword(kw)) return false;
    Advance();
    return true;
  }
  int Line() const { return Peek().line; }

  std::nullptr_t Fail(std::string message, int line = 0,
                      ErrorType type = ErrorType::kSyntaxError) {
    if (!failed_) {
      failed_ = true;
      error_ = ScriptError{type, std::move(message), line > 0 ? line : Line()};
    }
    return nullptr;
  }
  // Generic "invalid syntax" at the current token, with a hint for common slips.
  std::nullptr_t FailHere() {
    const Token& t = Peek();
    if (t.kind == TokenKind::kIndent) {
      return Fail("unexpected indent", t.line, ErrorType::kIndentationError);
    }
    if (t.kind == TokenKind::kEnd || t.kind == TokenKind::kDedent) {
      return Fail("unexpected EOF while parsing", t.line);
    }
    return Fail("invalid syntax", t.line);
  }
  bool ExpectOp(const char* op) {
    if (AcceptOp(op)) return true;
    if (std::strcmp(op, ":") == 0) {
      Fail("expected ':'");
    } else {
      FailHere();
    }
    return false;
  }

  ExprPtr Finish(ExprPtr e) {
    if (!e) return nullptr;
    e->depth = ComputeHeight(*e);
    if (e->depth > kMaxExprDepth) {
      return Fail(absl::StrCat("expression is nested too deeply (more than ", kMaxExprDepth,
                               " levels)"),
                  e->line);
    }
    return e;
  }

  // Bounds parser recursion (brackets, unary chains, lambdas, nested f-strings).
  class NestingGuard {
   public:
    explicit NestingGuard(Parser* p) : p_(p) { ++p_->nesting_; }
    ~NestingGuard() { --p_->nesting_; }
    bool ok() const { return p_->nesting_ <= kMaxParseNesting; }

   private:
    Parser* p_;
  };
  std::nullptr_t FailNesting() { return Fail("too many nested parentheses"); }

  static bool IsKeyword(const Token& t) { return t.kind == TokenKind::kName && t.keyword; }

  // ---- statements (parser_statements.cc) ----
  bool ParseStatement(Block* out);
  bool ParseSimpleStatements(Block* out);
  bool ParseSmallStatement(Block* out);
  bool ParseExprStatement(Block* out);
  static std::string DescribeExpr(const Expr& e);
  bool ValidateTarget(const Expr& e, const char* verb);
  bool ParseBlock(Block* out, const char* what, int header_line);
  bool ParseDecorated(Block* out);
  bool ParseTry(Block* out);
  bool ParseClass(Block* out);
  bool ParseWith(Block* out);
  ExprPtr ParseTargetExpr();
  bool ParseIf(Block* out);
  bool ParseWhile(Block* out);
  bool ParseFor(Block* out);
  bool ParseParams(std::vector<Param>* params, const char* closer, bool annotations);
  bool ParseDef(Block* out);
  bool ParseDottedName(std::string* out);
  bool ParseImport(Block* out);
  bool ParseFromImport(Block* out);

  // ---- expressions (parser_expressions.cc) ----
  ExprPtr ParseTestListStarExpr();
  ExprPtr ParseTargetList();
  bool StartsExpression() const;
  ExprPtr ParseTestOrStar();
  ExprPtr ParseNamedTest();
  ExprPtr ParseTest();
  ExprPtr ParseTestNoCond();  // Comprehension conditions: no unparenthesised ternary.

  ExprPtr ParseLambda();
  ExprPtr ParseOr();
  ExprPtr ParseAnd();
  ExprPtr ParseNot();
  bool AcceptCompareOp(CompareOp* op);
  ExprPtr ParseComparison();
  static int BinaryPrecedence(const Token& t, BinaryOp* op);
  ExprPtr ParseBinary(int min_precedence);
  ExprPtr ParseBitOr();
  ExprPtr ParseFactor();
  ExprPtr ParsePower();
  ExprPtr ParsePrimary();
  ExprPtr ParseCall(ExprPtr func);
  ExprPtr ParseSubscriptList();
  ExprPtr ParseSubscript();
  ExprPtr ParseComprehension(CompExpr::Type type, ExprPtr element, ExprPtr value, int line);
  ExprPtr ParseAtom();
  ExprPtr ParseSetDisplay(ExprPtr first, int line);
  // ---- string literals and f-strings (parser_strings.cc) ----
  ExprPtr ParseStrings();
  bool AddLiteral(absl::string_view raw_text, bool raw, int line, FStringExpr* out);
  bool ParseFStringBody(absl::string_view body, bool raw, int body_line, FStringExpr* out);
  ExprPtr ParseSubExpression(absl::string_view text, int line);
  std::vector<Token> tokens_;
  size_t pos_ = 0;
  int line_offset_;
  int nesting_;
  int loop_depth_ = 0;
  int function_depth_ = 0;
  bool failed_ = false;
  ScriptError error_;
};

}  // namespace uavfarm::script::internal

#endif  // UAVFARM_SIM_WORKER_SCRIPT_PARSER_INTERNAL_H_
