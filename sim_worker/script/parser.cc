#include "sim_worker/script/parser.h"

#include <algorithm>
#include <cstring>
#include <utility>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "sim_worker/script/lexer.h"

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

namespace {

int Height(const ExprPtr& e) { return e ? e->depth : 0; }

// Height of a node from its children's heights (children are already finished).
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

// Collects the names a function body binds (ScopeInfo), without entering nested scopes.
class ScopeCollector {
 public:
  explicit ScopeCollector(ScopeInfo* info) : info_(info) {}

  void Block(const script::Block& block) {
    for (const auto& s : block) Stmt(*s);
  }

  void Target(const Expr& e) {
    switch (e.kind) {
      case ExprKind::kName: info_->locals.insert(static_cast<const NameExpr&>(e).name); break;
      case ExprKind::kTuple:
      case ExprKind::kList:
        for (const auto& c : static_cast<const SequenceExpr&>(e).elements) Target(*c);
        break;
      case ExprKind::kStarred: Target(*static_cast<const StarredExpr&>(e).value); break;
      default: break;  // Attribute/subscript targets bind no name.
    }
  }

  void Finish() {
    for (const auto& g : info_->globals) info_->locals.erase(g);
    for (const auto& n : info_->nonlocals) info_->locals.erase(n);
  }

 private:
  void Stmt(const script::Stmt& s) {
    switch (s.kind) {
      case StmtKind::kAssign:
        for (const auto& t : static_cast<const AssignStmt&>(s).targets) Target(*t);
        break;
      case StmtKind::kAugAssign: Target(*static_cast<const AugAssignStmt&>(s).target); break;
      case StmtKind::kFor: {
        const auto& f = static_cast<const ForStmt&>(s);
        Target(*f.target);
        Block(f.body);
        Block(f.orelse);
        break;
      }
      case StmtKind::kIf: {
        const auto& i = static_cast<const IfStmt&>(s);
        for (const auto& b : i.branches) Block(b.body);
        Block(i.orelse);
        break;
      }
      case StmtKind::kWhile: {
        const auto& w = static_cast<const WhileStmt&>(s);
        Block(w.body);
        Block(w.orelse);
        break;
      }
      case StmtKind::kDef: info_->locals.insert(static_cast<const DefStmt&>(s).def->name); break;
      case StmtKind::kClass: info_->locals.insert(static_cast<const ClassStmt&>(s).name); break;
      case StmtKind::kTry: {
        const auto& t = static_cast<const TryStmt&>(s);
        Block(t.body);
        for (const auto& h : t.handlers) {
          if (!h.name.empty()) info_->locals.insert(h.name);
          Block(h.body);
        }
        Block(t.orelse);
        Block(t.finalbody);
        break;
      }
      case StmtKind::kWith: {
        const auto& w = static_cast<const WithStmt&>(s);
        for (const auto& item : w.items) {
          if (item.target) Target(*item.target);
        }
        Block(w.body);
        break;
      }
      case StmtKind::kGlobal:
        for (const auto& n : static_cast<const NamesStmt&>(s).names) info_->globals.insert(n);
        break;
      case StmtKind::kNonlocal:
        for (const auto& n : static_cast<const NamesStmt&>(s).names) info_->nonlocals.insert(n);
        break;
      case StmtKind::kImport:
        for (const auto& a : static_cast<const ImportStmt&>(s).names) info_->locals.insert(a.as);
        break;
      case StmtKind::kImportFrom:
        for (const auto& [n, as] : static_cast<const ImportFromStmt&>(s).names) {
          info_->locals.insert(as);
        }
        break;
      case StmtKind::kDel:
        for (const auto& t : static_cast<const DelStmt&>(s).targets) Target(*t);
        break;
      default: break;
    }
  }

  ScopeInfo* info_;
};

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

