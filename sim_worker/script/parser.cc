#include "sim_worker/script/parser.h"

#include <algorithm>
#include <utility>

#include "absl/strings/match.h"
#include "sim_worker/script/lexer.h"
#include "sim_worker/script/parser_internal.h"

namespace uavfarm::script {

ConstExpr::ConstExpr(int l, Value v) : Expr(ExprKind::kConst, l), value(std::move(v)) {
  if (value.is_heap()) value.object()->MakeImmortal();
}
ConstExpr::~ConstExpr() {
  if (value.is_heap()) {
    Object* o = value.object();
    value = Value();  // Immortal: this does not free it.
    delete o;
  }
}

const char* BinaryOpSymbol(BinaryOp op) {
  switch (op) {
    case BinaryOp::kAdd: return "+";
    case BinaryOp::kSub: return "-";
    case BinaryOp::kMul: return "*";
    case BinaryOp::kDiv: return "/";
    case BinaryOp::kFloorDiv: return "//";
    case BinaryOp::kMod: return "%";
    case BinaryOp::kPow: return "**";
    case BinaryOp::kMatMul: return "@";
    case BinaryOp::kLShift: return "<<";
    case BinaryOp::kRShift: return ">>";
    case BinaryOp::kBitAnd: return "&";
    case BinaryOp::kBitOr: return "|";
    case BinaryOp::kBitXor: return "^";
  }
  return "?";
}

namespace internal {
namespace {

int Height(const ExprPtr& e) { return e ? e->depth : 0; }

}  // namespace

int ComputeHeight(const Expr& e) {
  int h = 0;
  auto take = [&h](const ExprPtr& c) { h = std::max(h, Height(c)); };
  switch (e.kind) {
    case ExprKind::kConst:
    case ExprKind::kName:
      break;
    case ExprKind::kFString:
      for (const auto& p : static_cast<const FStringExpr&>(e).parts) {
        take(p.expr);
        if (p.spec) h = std::max(h, p.spec->depth);
      }
      break;
    case ExprKind::kList:
    case ExprKind::kTuple:
    case ExprKind::kSet:
      for (const auto& c : static_cast<const SequenceExpr&>(e).elements) take(c);
      break;
    case ExprKind::kDict: {
      const auto& d = static_cast<const DictExpr&>(e);
      for (const auto& c : d.keys) take(c);
      for (const auto& c : d.values) take(c);
      break;
    }
    case ExprKind::kComp: {
      const auto& c = static_cast<const CompExpr&>(e);
      take(c.element);
      take(c.value);
      for (const auto& cl : c.clauses) {
        take(cl.target);
        take(cl.iter);
        for (const auto& cond : cl.conditions) take(cond);
      }
      break;
    }
    case ExprKind::kAttribute: take(static_cast<const AttributeExpr&>(e).object); break;
    case ExprKind::kSubscript: {
      const auto& s = static_cast<const SubscriptExpr&>(e);
      take(s.object);
      take(s.index);
      break;
    }
    case ExprKind::kSlice: {
      const auto& s = static_cast<const SliceExpr&>(e);
      take(s.lower);
      take(s.upper);
      take(s.step);
      break;
    }
    case ExprKind::kCall: {
      const auto& c = static_cast<const CallExpr&>(e);
      take(c.func);
      for (const auto& a : c.args) take(a);
      for (const auto& k : c.keywords) take(k.value);
      break;
    }
    case ExprKind::kUnary: take(static_cast<const UnaryExpr&>(e).operand); break;
    case ExprKind::kBinary: {
      const auto& b = static_cast<const BinaryExpr&>(e);
      take(b.left);
      take(b.right);
      break;
    }
    case ExprKind::kBoolOp:
      for (const auto& c : static_cast<const BoolOpExpr&>(e).values) take(c);
      break;
    case ExprKind::kCompare: {
      const auto& c = static_cast<const CompareExpr&>(e);
      take(c.left);
      for (const auto& x : c.comparators) take(x);
      break;
    }
    case ExprKind::kIfExp: {
      const auto& c = static_cast<const IfExpExpr&>(e);
      take(c.test);
      take(c.body);
      take(c.orelse);
      break;
    }
    case ExprKind::kLambda: {
      const auto& l = static_cast<const LambdaExpr&>(e);
      take(l.def->lambda_body);
      for (const auto& p : l.def->params) take(p.default_value);
      break;
    }
    case ExprKind::kStarred: take(static_cast<const StarredExpr&>(e).value); break;
  }
  return h + 1;
}

}  // namespace internal

ParseResult Parse(absl::string_view source) {
  ParseResult result;
  LexResult lexed = Tokenize(source);
  if (!lexed.ok) {
    result.error = lexed.error;
    // CPython tokenizes as it parses: a syntax error on a line before a bracket left open at the
    // end of the input is reported, not the bracket.
    if (absl::EndsWith(lexed.error.message, "was never closed") && !lexed.tokens.empty()) {
      Token end;
      end.kind = TokenKind::kEnd;
      end.line = lexed.tokens.back().line;
      end.column = 0;
      lexed.tokens.push_back(std::move(end));
      internal::Parser parser(std::move(lexed.tokens), 0, 0);
      Program scratch;
      // (An indentation error is an INDENT token, never the end, so it comes first too.)
      if (!parser.ParseFile(&scratch) &&
          (parser.error().line < lexed.error.line ||
           parser.error().type == ErrorType::kIndentationError)) {
        result.error = parser.error();
      }
    }
    return result;
  }
  internal::Parser parser(std::move(lexed.tokens), 0, 0);
  auto program = std::make_unique<Program>();
  if (!parser.ParseFile(program.get())) {
    result.error = parser.error();
    return result;
  }
  result.ok = true;
  result.program = std::move(program);
  return result;
}

}  // namespace uavfarm::script
