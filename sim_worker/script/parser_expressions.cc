// The parser's expressions: precedence climbing from lambda and the ternary down to atoms,
// calls, subscripts, displays and comprehensions.
#include <utility>

#include "absl/strings/str_cat.h"
#include "sim_worker/script/lexer.h"
#include "sim_worker/script/parser_internal.h"

namespace uavfarm::script::internal {

// testlist_star_expr: one test (or starred) or a tuple of them.
ExprPtr Parser::ParseTestListStarExpr() {
  int line = Line();
  ExprPtr first = ParseTestOrStar();
  if (!first) return nullptr;
  if (!AtOp(",")) {
    if (first->kind == ExprKind::kStarred) {
      return Fail("can't use starred expression here", line);
    }
    return first;
  }
  auto tuple = std::make_unique<SequenceExpr>(ExprKind::kTuple, line);
  tuple->elements.push_back(std::move(first));
  while (AcceptOp(",")) {
    if (!StartsExpression()) break;
    ExprPtr e = ParseTestOrStar();
    if (!e) return nullptr;
    tuple->elements.push_back(std::move(e));
  }
  return Finish(std::move(tuple));
}

// Target list of `for` and comprehensions: stops before `in`.
ExprPtr Parser::ParseTargetList() {
  int line = Line();
  auto parse_one = [this]() -> ExprPtr {
    if (AtOp("*")) {
      int l = Line();
      Advance();
      ExprPtr v = ParseBitOr();
      if (!v) return nullptr;
      return Finish(std::make_unique<StarredExpr>(l, std::move(v)));
    }
    return ParseBitOr();
  };
  ExprPtr first = parse_one();
  if (!first) return nullptr;
  ExprPtr result;
  if (AtOp(",")) {
    auto tuple = std::make_unique<SequenceExpr>(ExprKind::kTuple, line);
    tuple->elements.push_back(std::move(first));
    while (AcceptOp(",")) {
      if (AtKeyword("in")) break;
      ExprPtr e = parse_one();
      if (!e) return nullptr;
      tuple->elements.push_back(std::move(e));
    }
    result = Finish(std::move(tuple));
    if (!result) return nullptr;
  } else {
    result = std::move(first);
  }
  if (!ValidateTarget(*result, "assign to")) return nullptr;
  return result;
}

bool Parser::StartsExpression() const {
  const Token& t = Peek();
  switch (t.kind) {
    case TokenKind::kName:
      if (!IsKeyword(t)) return true;
      return t.text == "None" || t.text == "True" || t.text == "False" || t.text == "not" ||
             t.text == "lambda" || t.text == "await";
    case TokenKind::kInt:
    case TokenKind::kFloat:
    case TokenKind::kString:
    case TokenKind::kFString:
      return true;
    case TokenKind::kOp:
      return t.text == "(" || t.text == "[" || t.text == "{" || t.text == "-" ||
             t.text == "+" || t.text == "~" || t.text == "*" || t.text == "...";
    default:
      return false;
  }
}

ExprPtr Parser::ParseTestOrStar() {
  if (AtOp("*")) {
    int line = Line();
    Advance();
    ExprPtr v = ParseBitOr();
    if (!v) return nullptr;
    return Finish(std::make_unique<StarredExpr>(line, std::move(v)));
  }
  return ParseTest();
}

// A test where `if`/`while` headers are; rejects `:=` with a clear message.
ExprPtr Parser::ParseNamedTest() {
  ExprPtr e = ParseTest();
  if (e && AtOp(":=")) {
    return Fail("assignment expressions (:=) are not supported by this interpreter");
  }
  return e;
}

ExprPtr Parser::ParseTest() {
  NestingGuard guard(this);
  if (!guard.ok()) return FailNesting();
  if (AtKeyword("lambda")) return ParseLambda();
  int line = Line();
  ExprPtr body = ParseOr();
  if (!body) return nullptr;
  if (!AtKeyword("if")) return body;
  Advance();
  auto e = std::make_unique<IfExpExpr>(line);
  e->body = std::move(body);
  e->test = ParseOr();
  if (!e->test) return nullptr;
  if (!AcceptKeyword("else")) return Fail("expected 'else' after 'if' expression");
  e->orelse = ParseTest();
  if (!e->orelse) return nullptr;
  return Finish(std::move(e));
}

// Comprehension conditions: no unparenthesised ternary.
ExprPtr Parser::ParseTestNoCond() {
  NestingGuard guard(this);
  if (!guard.ok()) return FailNesting();
  if (AtKeyword("lambda")) return ParseLambda();
  return ParseOr();
}

ExprPtr Parser::ParseLambda() {
  int line = Line();
  Advance();  // lambda
  auto e = std::make_unique<LambdaExpr>(line);
  e->def->name = "<lambda>";
  e->def->line = line;
  if (!ParseParams(&e->def->params, ":", false)) return nullptr;
  if (!ExpectOp(":")) return nullptr;
  ++function_depth_;
  e->def->lambda_body = ParseTest();
  --function_depth_;
  if (!e->def->lambda_body) return nullptr;
  for (const auto& p : e->def->params) e->def->scope.locals.insert(p.name);
  return Finish(std::move(e));
}

ExprPtr Parser::ParseOr() {
  int line = Line();
  ExprPtr first = ParseAnd();
  if (!first) return nullptr;
  if (!AtKeyword("or")) return first;
  auto e = std::make_unique<BoolOpExpr>(line, false);
  e->values.push_back(std::move(first));
  while (AcceptKeyword("or")) {
    ExprPtr v = ParseAnd();
    if (!v) return nullptr;
    e->values.push_back(std::move(v));
  }
  return Finish(std::move(e));
}

ExprPtr Parser::ParseAnd() {
  int line = Line();
  ExprPtr first = ParseNot();
  if (!first) return nullptr;
  if (!AtKeyword("and")) return first;
  auto e = std::make_unique<BoolOpExpr>(line, true);
  e->values.push_back(std::move(first));
  while (AcceptKeyword("and")) {
    ExprPtr v = ParseNot();
    if (!v) return nullptr;
    e->values.push_back(std::move(v));
  }
  return Finish(std::move(e));
}

ExprPtr Parser::ParseNot() {
  if (AtKeyword("not")) {
    NestingGuard guard(this);
    if (!guard.ok()) return FailNesting();
    int line = Line();
    Advance();
    ExprPtr operand = ParseNot();
    if (!operand) return nullptr;
    return Finish(std::make_unique<UnaryExpr>(line, UnaryOp::kNot, std::move(operand)));
  }
  return ParseComparison();
}

bool Parser::AcceptCompareOp(CompareOp* op) {
  const Token& t = Peek();
  if (t.kind == TokenKind::kOp) {
    static const std::pair<const char*, CompareOp> kOps[] = {
        {"==", CompareOp::kEq}, {"!=", CompareOp::kNe}, {"<", CompareOp::kLt},
        {"<=", CompareOp::kLe}, {">", CompareOp::kGt},  {">=", CompareOp::kGe}};
    for (const auto& [sym, o] : kOps) {
      if (t.tag == PackOp(sym)) {
        Advance();
        *op = o;
        return true;
      }
    }
    return false;
  }
  if (AtKeyword("in")) {
    Advance();
    *op = CompareOp::kIn;
    return true;
  }
  if (AtKeyword("not") && AtKeyword("in", 1)) {
    Advance();
    Advance();
    *op = CompareOp::kNotIn;
    return true;
  }
  if (AtKeyword("is")) {
    Advance();
    *op = AcceptKeyword("not") ? CompareOp::kIsNot : CompareOp::kIs;
    return true;
  }
  return false;
}

ExprPtr Parser::ParseComparison() {
  int line = Line();
  ExprPtr first = ParseBitOr();
  if (!first) return nullptr;
  CompareOp op;
  if (!AcceptCompareOp(&op)) return first;
  auto e = std::make_unique<CompareExpr>(line);
  e->left = std::move(first);
  do {
    ExprPtr right = ParseBitOr();
    if (!right) return nullptr;
    e->ops.push_back(op);
    e->comparators.push_back(std::move(right));
  } while (AcceptCompareOp(&op));
  return Finish(std::move(e));
}

// Binary operators below comparisons, by precedence (higher binds tighter); -1 if none.
int Parser::BinaryPrecedence(const Token& t, BinaryOp* op) {
  if (t.kind != TokenKind::kOp) return -1;
  switch (t.tag) {
    case PackOp("|"): *op = BinaryOp::kBitOr; return 1;
    case PackOp("^"): *op = BinaryOp::kBitXor; return 2;
    case PackOp("&"): *op = BinaryOp::kBitAnd; return 3;
    case PackOp("<<"): *op = BinaryOp::kLShift; return 4;
    case PackOp(">>"): *op = BinaryOp::kRShift; return 4;
    case PackOp("+"): *op = BinaryOp::kAdd; return 5;
    case PackOp("-"): *op = BinaryOp::kSub; return 5;
    case PackOp("*"): *op = BinaryOp::kMul; return 6;
    case PackOp("/"): *op = BinaryOp::kDiv; return 6;
    case PackOp("//"): *op = BinaryOp::kFloorDiv; return 6;
    case PackOp("%"): *op = BinaryOp::kMod; return 6;
    case PackOp("@"): *op = BinaryOp::kMatMul; return 6;
    default: return -1;
  }
}

// Precedence climbing over the left-associative binary levels (| ^ & shifts + - * / // % @).
ExprPtr Parser::ParseBinary(int min_precedence) {
  ExprPtr left = ParseFactor();
  if (!left) return nullptr;
  while (true) {
    BinaryOp op = BinaryOp::kAdd;
    int precedence = BinaryPrecedence(Peek(), &op);
    if (precedence < min_precedence) return left;
    int line = Peek().line;
    Advance();
    ExprPtr right = ParseBinary(precedence + 1);
    if (!right) return nullptr;
    left = Finish(std::make_unique<BinaryExpr>(line, op, std::move(left), std::move(right)));
    if (!left) return nullptr;
  }
}

ExprPtr Parser::ParseBitOr() { return ParseBinary(1); }

ExprPtr Parser::ParseFactor() {
  const Token& t = Peek();
  if (t.kind == TokenKind::kOp && (t.tag == PackOp("-") || t.tag == PackOp("+") || t.tag == PackOp("~"))) {
    NestingGuard guard(this);
    if (!guard.ok()) return FailNesting();
    int line = t.line;
    UnaryOp op = t.text == "-" ? UnaryOp::kNeg : t.text == "+" ? UnaryOp::kPos : UnaryOp::kInvert;
    Advance();
    ExprPtr operand = ParseFactor();
    if (!operand) return nullptr;
    // Fold negative numeric literals so that -9223372036854775808 and constants stay cheap.
    if (op == UnaryOp::kNeg && operand->kind == ExprKind::kConst) {
      auto& c = static_cast<ConstExpr&>(*operand);
      if (c.value.is_float()) {
        c.value = Value::Float(-c.value.float_value());
        return operand;
      }
      if (c.value.is_int() && c.value.int_value() != INT64_MIN) {
        c.value = Value::Int(-c.value.int_value());
        return operand;
      }
    }
    return Finish(std::make_unique<UnaryExpr>(line, op, std::move(operand)));
  }
  return ParsePower();
}

ExprPtr Parser::ParsePower() {
  ExprPtr base = ParsePrimary();
  if (!base) return nullptr;
  if (!AtOp("**")) return base;
  int line = Line();
  Advance();
  NestingGuard guard(this);
  if (!guard.ok()) return FailNesting();
  ExprPtr exponent = ParseFactor();
  if (!exponent) return nullptr;
  return Finish(std::make_unique<BinaryExpr>(line, BinaryOp::kPow, std::move(base),
                                             std::move(exponent)));
}

ExprPtr Parser::ParsePrimary() {
  ExprPtr e = ParseAtom();
  if (!e) return nullptr;
  while (true) {
    int line = Line();
    if (AcceptOp(".")) {
      if (!At(TokenKind::kName) || IsKeyword(Peek())) return FailHere();
      e = Finish(std::make_unique<AttributeExpr>(line, std::move(e), Advance().text));
    } else if (AtOp("(")) {
      e = ParseCall(std::move(e));
    } else if (AtOp("[")) {
      Advance();
      NestingGuard guard(this);
      if (!guard.ok()) return FailNesting();
      ExprPtr index = ParseSubscriptList();
      if (!index) return nullptr;
      if (!ExpectOp("]")) return nullptr;
      e = Finish(std::make_unique<SubscriptExpr>(line, std::move(e), std::move(index)));
    } else {
      return e;
    }
    if (!e) return nullptr;
  }
}

ExprPtr Parser::ParseCall(ExprPtr func) {
  int line = Line();
  Advance();  // (
  NestingGuard guard(this);
  if (!guard.ok()) return FailNesting();
  auto call = std::make_unique<CallExpr>(line, std::move(func));
  bool seen_keyword = false;
  while (!AtOp(")")) {
    if (AcceptOp("**")) {
      CallExpr::Keyword k;
      k.value = ParseTest();
      if (!k.value) return nullptr;
      call->keywords.push_back(std::move(k));
      seen_keyword = true;
    } else if (AtOp("*")) {
      int l = Line();
      Advance();
      ExprPtr v = ParseTest();
      if (!v) return nullptr;
      call->args.push_back(Finish(std::make_unique<StarredExpr>(l, std::move(v))));
      if (!call->args.back()) return nullptr;
    } else if (At(TokenKind::kName) && !IsKeyword(Peek()) && AtOp("=", 1)) {
      CallExpr::Keyword k;
      k.name = Advance().text;
      Advance();  // =
      for (const auto& other : call->keywords) {
        if (other.name == k.name) return Fail(absl::StrCat("keyword argument repeated: ", k.name));
      }
      k.value = ParseTest();
      if (!k.value) return nullptr;
      call->keywords.push_back(std::move(k));
      seen_keyword = true;
    } else {
      int l = Line();
      ExprPtr arg = ParseTest();
      if (!arg) return nullptr;
      if (AtKeyword("for")) {
        if (!call->args.empty() || !call->keywords.empty()) {
          return Fail("Generator expression must be parenthesized", l);
        }
        arg = ParseComprehension(CompExpr::Type::kGenerator, std::move(arg), nullptr, l);
        if (!arg) return nullptr;
        call->args.push_back(std::move(arg));
        if (!AtOp(")")) return Fail("Generator expression must be parenthesized", l);
        break;
      }
      if (AtOp("=")) return Fail("expression cannot contain assignment, perhaps you meant \"==\"?");
      if (seen_keyword) {
        return Fail("positional argument follows keyword argument", l);
      }
      call->args.push_back(std::move(arg));
    }
    if (!AcceptOp(",")) break;
  }
  if (!ExpectOp(")")) return nullptr;
  return Finish(std::move(call));
}

ExprPtr Parser::ParseSubscriptList() {
  int line = Line();
  ExprPtr first = ParseSubscript();
  if (!first) return nullptr;
  if (!AtOp(",")) return first;
  auto tuple = std::make_unique<SequenceExpr>(ExprKind::kTuple, line);
  tuple->elements.push_back(std::move(first));
  while (AcceptOp(",")) {
    if (AtOp("]")) break;
    ExprPtr e = ParseSubscript();
    if (!e) return nullptr;
    tuple->elements.push_back(std::move(e));
  }
  return Finish(std::move(tuple));
}

ExprPtr Parser::ParseSubscript() {
  int line = Line();
  ExprPtr lower;
  if (!AtOp(":")) {
    lower = ParseTest();
    if (!lower) return nullptr;
    if (!AtOp(":")) return lower;
  }
  Advance();  // :
  auto slice = std::make_unique<SliceExpr>(line);
  slice->lower = std::move(lower);
  if (!AtOp(":") && !AtOp("]") && !AtOp(",")) {
    slice->upper = ParseTest();
    if (!slice->upper) return nullptr;
  }
  if (AcceptOp(":")) {
    if (!AtOp("]") && !AtOp(",")) {
      slice->step = ParseTest();
      if (!slice->step) return nullptr;
    }
  }
  return Finish(std::move(slice));
}

// After the element (and for dicts the value) has been parsed; at `for`.
ExprPtr Parser::ParseComprehension(CompExpr::Type type, ExprPtr element, ExprPtr value, int line) {
  auto comp = std::make_unique<CompExpr>(line, type);
  comp->element = std::move(element);
  comp->value = std::move(value);
  while (AtKeyword("for")) {
    Advance();
    CompExpr::Clause clause;
    clause.target = ParseTargetList();
    if (!clause.target) return nullptr;
    if (!AcceptKeyword("in")) return FailHere();
    clause.iter = ParseOr();
    if (!clause.iter) return nullptr;
    while (AtKeyword("if")) {
      Advance();
      ExprPtr cond = ParseTestNoCond();
      if (!cond) return nullptr;
      clause.conditions.push_back(std::move(cond));
    }
    comp->clauses.push_back(std::move(clause));
  }
  return Finish(std::move(comp));
}

// Long (~150 lines) on purpose: one case per atom of Python's grammar (numbers, strings, names
// and keywords, parenthesised forms, list, dict and set displays), in the grammar's order, each
// a few lines that share the token, its line and the nesting guard.
ExprPtr Parser::ParseAtom() {
  const Token& t = Peek();
  int line = t.line;
  switch (t.kind) {
    case TokenKind::kInt: {
      int64_t v = t.int_value;
      Advance();
      return Finish(std::make_unique<ConstExpr>(line, Value::Int(v)));
    }
    case TokenKind::kFloat: {
      double v = t.float_value;
      Advance();
      return Finish(std::make_unique<ConstExpr>(line, Value::Float(v)));
    }
    case TokenKind::kString:
    case TokenKind::kFString:
      return ParseStrings();
    case TokenKind::kName: {
      if (t.keyword && t.text == "None") {
        Advance();
        return Finish(std::make_unique<ConstExpr>(line, Value::None()));
      }
      if (t.keyword && (t.text == "True" || t.text == "False")) {
        bool b = t.text == "True";
        Advance();
        return Finish(std::make_unique<ConstExpr>(line, Value::Bool(b)));
      }
      if (t.keyword && (t.text == "yield" || t.text == "await")) {
        return Fail(absl::StrCat("'", t.text, "' is not supported by this interpreter"));
      }
      if (IsKeyword(t)) return FailHere();
      // Each token is consumed once; its text can move into the tree.
      std::string name = std::move(tokens_[pos_].text);
      Advance();
      return Finish(std::make_unique<NameExpr>(line, std::move(name)));
    }
    case TokenKind::kOp:
      break;
    default:
      return FailHere();
  }
  if (t.text == "...") {
    Advance();
    return Finish(std::make_unique<ConstExpr>(line, Value::None()));
  }
  NestingGuard guard(this);
  if (!guard.ok()) return FailNesting();
  if (t.text == "(") {
    Advance();
    if (AcceptOp(")")) {
      return Finish(std::make_unique<SequenceExpr>(ExprKind::kTuple, line));
    }
    if (AtKeyword("yield")) return Fail("'yield' is not supported by this interpreter");
    ExprPtr first = ParseTestOrStar();
    if (!first) return nullptr;
    if (AtKeyword("for")) {
      ExprPtr comp =
          ParseComprehension(CompExpr::Type::kGenerator, std::move(first), nullptr, line);
      if (!comp || !ExpectOp(")")) return nullptr;
      return comp;
    }
    if (AtOp(":=")) {
      return Fail("assignment expressions (:=) are not supported by this interpreter");
    }
    if (AcceptOp(")")) {
      if (first->kind == ExprKind::kStarred) {
        return Fail("cannot use starred expression here", line);
      }
      return first;
    }
    auto tuple = std::make_unique<SequenceExpr>(ExprKind::kTuple, line);
    tuple->elements.push_back(std::move(first));
    while (AcceptOp(",")) {
      if (AtOp(")")) break;
      ExprPtr e = ParseTestOrStar();
      if (!e) return nullptr;
      tuple->elements.push_back(std::move(e));
    }
    if (!ExpectOp(")")) return nullptr;
    return Finish(std::move(tuple));
  }
  if (t.text == "[") {
    Advance();
    auto list = std::make_unique<SequenceExpr>(ExprKind::kList, line);
    if (AcceptOp("]")) return Finish(std::move(list));
    ExprPtr first = ParseTestOrStar();
    if (!first) return nullptr;
    if (AtKeyword("for")) {
      ExprPtr comp = ParseComprehension(CompExpr::Type::kList, std::move(first), nullptr, line);
      if (!comp || !ExpectOp("]")) return nullptr;
      return comp;
    }
    list->elements.push_back(std::move(first));
    while (AcceptOp(",")) {
      if (AtOp("]")) break;
      ExprPtr e = ParseTestOrStar();
      if (!e) return nullptr;
      list->elements.push_back(std::move(e));
    }
    if (!ExpectOp("]")) return nullptr;
    return Finish(std::move(list));
  }
  if (t.text == "{") {
    Advance();
    auto dict = std::make_unique<DictExpr>(line);
    if (AcceptOp("}")) return Finish(std::move(dict));
    if (AtOp("*")) return ParseSetDisplay(nullptr, line);
    if (!AtOp("**")) {
      ExprPtr key = ParseTest();
      if (!key) return nullptr;
      if (!AtOp(":")) return ParseSetDisplay(std::move(key), line);
      Advance();
      ExprPtr value = ParseTest();
      if (!value) return nullptr;
      if (AtKeyword("for")) {
        ExprPtr comp =
            ParseComprehension(CompExpr::Type::kDict, std::move(key), std::move(value), line);
        if (!comp || !ExpectOp("}")) return nullptr;
        return comp;
      }
      dict->keys.push_back(std::move(key));
      dict->values.push_back(std::move(value));
      if (!AcceptOp(",")) {
        if (!ExpectOp("}")) return nullptr;
        return Finish(std::move(dict));
      }
    }
    while (!AtOp("}")) {
      if (AcceptOp("**")) {
        ExprPtr v = ParseBitOr();
        if (!v) return nullptr;
        dict->keys.push_back(nullptr);
        dict->values.push_back(std::move(v));
      } else {
        ExprPtr key = ParseTest();
        if (!key) return nullptr;
        if (!AtOp(":")) return Fail("':' expected after dictionary key");
        Advance();
        ExprPtr value = ParseTest();
        if (!value) return nullptr;
        dict->keys.push_back(std::move(key));
        dict->values.push_back(std::move(value));
      }
      if (!AcceptOp(",")) break;
    }
    if (!ExpectOp("}")) return nullptr;
    return Finish(std::move(dict));
  }
  return FailHere();
}

// After `{` and the first element (null when it is starred and not yet parsed).
ExprPtr Parser::ParseSetDisplay(ExprPtr first, int line) {
  if (!first) {
    first = ParseTestOrStar();
    if (!first) return nullptr;
  }
  if (AtKeyword("for")) {
    if (first->kind == ExprKind::kStarred) {
      return Fail("iterable unpacking cannot be used in comprehension", line);
    }
    ExprPtr comp = ParseComprehension(CompExpr::Type::kSet, std::move(first), nullptr, line);
    if (!comp || !ExpectOp("}")) return nullptr;
    return comp;
  }
  auto set = std::make_unique<SequenceExpr>(ExprKind::kSet, line);
  set->elements.push_back(std::move(first));
  while (AcceptOp(",")) {
    if (AtOp("}")) break;
    ExprPtr e = ParseTestOrStar();
    if (!e) return nullptr;
    if (AtOp(":")) return FailHere();
    set->elements.push_back(std::move(e));
  }
  if (!ExpectOp("}")) return nullptr;
  return Finish(std::move(set));
}

}  // namespace uavfarm::script::internal