  // ---- statements ----
  bool ParseStatement(Block* out) {
    const Token& t = Peek();
    if (t.kind == TokenKind::kIndent) {
      Fail("unexpected indent", t.line, ErrorType::kIndentationError);
      return false;
    }
    if (t.kind == TokenKind::kDedent || t.kind == TokenKind::kNewline) {
      FailHere();
      return false;
    }
    if (t.kind == TokenKind::kName && t.keyword) {
      const std::string& w = t.text;
      if (w == "if") return ParseIf(out);
      if (w == "while") return ParseWhile(out);
      if (w == "for") return ParseFor(out);
      if (w == "def") return ParseDef(out);
      if (w == "try") return ParseTry(out);
      if (w == "class") return ParseClass(out);
      if (w == "with") return ParseWith(out);
      if (w == "async") {
        Fail("'async' statements are not supported by this interpreter");
        return false;
      }
      if (w == "except" || w == "finally" || w == "elif" || w == "else") {
        FailHere();
        return false;
      }
    }
    if (AtOp("@")) return ParseDecorated(out);
    return ParseSimpleStatements(out);
  }

  bool ParseSimpleStatements(Block* out) {
    while (true) {
      if (!ParseSmallStatement(out)) return false;
      if (AcceptOp(";")) {
        if (At(TokenKind::kNewline)) break;
        continue;
      }
      break;
    }
    if (!At(TokenKind::kNewline)) {
      FailHere();
      return false;
    }
    Advance();
    return true;
  }

  bool ParseSmallStatement(Block* out) {
    int line = Line();
    const Token& t = Peek();
    if (t.kind == TokenKind::kName && t.keyword) {
      const std::string& w = t.text;
      if (w == "pass" || w == "break" || w == "continue") {
        Advance();
        if (w == "break" && loop_depth_ == 0) {
          Fail("'break' outside loop", line);
          return false;
        }
        if (w == "continue" && loop_depth_ == 0) {
          Fail("'continue' not properly in loop", line);
          return false;
        }
        StmtKind k = w == "pass" ? StmtKind::kPass
                                 : w == "break" ? StmtKind::kBreak : StmtKind::kContinue;
        out->push_back(std::make_unique<SimpleStmt>(k, line));
        return true;
      }
      if (w == "return") {
        Advance();
        if (function_depth_ == 0) {
          Fail("'return' outside function", line);
          return false;
        }
        auto r = std::make_unique<ReturnStmt>(line);
        if (!At(TokenKind::kNewline) && !AtOp(";")) {
          r->value = ParseTestListStarExpr();
          if (!r->value) return false;
        }
        out->push_back(std::move(r));
        return true;
      }
      if (w == "global" || w == "nonlocal") {
        Advance();
        if (w == "nonlocal" && function_depth_ == 0) {
          Fail("nonlocal declaration not allowed at module level", line);
          return false;
        }
        auto s = std::make_unique<NamesStmt>(w == "global" ? StmtKind::kGlobal
                                                           : StmtKind::kNonlocal,
                                             line);
        do {
          if (!At(TokenKind::kName) || IsKeyword(Peek())) {
            FailHere();
            return false;
          }
          s->names.push_back(Advance().text);
        } while (AcceptOp(","));
        out->push_back(std::move(s));
        return true;
      }
      if (w == "import") return ParseImport(out);
      if (w == "from") return ParseFromImport(out);
      if (w == "del") {
        Advance();
        auto d = std::make_unique<DelStmt>(line);
        do {
          ExprPtr target = ParseBitOr();
          if (!target) return false;
          if (!ValidateTarget(*target, "delete")) return false;
          d->targets.push_back(std::move(target));
        } while (AcceptOp(",") && !At(TokenKind::kNewline));
        out->push_back(std::move(d));
        return true;
      }
      if (w == "assert") {
        Advance();
        auto a = std::make_unique<AssertStmt>(line);
        a->test = ParseTest();
        if (!a->test) return false;
        if (AcceptOp(",")) {
          a->message = ParseTest();
          if (!a->message) return false;
        }
        out->push_back(std::move(a));
        return true;
      }
      if (w == "raise") {
        Advance();
        auto r = std::make_unique<RaiseStmt>(line);
        if (!At(TokenKind::kNewline) && !AtOp(";")) {
          r->exception = ParseTest();
          if (!r->exception) return false;
          if (AcceptKeyword("from")) {
            r->cause = ParseTest();
            if (!r->cause) return false;
          }
        }
        out->push_back(std::move(r));
        return true;
      }
      for (const char* unsupported : {"yield", "await"}) {
        if (w == unsupported) {
          Fail(absl::StrCat("'", w, "' is not supported by this interpreter"), line);
          return false;
        }
      }
    }
    return ParseExprStatement(out);
  }

