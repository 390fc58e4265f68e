// The parser's statements: simple and compound statements, blocks, targets, function and class
// definitions, imports; and the scope collection of function bodies.
#include <utility>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "sim_worker/script/lexer.h"
#include "sim_worker/script/parser_internal.h"

namespace uavfarm::script::internal {

namespace {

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

}  // namespace

bool Parser::ParseStatement(Block* out) {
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

bool Parser::ParseSimpleStatements(Block* out) {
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

bool Parser::ParseSmallStatement(Block* out) {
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

bool Parser::ParseExprStatement(Block* out) {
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

std::string Parser::DescribeExpr(const Expr& e) {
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

bool Parser::ValidateTarget(const Expr& e, const char* verb) {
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

bool Parser::ParseBlock(Block* out, const char* what, int header_line) {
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
bool Parser::ParseDecorated(Block* out) {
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

bool Parser::ParseTry(Block* out) {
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

bool Parser::ParseClass(Block* out) {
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

bool Parser::ParseWith(Block* out) {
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
ExprPtr Parser::ParseTargetExpr() {
  ExprPtr target = ParseBitOr();
  if (!target) return nullptr;
  if (!ValidateTarget(*target, "assign to")) return nullptr;
  return target;
}

bool Parser::ParseIf(Block* out) {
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

bool Parser::ParseWhile(Block* out) {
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

bool Parser::ParseFor(Block* out) {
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
bool Parser::ParseParams(std::vector<Param>* params, const char* closer, bool annotations) {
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

bool Parser::ParseDef(Block* out) {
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

bool Parser::ParseDottedName(std::string* out) {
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

bool Parser::ParseImport(Block* out) {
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

bool Parser::ParseFromImport(Block* out) {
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

}  // namespace uavfarm::script::internal
