// Internal to the builtins: what builtins.cc (the table of builtin names) and the files of the
// builtin families (builtins_iteration.cc, builtins_numeric.cc, builtins_types.cc,
// builtin_classes.cc, math_module.cc) share: argument checking helpers and the builtin functions
// the table names. Not part of the library's public API.
#ifndef UAVFARM_SIM_WORKER_SCRIPT_BUILTINS_INTERNAL_H_
#define UAVFARM_SIM_WORKER_SCRIPT_BUILTINS_INTERNAL_H_

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {

// ---- argument helpers ----

inline bool NoKwargs(Evaluator& ev, const char* name, const Kwargs& kwargs) {
  if (kwargs.empty()) return true;
  return ev.Fail(ErrorType::kTypeError,
                 absl::StrCat(name, "() takes no keyword arguments"));
}

inline bool Arity(Evaluator& ev, const char* name, const Args& args, size_t min, size_t max) {
  if (args.size() >= min && args.size() <= max) return true;
  if (min == max) {
    return ev.Fail(ErrorType::kTypeError,
                   absl::StrCat(name, "() takes exactly ", min, " argument", min == 1 ? "" : "s",
                                " (", args.size(), " given)"));
  }
  if (args.size() < min) {
    return ev.Fail(ErrorType::kTypeError, absl::StrCat(name, " expected at least ", min,
                                                       " argument", min == 1 ? "" : "s", ", got ",
                                                       args.size()));
  }
  return ev.Fail(ErrorType::kTypeError, absl::StrCat(name, " expected at most ", max, " argument",
                                                     max == 1 ? "" : "s", ", got ", args.size()));
}

// Extracts keyword `name` from kwargs (removing it) into *out; false if absent.
inline bool TakeKwarg(Kwargs* kwargs, absl::string_view name, Value* out) {
  for (auto it = kwargs->begin(); it != kwargs->end(); ++it) {
    if (it->first == name) {
      *out = std::move(it->second);
      kwargs->erase(it);
      return true;
    }
  }
  return false;
}

inline bool RejectExtraKwargs(Evaluator& ev, const char* name, const Kwargs& kwargs) {
  if (kwargs.empty()) return true;
  return ev.Fail(ErrorType::kTypeError, absl::StrCat(name, "() got an unexpected keyword argument '",
                                                     kwargs.front().first, "'"));
}

inline bool ToDouble(Evaluator& ev, const Value& v, double* out) {
  if (!v.is_number()) {
    return ev.Fail(ErrorType::kTypeError,
                   absl::StrCat("must be real number, not ", v.TypeName()));
  }
  *out = v.ToDouble();
  return true;
}

inline bool ToIndex(Evaluator& ev, const Value& v, int64_t* out) {
  if (!v.is_integer()) {
    return ev.Fail(ErrorType::kTypeError,
                   absl::StrCat("'", v.TypeName(), "' object cannot be interpreted as an integer"));
  }
  *out = v.int_value();
  return true;
}

// float → int as Python's int(): truncation, with NaN/inf/range errors.
inline bool FloatToInt(Evaluator& ev, double d, Value* out) {
  if (std::isnan(d)) return ev.Fail(ErrorType::kValueError, "cannot convert float NaN to integer");
  if (std::isinf(d)) {
    return ev.Fail(ErrorType::kOverflowError, "cannot convert float infinity to integer");
  }
  double t = std::trunc(d);
  if (t >= 9223372036854775808.0 || t < -9223372036854775808.0) {
    return ev.Fail(ErrorType::kOverflowError, "integer overflow (ints are 64-bit here)");
  }
  *out = Value::Int(static_cast<int64_t>(t));
  return true;
}

inline Value BoolValue(bool b) { return Value::Bool(b); }

inline Value MakeImmortal(Object* o) {
  o->MakeImmortal();
  return Value::FromObject(o);
}

struct BuiltinTable {
  absl::flat_hash_map<std::string, Value> names;
  absl::flat_hash_map<std::string, Value> types_by_name;  // type(x) results
};
// The builtin table (builtins.cc), built on first use; building it creates the builtin classes.
const BuiltinTable& Table();

// ---- the builtin functions, by the file that defines them ----

// builtins_iteration.cc
bool Print(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Range(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Len(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Enumerate(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Zip(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Sorted(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Reversed(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Any(Evaluator& ev, Args& a, Kwargs& k, Value* out);
bool All(Evaluator& ev, Args& a, Kwargs& k, Value* out);
bool Map(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Filter(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
// builtins_numeric.cc
bool Abs(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Min(Evaluator& ev, Args& a, Kwargs& k, Value* out);
bool Max(Evaluator& ev, Args& a, Kwargs& k, Value* out);
bool Round(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Sum(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool DivMod(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Pow(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
// builtins_types.cc
bool Int(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Float(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Str(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Repr(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool FormatBuiltin(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Bool(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool List(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Tuple(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Set(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Super(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Dict(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool IsInstance(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool IsSubclass(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Chr(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
bool Ord(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);
// builtin_classes.cc
void AddClasses(BuiltinTable* t);
// Adds `object` and the exception classes to the builtin names.
void AddClasses(BuiltinTable* t);

}  // namespace uavfarm::script::internal

#endif  // UAVFARM_SIM_WORKER_SCRIPT_BUILTINS_INTERNAL_H_