  bool ParseExprStatement(Block* out) {
    int line = Line();
    ExprPtr first = ParseTestListStarExpr();
    if (!first) return false;
    // Annotated assignment: `x: float = 1.0` (the annotation is ignored).
    if (AtOp(":")) {
      Advance();
      if (first->kind != ExprKind::kName && first->kind != ExprKind::kAttribute &&
          first->kind != ExprKind::kSubscript) {
        Fail("only single target (not tuple) can be annotated", line);
        return false;
      }
      if (!ParseTest()) return false;
      if (AcceptOp("=")) {
        auto a = std::make_unique<AssignStmt>(line);
        a->value = ParseTestListStarExpr();
        if (!a->value) return false;
        a->targets.push_back(std::move(first));
        out->push_back(std::move(a));
      } else {
        out->push_back(std::make_unique<SimpleStmt>(StmtKind::kPass, line));
      }
      return true;
    }
    static const std::pair<const char*, BinaryOp> kAugOps[] = {
        {"+=", BinaryOp::kAdd},      {"-=", BinaryOp::kSub},     {"*=", BinaryOp::kMul},
        {"/=", BinaryOp::kDiv},      {"//=", BinaryOp::kFloorDiv}, {"%=", BinaryOp::kMod},
        {"**=", BinaryOp::kPow},     {"<<=", BinaryOp::kLShift}, {">>=", BinaryOp::kRShift},
        {"&=", BinaryOp::kBitAnd},   {"|=", BinaryOp::kBitOr},   {"^=", BinaryOp::kBitXor}};
    for (const auto& [sym, op] : kAugOps) {
      if (AtOp(sym)) {
        Advance();
        if (first->kind != ExprKind::kName && first->kind != ExprKind::kAttribute &&
            first->kind != ExprKind::kSubscript) {
          Fail(absl::StrCat("'", DescribeExpr(*first),
                            "' is an illegal expression for augmented assignment"),
               line);
          return false;
        }
        auto a = std::make_unique<AugAssignStmt>(line, op);
        a->target = std::move(first);
        a->value = ParseTestListStarExpr();
        if (!a->value) return false;
        out->push_back(std::move(a));
        return true;
      }
    }
    if (AtOp("=")) {
      auto a = std::make_unique<AssignStmt>(line);
      ExprPtr value = std::move(first);
      while (AcceptOp("=")) {
        if (!ValidateTarget(*value, "assign to")) return false;
        a->targets.push_back(std::move(value));
        value = ParseTestListStarExpr();
        if (!value) return false;
      }
      a->value = std::move(value);
      out->push_back(std::move(a));
      return true;
    }
    if (AtOp(":=")) {
      Fail("assignment expressions (:=) are not supported by this interpreter");
      return false;
    }
    out->push_back(std::make_unique<ExprStmt>(line, std::move(first)));
    return true;
  }

  static std::string DescribeExpr(const Expr& e) {
    switch (e.kind) {
      case ExprKind::kConst: return "literal";
      case ExprKind::kFString: return "f-string expression";
      case ExprKind::kCall: return "function call";
      case ExprKind::kTuple: return "tuple";
      case ExprKind::kList: return "list";
      case ExprKind::kDict: return "dict literal";
      case ExprKind::kSet: return "set display";
      case ExprKind::kComp: return "comprehension";
      case ExprKind::kLambda: return "lambda";
      case ExprKind::kCompare: return "comparison";
      case ExprKind::kIfExp: return "conditional expression";
      default: return "expression";
    }
  }

  bool ValidateTarget(const Expr& e, const char* verb) {
    switch (e.kind) {
      case ExprKind::kName: {
        const auto& n = static_cast<const NameExpr&>(e);
        if (n.name == "__debug__") {
          Fail(absl::StrCat("cannot ", verb, " __debug__"), e.line);
          return false;
        }
        return true;
      }
      case ExprKind::kAttribute:
      case ExprKind::kSubscript:
        return true;
      case ExprKind::kTuple:
      case ExprKind::kList: {
        int stars = 0;
        for (const auto& c : static_cast<const SequenceExpr&>(e).elements) {
          if (c->kind == ExprKind::kStarred) ++stars;
          if (!ValidateTarget(*c, verb)) return false;
        }
        if (stars > 1) {
          Fail("multiple starred expressions in assignment", e.line);
          return false;
        }
        return true;
      }
      case ExprKind::kStarred:
        return ValidateTarget(*static_cast<const StarredExpr&>(e).value, verb);
      case ExprKind::kConst: {
        const auto& c = static_cast<const ConstExpr&>(e);
        if (c.value.is_none() || c.value.is_bool()) {
          Fail(absl::StrCat("cannot ", verb, " ",
                            c.value.is_none() ? "None" : c.value.bool_value() ? "True" : "False"),
               e.line);
          return false;
        }
        break;
      }
      default:
        break;
    }
    Fail(absl::StrCat("cannot ", verb, " ", DescribeExpr(e),
                      absl::string_view(verb) == "assign to"
                          ? " here. Maybe you meant '==' instead of '='?"
                          : ""),
         e.line);
    return false;
  }

