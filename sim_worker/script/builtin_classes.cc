// The builtin classes: `object` and the exception hierarchy, and the methods they give their
// instances (BaseException.__init__/__str__/__repr__, object.__init__/__str__/__repr__).

#include "absl/strings/str_cat.h"
#include "sim_worker/script/builtins_internal.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {

namespace {

struct ClassSpec {
  const char* name;
  const char* base;  // Null for object.
  int error_type = 0;    // ErrorType, or -1.
};

constexpr int E(ErrorType t) { return static_cast<int>(t); }

// CPython 3.11's hierarchy, restricted to what a script can meet here.
constexpr ClassSpec kClasses[] = {
    {"object", nullptr, -1},
    {"BaseException", "object", -1},
    {"Exception", "BaseException", E(ErrorType::kException)},
    {"KeyboardInterrupt", "BaseException", -1},
    {"ArithmeticError", "Exception", -1},
    {"ZeroDivisionError", "ArithmeticError", E(ErrorType::kZeroDivisionError)},
    {"OverflowError", "ArithmeticError", E(ErrorType::kOverflowError)},
    {"AssertionError", "Exception", E(ErrorType::kAssertionError)},
    {"AttributeError", "Exception", E(ErrorType::kAttributeError)},
    {"ImportError", "Exception", E(ErrorType::kImportError)},
    {"ModuleNotFoundError", "ImportError", -1},
    {"LookupError", "Exception", -1},
    {"IndexError", "LookupError", E(ErrorType::kIndexError)},
    {"KeyError", "LookupError", E(ErrorType::kKeyError)},
    {"MemoryError", "Exception", E(ErrorType::kMemoryError)},
    {"NameError", "Exception", E(ErrorType::kNameError)},
    {"UnboundLocalError", "NameError", E(ErrorType::kUnboundLocalError)},
    {"OSError", "Exception", -1},
    {"TimeoutError", "OSError", E(ErrorType::kTimeoutError)},
    {"RuntimeError", "Exception", E(ErrorType::kRuntimeError)},
    {"NotImplementedError", "RuntimeError", -1},
    {"RecursionError", "RuntimeError", E(ErrorType::kRecursionError)},
    {"StopIteration", "Exception", -1},
    {"SyntaxError", "Exception", E(ErrorType::kSyntaxError)},
    {"IndentationError", "SyntaxError", E(ErrorType::kIndentationError)},
    {"TypeError", "Exception", E(ErrorType::kTypeError)},
    {"ValueError", "Exception", E(ErrorType::kValueError)},
};

struct ClassTable {
  Value object;
  absl::flat_hash_map<int, Value> by_error_type;
  const ClassObj* key_error = nullptr;
};

ClassTable& Classes() {
  static ClassTable* table = new ClassTable();
  return *table;
}

}  // namespace

void AddClasses(BuiltinTable* t) {
  ClassTable& classes = Classes();
  for (const ClassSpec& spec : kClasses) {
    Value base = spec.base == nullptr ? Value() : t->names.at(spec.base);
    auto* cls = new ClassObj(spec.name, base);
    cls->builtin = true;
    cls->error_type = spec.error_type;
    cls->exception = std::string(spec.name) == "BaseException" ||
                     (base.kind() == Kind::kClass && base.cls()->exception);
    Value v = MakeImmortal(cls);
    t->names[spec.name] = v;
    if (spec.error_type >= 0) classes.by_error_type[spec.error_type] = v;
    if (spec.base == nullptr) classes.object = v;
    if (std::string(spec.name) == "KeyError") classes.key_error = cls;
  }
}

namespace {

bool ExceptionInit(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!kwargs.empty()) {
    return ev.Fail(ErrorType::kTypeError,
                   absl::StrCat(self.TypeName(), "() takes no keyword arguments"));
  }
  self.instance()->SetAttr("args", ev.NewTuple(args));
  *out = Value();
  return true;
}

// The exception's args (a tuple unless the script stored something else there).
std::vector<Value> ExceptionArgs(const Value& self) {
  const auto& attrs = self.instance()->attrs;
  auto it = attrs.find("args");
  if (it == attrs.end()) return {};
  if (it->second.is_tuple() || it->second.is_list()) return it->second.items();
  return {it->second};
}

bool ExceptionStr(Evaluator& ev, const Value& self, Args&, Kwargs&, Value* out) {
  std::vector<Value> items = ExceptionArgs(self);
  std::string text;
  if (items.size() == 1) {
    const bool key_error = self.instance()->class_obj()->IsSubclassOf(Classes().key_error);
    if (!(key_error ? ev.Repr(items[0], &text) : ev.Str(items[0], &text))) return false;
  } else if (!items.empty()) {
    if (!ev.Repr(ev.NewTuple(std::move(items)), &text)) return false;
  }
  *out = Value::Str(std::move(text));
  return true;
}

bool ExceptionRepr(Evaluator& ev, const Value& self, Args&, Kwargs&, Value* out) {
  std::vector<Value> items = ExceptionArgs(self);
  std::string text;
  if (!ev.Repr(ev.NewTuple(items), &text)) return false;
  if (items.size() == 1) text.erase(text.size() - 2, 1);  // "('x',)" -> "('x')"
  *out = Value::Str(absl::StrCat(self.TypeName(), text));
  return true;
}

bool ObjectInit(Evaluator& ev, const Value&, Args& args, Kwargs& kwargs, Value* out) {
  if (!args.empty() || !kwargs.empty()) {
    return ev.Fail(ErrorType::kTypeError,
                   "object.__init__() takes exactly one argument (the instance to initialize)");
  }
  *out = Value();
  return true;
}

bool ObjectStr(Evaluator& ev, const Value& self, Args&, Kwargs&, Value* out) {
  std::string text;
  if (!ev.Repr(self, &text)) return false;
  *out = Value::Str(std::move(text));
  return true;
}

// CPython adds " at 0x…", an address; it would make every output differ run to run.
bool ObjectRepr(Evaluator&, const Value& self, Args&, Kwargs&, Value* out) {
  *out = Value::Str(absl::StrCat("<__main__.", self.TypeName(), " object>"));
  return true;
}

}  // namespace

const Value& ObjectClass() {
  Table();
  return Classes().object;
}

const Value& ExceptionClass(ErrorType type) {
  Table();
  const auto& by_type = Classes().by_error_type;
  auto it = by_type.find(static_cast<int>(type));
  if (it == by_type.end()) it = by_type.find(static_cast<int>(ErrorType::kException));
  return it->second;
}

ErrorType ErrorTypeOfClass(const ClassObj* cls) {
  for (const ClassObj* c = cls; c != nullptr; c = c->base_class()) {
    if (c->builtin && c->error_type >= 0) return static_cast<ErrorType>(c->error_type);
  }
  return ErrorType::kException;
}

MethodFn FindBuiltinClassMethod(const ClassObj* cls, absl::string_view name) {
  if (cls->name == "BaseException") {
    if (name == "__init__") return ExceptionInit;
    if (name == "__str__") return ExceptionStr;
    if (name == "__repr__") return ExceptionRepr;
    return nullptr;
  }
  if (cls->name == "object") {
    if (name == "__init__") return ObjectInit;
    if (name == "__str__") return ObjectStr;
    if (name == "__repr__") return ObjectRepr;
  }
  return nullptr;
}

}  // namespace uavfarm::script::internal
