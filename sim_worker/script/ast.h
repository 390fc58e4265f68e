// Syntax tree of the Python subset, produced by the parser and walked by the interpreter.
//
// Nodes are plain structs owned through unique_ptr by their parent; a Program owns the whole
// tree. Every node carries its 1-based source line. The parser bounds the tree's depth, so
// recursive walks (evaluation, destruction) cannot exhaust the native stack.
#ifndef UAVFARM_SIM_WORKER_SCRIPT_AST_H_
#define UAVFARM_SIM_WORKER_SCRIPT_AST_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/container/flat_hash_set.h"
#include "sim_worker/script/value.h"

namespace uavfarm::script {

enum class ExprKind : uint8_t {
  kConst,      // ConstExpr
  kName,       // NameExpr
  kFString,    // FStringExpr
  kList,       // SequenceExpr
  kTuple,      // SequenceExpr
  kDict,       // DictExpr
  kSet,        // SequenceExpr (a set display: `{a, b}`)
  kComp,       // CompExpr (list/set/dict comprehension, generator expression)
  kAttribute,  // AttributeExpr
  kSubscript,  // SubscriptExpr
  kSlice,      // SliceExpr (only inside a subscript)
  kCall,       // CallExpr
  kUnary,      // UnaryExpr
  kBinary,     // BinaryExpr
  kBoolOp,     // BoolOpExpr
  kCompare,    // CompareExpr
  kIfExp,      // IfExpExpr
  kLambda,     // LambdaExpr
  kStarred,    // StarredExpr (call arguments, assignment targets, displays)
};

struct Expr {
  Expr(ExprKind k, int l) : kind(k), line(l) {}
  virtual ~Expr() = default;
  ExprKind kind;
  int line;
  int depth = 1;  // Height of this subtree.
};
using ExprPtr = std::unique_ptr<Expr>;

struct ConstExpr : Expr {
  ConstExpr(int l, Value v);
  ~ConstExpr() override;
  Value value;  // Heap constants (strings) are immortal; freed here.
};

struct NameExpr : Expr {
  NameExpr(int l, std::string n) : Expr(ExprKind::kName, l), name(std::move(n)) {}
  std::string name;
};

struct FStringExpr : Expr {
  explicit FStringExpr(int l) : Expr(ExprKind::kFString, l) {}
  struct Part {
    std::string literal;  // Used when expr is null.
    ExprPtr expr;
    char conversion = 0;  // 0, 'r', 's' or 'a'.
    std::unique_ptr<FStringExpr> spec;  // Format spec (itself an f-string), may be null.
    std::string debug_text;             // f"{x=}": the "x=" text.
  };
  std::vector<Part> parts;
};

struct SequenceExpr : Expr {
  SequenceExpr(ExprKind k, int l) : Expr(k, l) {}
  std::vector<ExprPtr> elements;
};

struct DictExpr : Expr {
  explicit DictExpr(int l) : Expr(ExprKind::kDict, l) {}
  std::vector<ExprPtr> keys;  // A null key means `**values[i]`.
  std::vector<ExprPtr> values;
};

struct CompExpr : Expr {
  enum class Type { kList, kDict, kGenerator, kSet };
  CompExpr(int l, Type t) : Expr(ExprKind::kComp, l), type(t) {}
  struct Clause {
    ExprPtr target;
    ExprPtr iter;
    std::vector<ExprPtr> conditions;
  };
  Type type;
  ExprPtr element;  // Value (or key for dicts).
  ExprPtr value;    // Dicts only.
  std::vector<Clause> clauses;
};

struct AttributeExpr : Expr {
  AttributeExpr(int l, ExprPtr o, std::string n)
      : Expr(ExprKind::kAttribute, l), object(std::move(o)), name(std::move(n)) {}
  ExprPtr object;
  std::string name;
};

struct SubscriptExpr : Expr {
  SubscriptExpr(int l, ExprPtr o, ExprPtr i)
      : Expr(ExprKind::kSubscript, l), object(std::move(o)), index(std::move(i)) {}
  ExprPtr object;
  ExprPtr index;
};

struct SliceExpr : Expr {
  explicit SliceExpr(int l) : Expr(ExprKind::kSlice, l) {}
  ExprPtr lower, upper, step;  // Each may be null.
};

struct CallExpr : Expr {
  CallExpr(int l, ExprPtr f) : Expr(ExprKind::kCall, l), func(std::move(f)) {}
  struct Keyword {
    std::string name;  // Empty for `**mapping`.
    ExprPtr value;
  };
  ExprPtr func;
  std::vector<ExprPtr> args;  // May contain StarredExpr.
  std::vector<Keyword> keywords;
};

enum class UnaryOp : uint8_t { kNeg, kPos, kInvert, kNot };
struct UnaryExpr : Expr {
  UnaryExpr(int l, UnaryOp o, ExprPtr e) : Expr(ExprKind::kUnary, l), op(o), operand(std::move(e)) {}
  UnaryOp op;
  ExprPtr operand;
};

enum class BinaryOp : uint8_t {
  kAdd, kSub, kMul, kDiv, kFloorDiv, kMod, kPow, kMatMul,
  kLShift, kRShift, kBitAnd, kBitOr, kBitXor,
};
const char* BinaryOpSymbol(BinaryOp op);

struct BinaryExpr : Expr {
  BinaryExpr(int l, BinaryOp o, ExprPtr a, ExprPtr b)
      : Expr(ExprKind::kBinary, l), op(o), left(std::move(a)), right(std::move(b)) {}
  BinaryOp op;
  ExprPtr left, right;
};

struct BoolOpExpr : Expr {
  BoolOpExpr(int l, bool is_and) : Expr(ExprKind::kBoolOp, l), is_and(is_and) {}
  bool is_and;
  std::vector<ExprPtr> values;
};

enum class CompareOp : uint8_t { kEq, kNe, kLt, kLe, kGt, kGe, kIn, kNotIn, kIs, kIsNot };

struct CompareExpr : Expr {
  explicit CompareExpr(int l) : Expr(ExprKind::kCompare, l) {}
  ExprPtr left;
  std::vector<CompareOp> ops;
  std::vector<ExprPtr> comparators;
};

struct IfExpExpr : Expr {
  explicit IfExpExpr(int l) : Expr(ExprKind::kIfExp, l) {}
  ExprPtr test, body, orelse;
};

struct StarredExpr : Expr {
  StarredExpr(int l, ExprPtr v) : Expr(ExprKind::kStarred, l), value(std::move(v)) {}
  ExprPtr value;
};

// ---- statements -------------------------------------------------------------------------------

enum class StmtKind : uint8_t {
  kExpr, kAssign, kAugAssign, kIf, kWhile, kFor, kBreak, kContinue, kPass, kReturn, kDef,
  kGlobal, kNonlocal, kImport, kImportFrom, kDel, kAssert, kTry, kRaise, kClass, kWith,
};

struct Stmt {
  Stmt(StmtKind k, int l) : kind(k), line(l) {}
  virtual ~Stmt() = default;
  StmtKind kind;
  int line;
};
using StmtPtr = std::unique_ptr<Stmt>;
using Block = std::vector<StmtPtr>;

struct ExprStmt : Stmt {
  ExprStmt(int l, ExprPtr e) : Stmt(StmtKind::kExpr, l), value(std::move(e)) {}
  ExprPtr value;
};

struct AssignStmt : Stmt {
  explicit AssignStmt(int l) : Stmt(StmtKind::kAssign, l) {}
  std::vector<ExprPtr> targets;  // a = b = value
  ExprPtr value;
};

struct AugAssignStmt : Stmt {
  AugAssignStmt(int l, BinaryOp o) : Stmt(StmtKind::kAugAssign, l), op(o) {}
  BinaryOp op;
  ExprPtr target;
  ExprPtr value;
};

struct IfStmt : Stmt {
  explicit IfStmt(int l) : Stmt(StmtKind::kIf, l) {}
  struct Branch {  // `if` then each `elif`, kept flat so long chains do not nest.
    ExprPtr test;
    Block body;
  };
  std::vector<Branch> branches;
  Block orelse;
};

struct WhileStmt : Stmt {
  explicit WhileStmt(int l) : Stmt(StmtKind::kWhile, l) {}
  ExprPtr test;
  Block body;
  Block orelse;
};

struct ForStmt : Stmt {
  explicit ForStmt(int l) : Stmt(StmtKind::kFor, l) {}
  ExprPtr target;
  ExprPtr iter;
  Block body;
  Block orelse;
};

struct SimpleStmt : Stmt {  // break, continue, pass
  SimpleStmt(StmtKind k, int l) : Stmt(k, l) {}
};

struct ReturnStmt : Stmt {
  explicit ReturnStmt(int l) : Stmt(StmtKind::kReturn, l) {}
  ExprPtr value;  // May be null.
};

struct Param {
  enum class Type { kPositional, kVarArgs, kKeywordOnly, kVarKeywords };
  std::string name;
  Type type = Type::kPositional;
  ExprPtr default_value;  // May be null.
};

// What a function body does with names, resolved at parse time as Python does: a name bound
// anywhere in the body is local to the whole body unless declared global or nonlocal.
struct ScopeInfo {
  absl::flat_hash_set<std::string> locals;
  absl::flat_hash_set<std::string> globals;
  absl::flat_hash_set<std::string> nonlocals;
};

struct FunctionDef {
  // The one decorator supported, on methods: @staticmethod, @classmethod or @property.
  enum class Decorator : uint8_t { kNone, kStaticMethod, kClassMethod, kProperty };
  std::string name;  // "<lambda>" for lambdas.
  int line = 0;
  Decorator decorator = Decorator::kNone;
  std::vector<Param> params;
  Block body;             // def
  ExprPtr lambda_body;    // lambda
  ScopeInfo scope;
};

struct DefStmt : Stmt {
  explicit DefStmt(int l) : Stmt(StmtKind::kDef, l), def(std::make_unique<FunctionDef>()) {}
  std::unique_ptr<FunctionDef> def;
};

struct LambdaExpr : Expr {
  explicit LambdaExpr(int l) : Expr(ExprKind::kLambda, l), def(std::make_unique<FunctionDef>()) {}
  std::unique_ptr<FunctionDef> def;
};

struct NamesStmt : Stmt {  // global, nonlocal
  NamesStmt(StmtKind k, int l) : Stmt(k, l) {}
  std::vector<std::string> names;
};

struct ImportStmt : Stmt {
  explicit ImportStmt(int l) : Stmt(StmtKind::kImport, l) {}
  struct Alias {
    std::string module;  // Dotted name as written.
    std::string as;      // Bound name.
  };
  std::vector<Alias> names;
};

struct ImportFromStmt : Stmt {
  explicit ImportFromStmt(int l) : Stmt(StmtKind::kImportFrom, l) {}
  std::string module;
  bool star = false;
  std::vector<std::pair<std::string, std::string>> names;  // (name, as)
};

struct DelStmt : Stmt {
  explicit DelStmt(int l) : Stmt(StmtKind::kDel, l) {}
  std::vector<ExprPtr> targets;
};

struct AssertStmt : Stmt {
  explicit AssertStmt(int l) : Stmt(StmtKind::kAssert, l) {}
  ExprPtr test;
  ExprPtr message;  // May be null.
};

struct TryStmt : Stmt {
  explicit TryStmt(int l) : Stmt(StmtKind::kTry, l) {}
  struct Handler {
    int line = 0;
    ExprPtr type;      // Null for a bare `except:`.
    std::string name;  // `as name`; empty when absent.
    Block body;
  };
  Block body;
  std::vector<Handler> handlers;
  Block orelse;
  Block finalbody;
};

struct RaiseStmt : Stmt {
  explicit RaiseStmt(int l) : Stmt(StmtKind::kRaise, l) {}
  ExprPtr exception;  // Null for a bare `raise` (re-raise).
  ExprPtr cause;      // `from cause`; may be null.
};

struct ClassStmt : Stmt {
  explicit ClassStmt(int l) : Stmt(StmtKind::kClass, l) {}
  std::string name;
  std::vector<ExprPtr> bases;
  Block body;
};

struct WithStmt : Stmt {
  explicit WithStmt(int l) : Stmt(StmtKind::kWith, l) {}
  struct Item {
    ExprPtr context;
    ExprPtr target;  // May be null.
  };
  std::vector<Item> items;  // `with a, b:` is `with a: with b:`.
  Block body;
};

// A parsed script.
struct Program {
  Block body;
};

}  // namespace uavfarm::script

#endif  // UAVFARM_SIM_WORKER_SCRIPT_AST_H_