  bool ParseBlock(Block* out, const char* what, int header_line) {
    if (!ExpectOp(":")) return false;
    if (!At(TokenKind::kNewline)) return ParseSimpleStatements(out);
    Advance();
    if (!At(TokenKind::kIndent)) {
      Fail(absl::StrCat("expected an indented block after ", what, " on line ", header_line),
           Line(), ErrorType::kIndentationError);
      return false;
    }
    Advance();
    while (!At(TokenKind::kDedent) && !At(TokenKind::kEnd)) {
      if (!ParseStatement(out)) return false;
    }
    if (At(TokenKind::kDedent)) Advance();
    return true;
  }

  // `@staticmethod`, `@classmethod` or `@property` on a def; any other decorator is refused.
  bool ParseDecorated(Block* out) {
    int line = Line();
    Advance();  // @
    FunctionDef::Decorator decorator = FunctionDef::Decorator::kNone;
    if (At(TokenKind::kName) && !IsKeyword(Peek()) && Peek(1).kind == TokenKind::kNewline) {
      const std::string& name = Peek().text;
      if (name == "staticmethod") decorator = FunctionDef::Decorator::kStaticMethod;
      if (name == "classmethod") decorator = FunctionDef::Decorator::kClassMethod;
      if (name == "property") decorator = FunctionDef::Decorator::kProperty;
    }
    if (decorator == FunctionDef::Decorator::kNone) {
      Fail("decorators are not supported by this interpreter (except @staticmethod, "
           "@classmethod and @property)", line);
      return false;
    }
    Advance();  // name
    Advance();  // newline
    if (!AtKeyword("def")) {
      Fail(AtOp("@") ? "stacked decorators are not supported by this interpreter"
                     : "a decorator must be followed by 'def' here",
           Line());
      return false;
    }
    size_t before = out->size();
    if (!ParseDef(out)) return false;
    if (out->size() == before + 1) {
      static_cast<DefStmt&>(*out->back()).def->decorator = decorator;
    }
    return true;
  }

  bool ParseTry(Block* out) {
    int line = Line();
    Advance();  // try
    auto s = std::make_unique<TryStmt>(line);
    if (!ParseBlock(&s->body, "'try' statement", line)) return false;
    bool seen_bare = false;
    while (AtKeyword("except")) {
      TryStmt::Handler h;
      h.line = Line();
      Advance();
      if (seen_bare) {
        Fail("default 'except:' must be last", h.line);
        return false;
      }
      if (AtOp("*")) {
        Fail("'except*' is not supported by this interpreter", h.line);
        return false;
      }
      if (!AtOp(":")) {
        h.type = ParseTest();
        if (!h.type) return false;
        if (AtOp(",")) {
          Fail("multiple exception types must be parenthesized", h.line);
          return false;
        }
        if (AcceptKeyword("as")) {
          if (!At(TokenKind::kName) || IsKeyword(Peek())) {
            FailHere();
            return false;
          }
          h.name = Advance().text;
        }
      } else {
        seen_bare = true;
      }
      if (!ParseBlock(&h.body, "'except' statement", h.line)) return false;
      s->handlers.push_back(std::move(h));
    }
    if (!s->handlers.empty() && AtKeyword("else")) {
      int else_line = Line();
      Advance();
      if (!ParseBlock(&s->orelse, "'else' statement", else_line)) return false;
    }
    if (AtKeyword("finally")) {
      int finally_line = Line();
      Advance();
      if (!ParseBlock(&s->finalbody, "'finally' statement", finally_line)) return false;
    } else if (s->handlers.empty()) {
      Fail("expected 'except' or 'finally' block");
      return false;
    }
    out->push_back(std::move(s));
    return true;
  }

