#include "sim_worker/script/interpreter.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "sim_worker/script/parser.h"
#include "sim_worker/script/interpreter_internal.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script {

RunResult Interpreter::Run(const Program& program, SkillHost* aw) const {
  internal::Evaluator evaluator(limits_, aw);
  return evaluator.Run(program);
}

RunResult Interpreter::Run(absl::string_view source, SkillHost* aw) const {
  ParseResult parsed = Parse(source);
  if (!parsed.ok) {
    RunResult result;
    result.error = parsed.error;
    return result;
  }
  return Run(*parsed.program, aw);
}

namespace internal {
namespace {

// Native stack the evaluator may use below its entry frame before raising RecursionError.
#if defined(__SANITIZE_ADDRESS__)
constexpr uintptr_t kNativeStackBudget = 6u << 20;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr uintptr_t kNativeStackBudget = 6u << 20;
#else
constexpr uintptr_t kNativeStackBudget = 2u << 20;
#endif
#else
constexpr uintptr_t kNativeStackBudget = 2u << 20;
#endif

}  // namespace

int64_t StrLength(const std::string& s) {
  if (IsAscii(s)) return static_cast<int64_t>(s.size());
  return static_cast<int64_t>(CodePointOffsets(s).size() - 1);
}

// ---- setup ----------------------------------------------------------------------------------------

Evaluator::Evaluator(const Limits& limits, SkillHost* host)
    : activation_(&heap_), limits_(limits), host_(host) {
  globals_ = new ScopeObj(ScopeObj::Type::kModule, nullptr, nullptr);
  globals_->IncRef();
  globals_->vars["__name__"] = Value::Str("__main__");
  if (host_ != nullptr) globals_->vars["aw"] = Value::FromObject(new SkillHostObj(host_));
  current_ = globals_;
}

Evaluator::~Evaluator() {
  return_value_ = Value();
  ScopeObj* g = globals_;
  globals_ = nullptr;
  current_ = nullptr;
  g->DecRef();
}

RunResult Evaluator::Run(const Program& program) {
  stack_base_ = reinterpret_cast<uintptr_t>(__builtin_frame_address(0));
  Flow flow = ExecBlock(program.body);
  result_.ok = flow != Flow::kError && !failed_;
  return std::move(result_);
}

bool Evaluator::Fail(ErrorType type, std::string message) {
  if (!failed_) {
    failed_ = true;
    // The limits surface as these types; a script's own `raise MemoryError` goes through Raise.
    error_fatal_ = type == ErrorType::kTimeoutError || type == ErrorType::kMemoryError ||
                   type == ErrorType::kRecursionError;
    raised_ = Value();
    error_key_ = Value();
    result_.error = ScriptError{type, std::move(message), line_};
  }
  return false;
}

bool Evaluator::FailFatal(ErrorType type, std::string message) {
  if (!failed_) {
    Fail(type, std::move(message));
    error_fatal_ = true;
  }
  return false;
}

bool Evaluator::FailKeyError(const Value& key) {
  if (failed_) return false;
  std::string r;
  if (!Repr(key, &r)) return false;
  Fail(ErrorType::kKeyError, std::move(r));
  error_key_ = key;
  return false;
}

bool Evaluator::Step() {
  if (++result_.steps > limits_.max_steps) {
    return Fail(ErrorType::kTimeoutError,
                absl::StrCat("script exceeded the limit of ", limits_.max_steps,
                             " interpreter steps (is there an endless loop?)"));
  }
  if (heap_.bytes() > limits_.max_heap_bytes) {
    return Fail(ErrorType::kMemoryError, absl::StrCat("script exceeded the memory limit of ",
                                                      limits_.max_heap_bytes, " bytes"));
  }
  return true;
}

bool Evaluator::Charge(uint64_t steps) {
  result_.steps += steps;
  if (result_.steps > limits_.max_steps) {
    return Fail(ErrorType::kTimeoutError,
                absl::StrCat("script exceeded the limit of ", limits_.max_steps,
                             " interpreter steps (is there an endless loop?)"));
  }
  return true;
}

bool Evaluator::CheckNativeStack() {
  uintptr_t here = reinterpret_cast<uintptr_t>(__builtin_frame_address(0));
  uintptr_t used = stack_base_ > here ? stack_base_ - here : here - stack_base_;
  if (used > kNativeStackBudget) {
    return Fail(ErrorType::kRecursionError, "maximum recursion depth exceeded");
  }
  return true;
}

bool Evaluator::CheckContainerSize(uint64_t n, absl::string_view what) {
  if (n > limits_.max_container_size) {
    return Fail(ErrorType::kMemoryError,
                absl::StrCat(what, " would have ", n, " elements, over the limit of ",
                             limits_.max_container_size));
  }
  return true;
}

bool Evaluator::CheckStringSize(uint64_t n) {
  if (n > limits_.max_string_size) {
    return Fail(ErrorType::kMemoryError,
                absl::StrCat("string would be ", n, " bytes long, over the limit of ",
                             limits_.max_string_size));
  }
  return true;
}

bool Evaluator::CheckHashable(const Value& key) {
  // Walk tuples iteratively with an explicit depth bound.
  struct Item {
    const Value* v;
    int depth = 0;
  };
  std::vector<Item> stack{{&key, 0}};
  while (!stack.empty()) {
    Item it = stack.back();
    stack.pop_back();
    switch (it.v->kind()) {
      case Kind::kNone:
      case Kind::kBool:
      case Kind::kInt:
      case Kind::kFloat:
      case Kind::kStr:
      case Kind::kFunction:
      case Kind::kBuiltin:
      case Kind::kModule:
      case Kind::kRange:
      case Kind::kClass:
      case Kind::kInstance:
        break;
      case Kind::kTuple:
        if (it.depth >= kMaxKeyDepth) {
          return Fail(ErrorType::kRecursionError,
                      "maximum recursion depth exceeded while hashing a tuple");
        }
        if (!Charge(it.v->items().size())) return false;
        for (const Value& c : it.v->items()) stack.push_back({&c, it.depth + 1});
        break;
      default:
        return Fail(ErrorType::kTypeError,
                    absl::StrCat("unhashable type: '", it.v->TypeName(), "'"));
    }
  }
  return true;
}

Value Evaluator::NewList(std::vector<Value> items) { return Value::List(std::move(items)); }
Value Evaluator::NewTuple(std::vector<Value> items) { return Value::Tuple(std::move(items)); }

void Evaluator::Print(absl::string_view text) {
  if (result_.log_truncated) return;
  if (result_.log.size() + text.size() > limits_.max_string_size) {
    absl::string_view head = text.substr(0, limits_.max_string_size - result_.log.size());
    // Cut at a character boundary: half a UTF-8 sequence would make the log invalid text.
    size_t keep = head.size();
    while (keep > 0 && keep < text.size() &&
           (static_cast<unsigned char>(text[keep]) & 0xC0) == 0x80) {
      --keep;
    }
    head = head.substr(0, keep);
    result_.log.append(head.data(), head.size());
    result_.log_truncated = true;
    return;
  }
  result_.log.append(text.data(), text.size());
}

bool Evaluator::Truthy(const Value& v) const {
  switch (v.kind()) {
    case Kind::kNone: return false;
    case Kind::kBool: return v.bool_value();
    case Kind::kInt: return v.int_value() != 0;
    case Kind::kFloat: return v.float_value() != 0.0;
    case Kind::kStr: return !v.str().empty();
    case Kind::kList:
    case Kind::kTuple: return !v.items().empty();
    case Kind::kDict: return v.dict()->size() != 0;
    case Kind::kSet: return v.set()->size() != 0;
    case Kind::kRange: return v.range()->Length() != 0;
    default: return true;
  }
}

bool Evaluator::Collect(const Value& iterable, std::vector<Value>* out) {
  out->clear();
  if (iterable.kind() == Kind::kRange) {
    int64_t n = iterable.range()->Length();
    if (!CheckContainerSize(static_cast<uint64_t>(n), "range materialisation")) return false;
    if (!Charge(static_cast<uint64_t>(n))) return false;
  } else if (iterable.is_list() || iterable.is_tuple()) {
    if (!Charge(iterable.items().size())) return false;
    *out = iterable.items();
    return true;
  }
  Iter it;
  if (!it.Init(*this, iterable)) return false;
  Value v;
  while (it.Next(&v)) {
    out->push_back(std::move(v));
    if (out->size() % 64 == 0 && !Charge(64)) return false;
    if (!CheckContainerSize(out->size(), "collection")) return false;
  }
  return true;
}

}  // namespace internal
}  // namespace uavfarm::script
