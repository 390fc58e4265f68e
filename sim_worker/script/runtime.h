// Internal to the interpreter: runtime objects (functions, builtins, modules, scopes) and the
// Evaluator that walks the tree. Not part of the library's public API.
#ifndef UAVFARM_SIM_WORKER_SCRIPT_RUNTIME_H_
#define UAVFARM_SIM_WORKER_SCRIPT_RUNTIME_H_

#include <cstdint>
#include <string>

#include "absl/strings/string_view.h"
#include <string_view>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "sim_worker/script/ast.h"
#include "sim_worker/script/errors.h"
#include "sim_worker/script/interpreter.h"
#include "sim_worker/script/limits.h"
#include "sim_worker/script/skill_host.h"
#include "sim_worker/script/value.h"

namespace uavfarm::script {
class Session;
}  // namespace uavfarm::script

namespace uavfarm::script::internal {

using Args = std::vector<Value>;
using Kwargs = std::vector<std::pair<std::string, Value>>;
class Evaluator;
using BuiltinFn = bool (*)(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
using MethodFn = bool (*)(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs,
                          Value* out);

// A builtin function or type (int, str, ...: callable, and usable with isinstance).
class BuiltinObj : public Object {
 public:
  BuiltinObj(std::string n, BuiltinFn f, bool type)
      : Object(Kind::kBuiltin), name(std::move(n)), fn(f), is_type(type) {}
  std::string name;
  BuiltinFn fn;
  bool is_type;
};

// `obj.method` of a builtin type (fn set), of the skill host (fn null, func None), or of an
// instance of a script class (func: the function, called with self first).
class BoundMethodObj : public Object {
 public:
  BoundMethodObj(Value s, std::string n, MethodFn f)
      : Object(Kind::kBoundMethod), self(std::move(s)), name(std::move(n)), fn(f) {}
  BoundMethodObj(Value s, std::string n, Value function)
      : Object(Kind::kBoundMethod), self(std::move(s)), name(std::move(n)), fn(nullptr),
        func(std::move(function)) {}
  void ClearReferences() override {
    self = Value();
    func = Value();
  }
  Value self;
  std::string name;
  MethodFn fn;
  Value func;
};

// `super()`: attribute lookup on `self` that starts at the base of `start`.
class SuperObj : public Object {
 public:
  SuperObj(Value start_class, Value s)
      : Object(Kind::kSuper), start(std::move(start_class)), self(std::move(s)) {}
  void ClearReferences() override {
    start = Value();
    self = Value();
  }
  Value start;
  Value self;
};

class ModuleObj : public Object {
 public:
  explicit ModuleObj(std::string n) : Object(Kind::kModule), name(std::move(n)) {}
  std::string name;
  std::vector<std::pair<std::string, Value>> ordered;  // For `from math import *`.
  absl::flat_hash_map<std::string, Value> attrs;
};

class SkillHostObj : public Object {
 public:
  explicit SkillHostObj(SkillHost* h) : Object(Kind::kSkillHost), host(h) {}
  SkillHost* host;
};

// Variables of the module, of one function call, of one comprehension, or of a class body
// while it runs (functions defined there do not see it, as in Python).
class ScopeObj : public Object {
 public:
  enum class Type { kModule, kFunction, kComprehension, kClass };
  ScopeObj(Type t, const ScopeInfo* i, ScopeObj* p)
      : Object(Kind::kScope), type(t), info(i), parent(p) {
    if (parent != nullptr) parent->IncRef();
  }
  ~ScopeObj() override { DropParent(); }
  void ClearReferences() override {
    vars.clear();
    DropParent();
  }
  void DropParent() {
    if (parent != nullptr) {
      ScopeObj* p = parent;
      parent = nullptr;
      p->DecRef();
    }
  }
  Type type;
  const ScopeInfo* info;  // Function scopes only.
  ScopeObj* parent;       // Counted reference; null for the module.
  absl::flat_hash_map<std::string, Value> vars;
};

class FunctionObj : public Object {
 public:
  FunctionObj(const FunctionDef* d, ScopeObj* c) : Object(Kind::kFunction), def(d), closure(c) {
    closure->IncRef();
  }
  ~FunctionObj() override { DropClosure(); }
  void ClearReferences() override {
    defaults.clear();
    owner = Value();
    DropClosure();
  }
  void DropClosure() {
    if (closure != nullptr) {
      ScopeObj* c = closure;
      closure = nullptr;
      c->DecRef();
    }
  }
  const FunctionDef* def;
  ScopeObj* closure;            // Defining scope (the module scope for top-level functions).
  std::vector<Value> defaults;  // Per parameter; meaningful where has_default.
  std::vector<bool> has_default;
  Value owner;  // The class whose body defined it (for `super()`), or None.
};

// Length of a str in code points.
int64_t StrLength(const std::string& s);

// ---- builtins (builtins.cc, builtin_classes.cc, math_module.cc, methods.cc) ----
// The builtin namespace (immortal values, shared by all runs).
const absl::flat_hash_map<std::string, Value>& Builtins();
// The `math` module (immortal).
const Value& MathModule();
// Method `name` of builtin values of `kind`, or null.
MethodFn FindMethod(Kind kind, absl::string_view name);
// Method `name` of sets (objects.cc), or null.
MethodFn FindSetMethod(absl::string_view name);
// The builtin type object for isinstance checks, by name ("int", ...).
bool IsInstanceOfBuiltinType(const Value& v, const BuiltinObj& type);
// The builtin class `object` and the builtin exception class of each ErrorType (immortal).
const Value& ObjectClass();
const Value& ExceptionClass(ErrorType type);
// The ErrorType of an exception class: its own or its nearest builtin base's (kException when
// that base has none, e.g. Exception itself).
ErrorType ErrorTypeOfClass(const ClassObj* cls);
// Methods builtin classes give their instances: BaseException.__init__ / __str__ / __repr__,
// object.__init__. Null when there is none.
MethodFn FindBuiltinClassMethod(const ClassObj* cls, absl::string_view name);

// Walks one run of a program. All evaluation functions return false after recording the error
// (the first error wins); callers propagate false.
class Evaluator {
 public:
  friend class script::Session;  // Runs snippets in one persistent namespace (session.h).
  Evaluator(const Limits& limits, SkillHost* host);
  ~Evaluator();

  RunResult Run(const Program& program);

  // ---- services for builtins ----
  // Raises a Python exception of `type` (catchable by `try`, except for the types of the
  // sandbox's limits: TimeoutError, MemoryError and RecursionError).
  bool Fail(ErrorType type, std::string message);
  // A sandbox limit or a host failure: stops the run; no `except` or `finally` runs.
  bool FailFatal(ErrorType type, std::string message);
  // KeyError(key), with the key kept for `except KeyError as e` (e.args[0]).
  bool FailKeyError(const Value& key);
  // Raises an exception instance (`raise`).
  bool Raise(const Value& exception);
  bool Charge(uint64_t steps);
  bool Call(const Value& callee, Args& args, Kwargs& kwargs, Value* out);
  bool Repr(const Value& v, std::string* out);
  bool Str(const Value& v, std::string* out);
  bool Equal(const Value& a, const Value& b, bool* out);
  bool Less(const Value& a, const Value& b, bool* out);
  bool Truthy(const Value& v) const;
  // Materialises an iterable (list, tuple, str, dict keys, range) into *out.
  bool Collect(const Value& iterable, std::vector<Value>* out);
  bool CheckContainerSize(uint64_t n, absl::string_view what);
  bool CheckStringSize(uint64_t n);
  bool CheckHashable(const Value& key);
  bool Format(const Value& v, absl::string_view spec, std::string* out);
  bool Sort(std::vector<Value>* items, const Value& key_fn, bool reverse);
  void Print(absl::string_view text);
  Value NewList(std::vector<Value> items);
  Value NewTuple(std::vector<Value> items);
  // Adds to a set, checking hashability and the container limit.
  bool SetAdd(SetObj* set, const Value& key);
  // set(iterable) into the empty *out, as CPython's set_update_internal.
  bool UpdateSet(SetObj* out, const Value& iterable);
  // Calls a class: creates the instance and runs __init__.
  bool Instantiate(const Value& cls, Args& args, Kwargs& kwargs, Value* out);
  // super() / super(cls, obj).
  bool Super(Args& args, Value* out);
  const Limits& limits() const { return limits_; }
  int line() const { return line_; }

 private:
  enum class Flow { kNormal, kBreak, kContinue, kReturn, kError };
  class Iter;
  // An exception taken out of the run's error state while `except`/`finally`/`__exit__` run.
  struct PendingError {
    ScriptError error;
    Value exception;  // The instance, when one exists (raised by the script or materialised).
    Value key;        // KeyError raised by the interpreter: the missing key.
  };

  bool Step();
  bool CheckNativeStack();

  Flow ExecBlock(const Block& block);
  Flow ExecStmt(const Stmt& s);
  Flow ExecFor(const ForStmt& s);
  Flow ExecWhile(const WhileStmt& s);
  Flow ExecTry(const TryStmt& s);
  Flow ExecWith(const WithStmt& s, size_t item);
  bool ExecRaise(const RaiseStmt& s);
  bool ExecClass(const ClassStmt& s);
  // ImportError's subclass ModuleNotFoundError, as CPython raises for an unknown module.
  bool FailModuleNotFound(std::string message);
  // The current error, if it may be caught, moved out of the error state (failed_ cleared).
  bool TakeCatchableError(PendingError* out);
  void RestoreError(PendingError error);
  // The instance for a pending error (created for errors the interpreter raised).
  bool ExceptionInstance(PendingError* error, Value* out);
  bool ExceptionMatches(const Value& exception, const Value& spec, bool* out);
  bool ExecImport(const ImportStmt& s);
  bool ExecImportFrom(const ImportFromStmt& s);
  bool ExecDel(const Expr& target);
  bool ExecAugAssign(const AugAssignStmt& s);

  bool Eval(const Expr& e, Value* out);
  bool EvalCall(const CallExpr& e, Value* out);
  bool EvalArgs(const CallExpr& e, Args* args, Kwargs* kwargs);
  bool EvalFString(const FStringExpr& e, std::string* out);
  bool EvalComp(const CompExpr& e, Value* out);
  bool EvalCompClause(const CompExpr& e, size_t clause, std::vector<Value>* list, DictObj* dict,
                      SetObj* set);
  bool EvalCompare(const CompareExpr& e, Value* out);
  bool EvalSequence(const SequenceExpr& e, std::vector<Value>* out);
  bool EvalDict(const DictExpr& e, Value* out);
  bool EvalSet(const SequenceExpr& e, Value* out);
  bool SetOp(script::BinaryOp op, const Value& a, const Value& b, Value* out, bool in_place);
  bool SetOpInto(script::BinaryOp op, const Value& a, const Value& b, Value* out, bool in_place);
  bool SetCompare(script::CompareOp op, const Value& a, const Value& b, bool* out);

  bool Assign(const Expr& target, Value value);
  bool AssignName(const std::string& name, Value value);
  bool Lookup(const std::string& name, Value* out);

  bool GetAttr(const Value& obj, const std::string& name, Value* out);
  bool GetObjectAttr(const Value& obj, const std::string& name, Value* out);  // Classes, instances.
  // str()/repr() of an instance: its class's `method` (__str__ or __repr__) or the default.
  bool InstanceText(const Value& v, const char* method, std::string* out);
  bool SetAttr(const Value& obj, const std::string& name, Value value);
  bool DelAttr(const Value& obj, const std::string& name);
  // `name` found on a class (or above `start` for super()), bound to `self` when a function.
  bool BindClassAttr(const ClassObj* cls, const Value& self, const std::string& name, Value* out,
                     bool* found);
  bool GetItem(const Value& obj, const Value& index, Value* out);
  bool SetItem(const Value& obj, const Value& index, Value value);
  bool DelItem(const Value& obj, const Value& index);
  bool GetSlice(const Value& obj, const Value& lower, const Value& upper, const Value& step,
                Value* out);
  bool EvalSliceBounds(const SliceExpr& s, Value* lower, Value* upper, Value* step);

  bool BinaryOp(script::BinaryOp op, const Value& a, const Value& b, Value* out,
                bool in_place = false);
  bool IntOp(script::BinaryOp op, int64_t a, int64_t b, Value* out);
  bool FloatOp(script::BinaryOp op, double a, double b, Value* out);
  bool UnaryOp(script::UnaryOp op, const Value& v, Value* out);
  bool Contains(const Value& container, const Value& item, bool* out);
  bool CompareOp(script::CompareOp op, const Value& a, const Value& b, bool* out);
  bool EqualDepth(const Value& a, const Value& b, int depth, bool* out);
  bool LessDepth(const Value& a, const Value& b, int depth, bool* out);
  bool ReprDepth(const Value& v, std::string* out, int depth);
  bool PercentFormat(const std::string& fmt, const Value& args, Value* out);

  bool CallFunction(FunctionObj* f, Args& args, Kwargs& kwargs, Value* out);
  bool BindArguments(FunctionObj* f, Args& args, Kwargs& kwargs, ScopeObj* scope);
  bool CallSkill(SkillHost* host, const std::string& method, Args& args, Kwargs& kwargs,
                 Value* out);
  bool MakeFunction(const FunctionDef& def, Value* out);

  Heap heap_;
  Heap::Activation activation_;
  const Limits& limits_;
  SkillHost* host_;
  RunResult result_;
  bool failed_ = false;
  int line_ = 0;
  uint32_t call_depth_ = 0;
  uintptr_t stack_base_ = 0;
  ScopeObj* globals_ = nullptr;  // Counted.
  ScopeObj* current_ = nullptr;  // Not counted (the call holds its scope).
  Value return_value_;
  std::vector<const Object*> repr_stack_;
  bool error_fatal_ = false;       // The recorded error may not be caught.
  Value raised_;                   // The instance of the recorded error, when it has one.
  Value error_key_;                // The key of a recorded KeyError.
  std::vector<PendingError> handling_;  // Exceptions whose `except` blocks are running.
  FunctionObj* current_function_ = nullptr;  // The script function running (for super()).
  // Session's exec() locals: visible to top-level code only, never to nested scopes.
  ScopeObj* exec_locals_ = nullptr;
};

}  // namespace uavfarm::script::internal

#endif  // UAVFARM_SIM_WORKER_SCRIPT_RUNTIME_H_