  bool ParseClass(Block* out) {
    int line = Line();
    Advance();  // class
    auto s = std::make_unique<ClassStmt>(line);
    if (!At(TokenKind::kName) || IsKeyword(Peek())) {
      FailHere();
      return false;
    }
    s->name = Advance().text;
    if (AcceptOp("(")) {
      NestingGuard guard(this);
      if (!guard.ok()) {
        FailNesting();
        return false;
      }
      while (!AtOp(")")) {
        if (AtOp("**") || (At(TokenKind::kName) && AtOp("=", 1))) {
          Fail("keyword arguments in class definitions (metaclass=...) are not supported by "
               "this interpreter");
          return false;
        }
        ExprPtr base = ParseTestOrStar();
        if (!base) return false;
        s->bases.push_back(std::move(base));
        if (!AcceptOp(",")) break;
      }
      if (!ExpectOp(")")) return false;
    }
    // A class body is not a function: `return` there is outside a function, loops restart.
    int saved_loops = loop_depth_, saved_functions = function_depth_;
    loop_depth_ = 0;
    function_depth_ = 0;
    bool ok = ParseBlock(&s->body, "class definition", line);
    loop_depth_ = saved_loops;
    function_depth_ = saved_functions;
    if (!ok) return false;
    out->push_back(std::move(s));
    return true;
  }

  bool ParseWith(Block* out) {
    int line = Line();
    Advance();  // with
    auto s = std::make_unique<WithStmt>(line);
    do {
      WithStmt::Item item;
      item.context = ParseTest();
      if (!item.context) return false;
      if (AcceptKeyword("as")) {
        item.target = ParseTargetExpr();
        if (!item.target) return false;
      }
      s->items.push_back(std::move(item));
      // CPython's limit of 20 nested blocks; each item nests (and recurses when run).
      if (s->items.size() > 20) {
        Fail("too many statically nested blocks", line);
        return false;
      }
    } while (AcceptOp(","));
    if (!ParseBlock(&s->body, "'with' statement", line)) return false;
    out->push_back(std::move(s));
    return true;
  }

  // The target after `with ... as`: a name, attribute, subscript or a tuple/list of them.
  ExprPtr ParseTargetExpr() {
    ExprPtr target = ParseBitOr();
    if (!target) return nullptr;
    if (!ValidateTarget(*target, "assign to")) return nullptr;
    return target;
  }

  bool ParseIf(Block* out) {
    int line = Line();
    Advance();  // if
    auto s = std::make_unique<IfStmt>(line);
    IfStmt::Branch first;
    first.test = ParseNamedTest();
    if (!first.test) return false;
    if (!ParseBlock(&first.body, "'if' statement", line)) return false;
    s->branches.push_back(std::move(first));
    while (AtKeyword("elif")) {
      int elif_line = Line();
      Advance();
      IfStmt::Branch b;
      b.test = ParseNamedTest();
      if (!b.test) return false;
      if (!ParseBlock(&b.body, "'elif' statement", elif_line)) return false;
      s->branches.push_back(std::move(b));
    }
    if (AtKeyword("else")) {
      int else_line = Line();
      Advance();
      if (!ParseBlock(&s->orelse, "'else' statement", else_line)) return false;
    }
    out->push_back(std::move(s));
    return true;
  }

  bool ParseWhile(Block* out) {
    int line = Line();
    Advance();
    auto s = std::make_unique<WhileStmt>(line);
    s->test = ParseNamedTest();
    if (!s->test) return false;
    ++loop_depth_;
    bool ok = ParseBlock(&s->body, "'while' statement", line);
    --loop_depth_;
    if (!ok) return false;
    if (AtKeyword("else")) {
      int else_line = Line();
      Advance();
      if (!ParseBlock(&s->orelse, "'else' statement", else_line)) return false;
    }
    out->push_back(std::move(s));
    return true;
  }

  bool ParseFor(Block* out) {
    int line = Line();
    Advance();
    auto s = std::make_unique<ForStmt>(line);
    s->target = ParseTargetList();
    if (!s->target) return false;
    if (!AcceptKeyword("in")) {
      FailHere();
      return false;
    }
    s->iter = ParseTestListStarExpr();
    if (!s->iter) return false;
    ++loop_depth_;
    bool ok = ParseBlock(&s->body, "'for' statement", line);
    --loop_depth_;
    if (!ok) return false;
    if (AtKeyword("else")) {
      int else_line = Line();
      Advance();
      if (!ParseBlock(&s->orelse, "'else' statement", else_line)) return false;
    }
    out->push_back(std::move(s));
    return true;
  }

  // Parameters up to (not including) `closer` (")" for def, ":" for lambda).
  bool ParseParams(std::vector<Param>* params, const char* closer, bool annotations) {
    absl::flat_hash_set<std::string> seen;
    bool seen_default = false, seen_star = false, seen_varkw = false;
    while (!AtOp(closer)) {
      Param p;
      if (AcceptOp("/")) {
        if (!AcceptOp(",") && !AtOp(closer)) {
          FailHere();
          return false;
        }
        continue;
      }
      if (seen_varkw) {
        Fail("arguments cannot follow var-keyword argument");
        return false;
      }
      if (AcceptOp("**")) {
        p.type = Param::Type::kVarKeywords;
        seen_varkw = true;
      } else if (AcceptOp("*")) {
        if (seen_star) {
          Fail("* argument may appear only once");
          return false;
        }
        seen_star = true;
        if (AtOp(",")) {  // Bare `*`: keyword-only marker.
          Advance();
          continue;
        }
        p.type = Param::Type::kVarArgs;
      } else if (seen_star) {
        p.type = Param::Type::kKeywordOnly;
      }
      if (!At(TokenKind::kName) || IsKeyword(Peek())) {
        FailHere();
        return false;
      }
      p.name = Advance().text;
      if (!seen.insert(p.name).second) {
        Fail(absl::StrCat("duplicate argument '", p.name, "' in function definition"));
        return false;
      }
      if (annotations && AcceptOp(":")) {
        if (!ParseTest()) return false;
      }
      if (AcceptOp("=")) {
        if (p.type == Param::Type::kVarArgs || p.type == Param::Type::kVarKeywords) {
          Fail("var-positional argument cannot have default value");
          return false;
        }
        p.default_value = ParseTest();
        if (!p.default_value) return false;
        if (p.type == Param::Type::kPositional) seen_default = true;
      } else if (p.type == Param::Type::kPositional && seen_default) {
        Fail("non-default argument follows default argument");
        return false;
      }
      params->push_back(std::move(p));
      if (!AcceptOp(",")) break;
    }
    return true;
  }

  bool ParseDef(Block* out) {
    int line = Line();
    Advance();  // def
    auto s = std::make_unique<DefStmt>(line);
    FunctionDef& def = *s->def;
    def.line = line;
    if (!At(TokenKind::kName) || IsKeyword(Peek())) {
      FailHere();
      return false;
    }
    def.name = Advance().text;
    if (!ExpectOp("(")) return false;
    if (!ParseParams(&def.params, ")", true)) return false;
    if (!ExpectOp(")")) return false;
    if (AcceptOp("->")) {
      if (!ParseTest()) return false;
    }
    int saved_loops = loop_depth_;
    loop_depth_ = 0;
    ++function_depth_;
    bool ok = ParseBlock(&def.body, "function definition", line);
    --function_depth_;
    loop_depth_ = saved_loops;
    if (!ok) return false;
    ScopeCollector collector(&def.scope);
    for (const auto& p : def.params) def.scope.locals.insert(p.name);
    collector.Block(def.body);
    for (const auto& g : def.scope.globals) {
      for (const auto& p : def.params) {
        if (p.name == g) {
          Fail(absl::StrCat("name '", g, "' is parameter and global"), line);
          return false;
        }
      }
    }
    collector.Finish();
    out->push_back(std::move(s));
    return true;
  }

  bool ParseDottedName(std::string* out) {
    if (!At(TokenKind::kName) || IsKeyword(Peek())) {
      FailHere();
      return false;
    }
    *out = Advance().text;
    while (AcceptOp(".")) {
      if (!At(TokenKind::kName)) {
        FailHere();
        return false;
      }
      absl::StrAppend(out, ".", Advance().text);
    }
    return true;
  }

  bool ParseImport(Block* out) {
    int line = Line();
    Advance();
    auto s = std::make_unique<ImportStmt>(line);
    do {
      ImportStmt::Alias a;
      if (!ParseDottedName(&a.module)) return false;
      a.as = a.module.substr(0, a.module.find('.'));
      if (AcceptKeyword("as")) {
        if (!At(TokenKind::kName) || IsKeyword(Peek())) {
          FailHere();
          return false;
        }
        a.as = Advance().text;
      }
      s->names.push_back(std::move(a));
    } while (AcceptOp(","));
    out->push_back(std::move(s));
    return true;
  }

  bool ParseFromImport(Block* out) {
    int line = Line();
    Advance();
    auto s = std::make_unique<ImportFromStmt>(line);
    if (AtOp(".") || AtOp("...")) {
      Fail("relative imports are not supported", line, ErrorType::kSyntaxError);
      return false;
    }
    if (!ParseDottedName(&s->module)) return false;
    if (!AcceptKeyword("import")) {
      FailHere();
      return false;
    }
    if (AcceptOp("*")) {
      if (function_depth_ > 0) {
        Fail("import * only allowed at module level", line);
        return false;
      }
      s->star = true;
    } else {
      bool paren = AcceptOp("(");
      do {
        if (paren && AtOp(")")) break;
        if (!At(TokenKind::kName) || IsKeyword(Peek())) {
          FailHere();
          return false;
        }
        std::string name = Advance().text;
        std::string as = name;
        if (AcceptKeyword("as")) {
          if (!At(TokenKind::kName) || IsKeyword(Peek())) {
            FailHere();
            return false;
          }
          as = Advance().text;
        }
        s->names.emplace_back(std::move(name), std::move(as));
      } while (AcceptOp(","));
      if (paren && !ExpectOp(")")) return false;
    }
    out->push_back(std::move(s));
    return true;
  }

  // ---- expressions ----

  // testlist_star_expr: one test (or starred) or a tuple of them.
  ExprPtr ParseTestListStarExpr() {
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
  ExprPtr ParseTargetList() {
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

  bool StartsExpression() const {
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

  ExprPtr ParseTestOrStar() {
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
  ExprPtr ParseNamedTest() {
    ExprPtr e = ParseTest();
    if (e && AtOp(":=")) {
      return Fail("assignment expressions (:=) are not supported by this interpreter");
    }
    return e;
  }

  ExprPtr ParseTest() {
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

  ExprPtr ParseTestNoCond() {  // Comprehension conditions: no unparenthesised ternary.
    NestingGuard guard(this);
    if (!guard.ok()) return FailNesting();
    if (AtKeyword("lambda")) return ParseLambda();
    return ParseOr();
  }

  ExprPtr ParseLambda() {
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

  ExprPtr ParseOr() {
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

  ExprPtr ParseAnd() {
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

  ExprPtr ParseNot() {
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

  bool AcceptCompareOp(CompareOp* op) {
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

  ExprPtr ParseComparison() {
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
  static int BinaryPrecedence(const Token& t, BinaryOp* op) {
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
  ExprPtr ParseBinary(int min_precedence) {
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

  ExprPtr ParseBitOr() { return ParseBinary(1); }

  ExprPtr ParseFactor() {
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

  ExprPtr ParsePower() {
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

  ExprPtr ParsePrimary() {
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

  ExprPtr ParseCall(ExprPtr func) {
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

  ExprPtr ParseSubscriptList() {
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

  ExprPtr ParseSubscript() {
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
  ExprPtr ParseComprehension(CompExpr::Type type, ExprPtr element, ExprPtr value, int line) {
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

  ExprPtr ParseAtom() {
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
  ExprPtr ParseSetDisplay(ExprPtr first, int line) {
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

  // Adjacent string literals concatenate; any f-string among them makes the whole an f-string.
  ExprPtr ParseStrings() {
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

  bool AddLiteral(absl::string_view raw_text, bool raw, int line, FStringExpr* out) {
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
  bool ParseFStringBody(absl::string_view body, bool raw, int body_line, FStringExpr* out) {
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

  ExprPtr ParseSubExpression(absl::string_view text, int line) {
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

  std::vector<Token> tokens_;
  size_t pos_ = 0;
  int line_offset_;
  int nesting_;
  int loop_depth_ = 0;
  int function_depth_ = 0;
  bool failed_ = false;
  ScriptError error_;
};

}  // namespace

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
      Parser parser(std::move(lexed.tokens), 0, 0);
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
  Parser parser(std::move(lexed.tokens), 0, 0);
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
