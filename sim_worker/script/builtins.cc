// Builtin functions and types, methods of builtin values, and the `math` module.
//
// Only pure computation lives here: nothing in this file can reach files, the network, the
// environment, processes or clocks. Names a script might use for those (open, exec, eval,
// __import__, input, getattr, globals, ...) are simply not defined, so they raise NameError.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <numeric>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "base/utf8.h"
#include "sim_worker/script/format.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {
namespace {

// ---- argument helpers ----

bool NoKwargs(Evaluator& ev, const char* name, const Kwargs& kwargs) {
  if (kwargs.empty()) return true;
  return ev.Fail(ErrorType::kTypeError,
                 absl::StrCat(name, "() takes no keyword arguments"));
}

bool Arity(Evaluator& ev, const char* name, const Args& args, size_t min, size_t max) {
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
bool TakeKwarg(Kwargs* kwargs, absl::string_view name, Value* out) {
  for (auto it = kwargs->begin(); it != kwargs->end(); ++it) {
    if (it->first == name) {
      *out = std::move(it->second);
      kwargs->erase(it);
      return true;
    }
  }
  return false;
}

bool RejectExtraKwargs(Evaluator& ev, const char* name, const Kwargs& kwargs) {
  if (kwargs.empty()) return true;
  return ev.Fail(ErrorType::kTypeError, absl::StrCat(name, "() got an unexpected keyword argument '",
                                                     kwargs.front().first, "'"));
}

bool ToDouble(Evaluator& ev, const Value& v, double* out) {
  if (!v.is_number()) {
    return ev.Fail(ErrorType::kTypeError,
                   absl::StrCat("must be real number, not ", v.TypeName()));
  }
  *out = v.ToDouble();
  return true;
}

bool ToIndex(Evaluator& ev, const Value& v, int64_t* out) {
  if (!v.is_integer()) {
    return ev.Fail(ErrorType::kTypeError,
                   absl::StrCat("'", v.TypeName(), "' object cannot be interpreted as an integer"));
  }
  *out = v.int_value();
  return true;
}

// float → int as Python's int(): truncation, with NaN/inf/range errors.
bool FloatToInt(Evaluator& ev, double d, Value* out) {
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

Value BoolValue(bool b) { return Value::Bool(b); }

// ---- builtin functions ----

bool Print(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  std::string sep = " ", end = "\n";
  Value v;
  if (TakeKwarg(&kwargs, "sep", &v) && !v.is_none()) {
    if (!v.is_str()) return ev.Fail(ErrorType::kTypeError, "sep must be None or a string");
    sep = v.str();
  }
  if (TakeKwarg(&kwargs, "end", &v) && !v.is_none()) {
    if (!v.is_str()) return ev.Fail(ErrorType::kTypeError, "end must be None or a string");
    end = v.str();
  }
  TakeKwarg(&kwargs, "flush", &v);
  if (TakeKwarg(&kwargs, "file", &v)) {
    return ev.Fail(ErrorType::kTypeError,
                   "print() 'file' argument is not supported (output is captured)");
  }
  if (!RejectExtraKwargs(ev, "print", kwargs)) return false;
  std::string line;
  for (size_t i = 0; i < args.size(); ++i) {
    if (i > 0) line += sep;
    std::string s;
    if (!ev.Str(args[i], &s)) return false;
    line += s;
    if (!ev.CheckStringSize(line.size())) return false;
  }
  line += end;
  ev.Print(line);
  *out = Value();
  return true;
}

bool Range(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "range", kwargs) || !Arity(ev, "range", args, 1, 3)) return false;
  int64_t start = 0, stop = 0, step = 1;
  if (args.size() == 1) {
    if (!ToIndex(ev, args[0], &stop)) return false;
  } else {
    if (!ToIndex(ev, args[0], &start) || !ToIndex(ev, args[1], &stop)) return false;
    if (args.size() == 3 && !ToIndex(ev, args[2], &step)) return false;
  }
  if (step == 0) return ev.Fail(ErrorType::kValueError, "range() arg 3 must not be zero");
  *out = Value::FromObject(new RangeObj(start, stop, step));
  return true;
}

bool Len(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "len", kwargs) || !Arity(ev, "len", args, 1, 1)) return false;
  const Value& v = args[0];
  switch (v.kind()) {
    case Kind::kStr: *out = Value::Int(StrLength(v.str())); return true;
    case Kind::kList:
    case Kind::kTuple: *out = Value::Int(static_cast<int64_t>(v.items().size())); return true;
    case Kind::kDict: *out = Value::Int(static_cast<int64_t>(v.dict()->size())); return true;
    case Kind::kSet: *out = Value::Int(static_cast<int64_t>(v.set()->size())); return true;
    case Kind::kRange: *out = Value::Int(v.range()->Length()); return true;
    default:
      return ev.Fail(ErrorType::kTypeError,
                     absl::StrCat("object of type '", v.TypeName(), "' has no len()"));
  }
}

bool Abs(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "abs", kwargs) || !Arity(ev, "abs", args, 1, 1)) return false;
  const Value& v = args[0];
  if (v.is_integer()) {
    int64_t i = v.int_value();
    if (i == INT64_MIN) return ev.Fail(ErrorType::kOverflowError, "integer overflow (ints are 64-bit here)");
    *out = Value::Int(i < 0 ? -i : i);
    return true;
  }
  if (v.is_float()) {
    *out = Value::Float(std::fabs(v.float_value()));
    return true;
  }
  return ev.Fail(ErrorType::kTypeError,
                 absl::StrCat("bad operand type for abs(): '", v.TypeName(), "'"));
}

bool MinMax(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out, bool is_max) {
  const char* name = is_max ? "max" : "min";
  Value key, def;
  bool has_default = TakeKwarg(&kwargs, "default", &def);
  TakeKwarg(&kwargs, "key", &key);
  if (!RejectExtraKwargs(ev, name, kwargs)) return false;
  if (args.empty()) {
    return ev.Fail(ErrorType::kTypeError,
                   absl::StrCat(name, " expected at least 1 argument, got 0"));
  }
  std::vector<Value> items;
  if (args.size() == 1) {
    if (!ev.Collect(args[0], &items)) return false;
  } else {
    if (has_default) {
      return ev.Fail(ErrorType::kTypeError, absl::StrCat("Cannot specify a default for ", name,
                                                         "() with multiple positional arguments"));
    }
    items = args;
  }
  if (items.empty()) {
    if (has_default) {
      *out = def;
      return true;
    }
    return ev.Fail(ErrorType::kValueError, absl::StrCat(name, "() arg is an empty sequence"));
  }
  size_t best = 0;
  Value best_key = items[0];
  if (!key.is_none()) {
    Args a{items[0]};
    Kwargs k;
    if (!ev.Call(key, a, k, &best_key)) return false;
  }
  for (size_t i = 1; i < items.size(); ++i) {
    Value k = items[i];
    if (!key.is_none()) {
      Args a{items[i]};
      Kwargs kw;
      if (!ev.Call(key, a, kw, &k)) return false;
    }
    bool better;
    if (!(is_max ? ev.Less(best_key, k, &better) : ev.Less(k, best_key, &better))) return false;
    if (!ev.Charge(1)) return false;
    if (better) {
      best = i;
      best_key = std::move(k);
    }
  }
  *out = items[best];
  return true;
}
bool Min(Evaluator& ev, Args& a, Kwargs& k, Value* out) { return MinMax(ev, a, k, out, false); }
bool Max(Evaluator& ev, Args& a, Kwargs& k, Value* out) { return MinMax(ev, a, k, out, true); }

// Python's round(): half to even, correctly rounded in decimal for ndigits.
bool Round(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  Value nd;
  if (TakeKwarg(&kwargs, "ndigits", &nd) && args.size() == 1) args.push_back(nd);
  if (!RejectExtraKwargs(ev, "round", kwargs) || !Arity(ev, "round", args, 1, 2)) return false;
  const Value& x = args[0];
  bool has_ndigits = args.size() == 2 && !args[1].is_none();
  if (!x.is_number()) {
    return ev.Fail(ErrorType::kTypeError,
                   absl::StrCat("type ", x.TypeName(), " doesn't define __round__ method"));
  }
  if (!has_ndigits) {
    if (x.is_integer()) {
      *out = Value::Int(x.int_value());
      return true;
    }
    return FloatToInt(ev, std::nearbyint(x.float_value()), out);
  }
  int64_t n;
  if (!ToIndex(ev, args[1], &n)) return false;
  if (x.is_integer()) {
    int64_t v = x.int_value();
    if (n >= 0) {
      *out = Value::Int(v);
      return true;
    }
    if (n < -18) {
      *out = Value::Int(0);
      return true;
    }
    int64_t p = 1;
    for (int64_t k = 0; k < -n; ++k) p *= 10;
    int64_t q = v / p, r = v % p;
    if (r < 0) {
      r += p;
      --q;
    }
    if (2 * r > p || (2 * r == p && (q % 2 != 0))) ++q;
    int64_t result;
    if (__builtin_mul_overflow(q, p, &result)) {
      return ev.Fail(ErrorType::kOverflowError, "integer overflow (ints are 64-bit here)");
    }
    *out = Value::Int(result);
    return true;
  }
  double d = x.float_value();
  if (!std::isfinite(d)) {
    *out = Value::Float(d);
    return true;
  }
  if (n > 330) {
    *out = Value::Float(d);
    return true;
  }
  if (n >= 0) {
    // printf rounds the exact binary value correctly (ties to even), as CPython's dtoa does.
    std::string s = absl::StrFormat("%.*f", static_cast<int>(n), d);
    double r = 0;
    std::from_chars(s.data(), s.data() + s.size(), r);
    *out = Value::Float(r);
    return true;
  }
  if (n < -308) {
    *out = Value::Float(std::copysign(0.0, d));
    return true;
  }
  double p = std::pow(10.0, static_cast<double>(-n));
  double r = std::nearbyint(d / p) * p;
  if (std::isinf(r)) return ev.Fail(ErrorType::kOverflowError, "rounded value too large to represent");
  *out = Value::Float(r);
  return true;
}

bool ParseIntString(Evaluator& ev, const std::string& text, int64_t base, Value* out) {
  std::string s(absl::StripAsciiWhitespace(text));
  auto invalid = [&]() {
    return ev.Fail(ErrorType::kValueError, absl::StrCat("invalid literal for int() with base ", base,
                                                        ": ", StrRepr(text)));
  };
  bool negative = false;
  size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) negative = s[i++] == '-';
  if (i + 1 < s.size() && s[i] == '0') {
    char p = static_cast<char>(s[i + 1] | 0x20);
    int64_t prefix_base = p == 'x' ? 16 : p == 'o' ? 8 : p == 'b' ? 2 : 0;
    if (prefix_base != 0 && (base == 0 || base == prefix_base)) {
      base = prefix_base;
      i += 2;
    }
  }
  if (base == 0) base = 10;
  if (i >= s.size()) return invalid();
  uint64_t v = 0;
  bool prev_underscore = true;
  for (; i < s.size(); ++i) {
    char c = s[i];
    if (c == '_' && !prev_underscore) {
      prev_underscore = true;
      continue;
    }
    int d;
    if (c >= '0' && c <= '9') {
      d = c - '0';
    } else if (c >= 'a' && c <= 'z') {
      d = c - 'a' + 10;
    } else if (c >= 'A' && c <= 'Z') {
      d = c - 'A' + 10;
    } else {
      return invalid();
    }
    if (d >= base) return invalid();
    prev_underscore = false;
    if (v > (static_cast<uint64_t>(INT64_MAX) + 1 - static_cast<uint64_t>(d)) / static_cast<uint64_t>(base)) {
      return ev.Fail(ErrorType::kOverflowError, "integer overflow (ints are 64-bit here)");
    }
    v = v * static_cast<uint64_t>(base) + static_cast<uint64_t>(d);
  }
  if (prev_underscore) return invalid();
  if (v > static_cast<uint64_t>(INT64_MAX) && !(negative && v == static_cast<uint64_t>(INT64_MAX) + 1)) {
    return ev.Fail(ErrorType::kOverflowError, "integer overflow (ints are 64-bit here)");
  }
  *out = Value::Int(negative ? static_cast<int64_t>(~v + 1) : static_cast<int64_t>(v));
  return true;
}

bool Int(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  Value base_v;
  if (TakeKwarg(&kwargs, "base", &base_v)) args.push_back(base_v);
  if (!RejectExtraKwargs(ev, "int", kwargs) || !Arity(ev, "int", args, 0, 2)) return false;
  if (args.empty()) {
    *out = Value::Int(0);
    return true;
  }
  const Value& v = args[0];
  if (args.size() == 2) {
    int64_t base;
    if (!ToIndex(ev, args[1], &base)) return false;
    if (!v.is_str()) return ev.Fail(ErrorType::kTypeError, "int() can't convert non-string with explicit base");
    if (base != 0 && (base < 2 || base > 36)) {
      return ev.Fail(ErrorType::kValueError, "int() base must be >= 2 and <= 36, or 0");
    }
    return ParseIntString(ev, v.str(), base, out);
  }
  if (v.is_integer()) {
    *out = Value::Int(v.int_value());
    return true;
  }
  if (v.is_float()) return FloatToInt(ev, v.float_value(), out);
  if (v.is_str()) return ParseIntString(ev, v.str(), 10, out);
  return ev.Fail(ErrorType::kTypeError,
                 absl::StrCat("int() argument must be a string, a bytes-like object or a real "
                              "number, not '", v.TypeName(), "'"));
}

bool Float(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "float", kwargs) || !Arity(ev, "float", args, 0, 1)) return false;
  if (args.empty()) {
    *out = Value::Float(0.0);
    return true;
  }
  const Value& v = args[0];
  if (v.is_number()) {
    *out = Value::Float(v.ToDouble());
    return true;
  }
  if (v.is_str()) {
    std::string s(absl::StripAsciiWhitespace(v.str()));
    std::string lower = absl::AsciiStrToLower(s);
    bool negative = !lower.empty() && lower[0] == '-';
    std::string unsigned_part = (!lower.empty() && (lower[0] == '-' || lower[0] == '+')) ? lower.substr(1) : lower;
    if (unsigned_part == "inf" || unsigned_part == "infinity") {
      *out = Value::Float(negative ? -HUGE_VAL : HUGE_VAL);
      return true;
    }
    if (unsigned_part == "nan") {
      *out = Value::Float(std::nan(""));
      return true;
    }
    std::string digits;
    for (char c : s) {
      if (c != '_') digits.push_back(c);
    }
    const char* begin = digits.data();
    if (!digits.empty() && digits[0] == '+') ++begin;
    double d = 0;
    auto [ptr, ec] = std::from_chars(begin, digits.data() + digits.size(), d);
    bool valid = !digits.empty() && ptr == digits.data() + digits.size() &&
                 (ec == std::errc() || ec == std::errc::result_out_of_range) &&
                 s.find("__") == std::string::npos && unsigned_part.find_first_of("0123456789") != std::string::npos;
    if (!valid) {
      return ev.Fail(ErrorType::kValueError,
                     absl::StrCat("could not convert string to float: ", StrRepr(v.str())));
    }
    if (ec == std::errc::result_out_of_range) {
      d = (lower.find("e-") != std::string::npos) ? (negative ? -0.0 : 0.0) : (negative ? -HUGE_VAL : HUGE_VAL);
    }
    *out = Value::Float(d);
    return true;
  }
  return ev.Fail(ErrorType::kTypeError, absl::StrCat("float() argument must be a string or a real "
                                                     "number, not '", v.TypeName(), "'"));
}

bool Str(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "str", kwargs) || !Arity(ev, "str", args, 0, 1)) return false;
  std::string s;
  if (!args.empty() && !ev.Str(args[0], &s)) return false;
  *out = Value::Str(std::move(s));
  return true;
}

bool Repr(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "repr", kwargs) || !Arity(ev, "repr", args, 1, 1)) return false;
  std::string s;
  if (!ev.Repr(args[0], &s)) return false;
  *out = Value::Str(std::move(s));
  return true;
}

bool FormatBuiltin(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "format", kwargs) || !Arity(ev, "format", args, 1, 2)) return false;
  std::string spec;
  if (args.size() == 2) {
    if (!args[1].is_str()) return ev.Fail(ErrorType::kTypeError, "format() argument 2 must be str");
    spec = args[1].str();
  }
  std::string s;
  if (!ev.Format(args[0], spec, &s)) return false;
  *out = Value::Str(std::move(s));
  return true;
}

bool Bool(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "bool", kwargs) || !Arity(ev, "bool", args, 0, 1)) return false;
  *out = BoolValue(!args.empty() && ev.Truthy(args[0]));
  return true;
}

bool List(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "list", kwargs) || !Arity(ev, "list", args, 0, 1)) return false;
  std::vector<Value> items;
  if (!args.empty() && !ev.Collect(args[0], &items)) return false;
  *out = ev.NewList(std::move(items));
  return true;
}

bool Tuple(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "tuple", kwargs) || !Arity(ev, "tuple", args, 0, 1)) return false;
  if (!args.empty() && args[0].is_tuple()) {
    *out = args[0];
    return true;
  }
  std::vector<Value> items;
  if (!args.empty() && !ev.Collect(args[0], &items)) return false;
  *out = ev.NewTuple(std::move(items));
  return true;
}

bool Set(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "set", kwargs) || !Arity(ev, "set", args, 0, 1)) return false;
  Value set = Value::FromObject(new SetObj());
  if (!args.empty() && !ev.UpdateSet(set.set(), args[0])) return false;
  *out = std::move(set);
  return true;
}

bool Super(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "super", kwargs)) return false;
  return ev.Super(args, out);
}

bool DictUpdateFrom(Evaluator& ev, DictObj* d, const Value& source) {
  if (source.is_dict()) {
    std::vector<std::pair<Value, Value>> entries = source.dict()->entries;
    for (auto& [k, v] : entries) d->Set(k, std::move(v));
    return ev.CheckContainerSize(d->size(), "dict") && ev.Charge(entries.size());
  }
  std::vector<Value> pairs;
  if (!ev.Collect(source, &pairs)) return false;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const Value& p = pairs[i];
    if ((!p.is_list() && !p.is_tuple()) || p.items().size() != 2) {
      return ev.Fail(ErrorType::kValueError,
                     absl::StrCat("dictionary update sequence element #", i,
                                  " has length ", (p.is_list() || p.is_tuple()) ? p.items().size() : 1,
                                  "; 2 is required"));
    }
    if (!ev.CheckHashable(p.items()[0])) return false;
    d->Set(p.items()[0], p.items()[1]);
  }
  return ev.CheckContainerSize(d->size(), "dict");
}

bool Dict(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "dict", args, 0, 1)) return false;
  Value d = Value::FromObject(new DictObj());
  if (!args.empty() && !DictUpdateFrom(ev, d.dict(), args[0])) return false;
  for (auto& [k, v] : kwargs) d.dict()->Set(Value::Str(k), std::move(v));
  *out = std::move(d);
  return true;
}

bool Sum(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  Value start = Value::Int(0);
  if (TakeKwarg(&kwargs, "start", &start) && args.size() > 1) {
    return ev.Fail(ErrorType::kTypeError, "sum() got multiple values for argument 'start'");
  }
  if (!RejectExtraKwargs(ev, "sum", kwargs) || !Arity(ev, "sum", args, 1, 2)) return false;
  if (args.size() == 2) start = args[1];
  if (start.is_str()) {
    return ev.Fail(ErrorType::kTypeError, "sum() can't sum strings [use ''.join(seq) instead]");
  }
  std::vector<Value> items;
  if (!ev.Collect(args[0], &items)) return false;
  Value total = start;
  // Fast paths keep sum() of numbers cheap; other types go through `+`.
  for (const Value& v : items) {
    if (total.is_number() && v.is_number() && (total.is_float() || v.is_float())) {
      total = Value::Float(total.ToDouble() + v.ToDouble());
      continue;
    }
    if (total.is_integer() && v.is_integer()) {
      int64_t r;
      if (__builtin_add_overflow(total.int_value(), v.int_value(), &r)) {
        return ev.Fail(ErrorType::kOverflowError, "integer overflow (ints are 64-bit here)");
      }
      total = Value::Int(r);
      continue;
    }
    if (v.is_str()) {
      return ev.Fail(ErrorType::kTypeError, "sum() can't sum strings [use ''.join(seq) instead]");
    }
    if (!total.is_list() && !total.is_tuple()) {
      return ev.Fail(ErrorType::kTypeError,
                     absl::StrCat("unsupported operand type(s) for +: '", total.TypeName(), "' and '",
                                  v.TypeName(), "'"));
    }
    if (total.kind() != v.kind()) {
      return ev.Fail(ErrorType::kTypeError,
                     absl::StrCat("can only concatenate ", total.TypeName(), " (not \"", v.TypeName(),
                                  "\") to ", total.TypeName()));
    }
    std::vector<Value> joined = total.items();
    joined.insert(joined.end(), v.items().begin(), v.items().end());
    if (!ev.CheckContainerSize(joined.size(), total.TypeName()) || !ev.Charge(joined.size())) {
      return false;
    }
    total = total.is_list() ? ev.NewList(std::move(joined)) : ev.NewTuple(std::move(joined));
  }
  *out = std::move(total);
  return true;
}

bool Enumerate(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  Value start_v = Value::Int(0);
  if (TakeKwarg(&kwargs, "start", &start_v) && args.size() > 1) {
    return ev.Fail(ErrorType::kTypeError, "enumerate() got multiple values for argument 'start'");
  }
  if (!RejectExtraKwargs(ev, "enumerate", kwargs) || !Arity(ev, "enumerate", args, 1, 2)) return false;
  if (args.size() == 2) start_v = args[1];
  int64_t start;
  if (!ToIndex(ev, start_v, &start)) return false;
  std::vector<Value> items;
  if (!ev.Collect(args[0], &items)) return false;
  std::vector<Value> pairs;
  pairs.reserve(items.size());
  for (size_t i = 0; i < items.size(); ++i) {
    pairs.push_back(ev.NewTuple({Value::Int(start + static_cast<int64_t>(i)), std::move(items[i])}));
  }
  *out = ev.NewList(std::move(pairs));
  return true;
}

bool Zip(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  Value strict;
  TakeKwarg(&kwargs, "strict", &strict);
  if (!RejectExtraKwargs(ev, "zip", kwargs)) return false;
  std::vector<std::vector<Value>> columns(args.size());
  size_t n = SIZE_MAX;
  for (size_t i = 0; i < args.size(); ++i) {
    if (!ev.Collect(args[i], &columns[i])) return false;
    n = std::min(n, columns[i].size());
  }
  if (args.empty()) n = 0;
  if (ev.Truthy(strict)) {
    for (const auto& c : columns) {
      if (c.size() != n) return ev.Fail(ErrorType::kValueError, "zip() arguments have different lengths");
    }
  }
  std::vector<Value> rows;
  rows.reserve(n);
  for (size_t r = 0; r < n; ++r) {
    std::vector<Value> row;
    row.reserve(args.size());
    for (auto& c : columns) row.push_back(c[r]);
    rows.push_back(ev.NewTuple(std::move(row)));
  }
  *out = ev.NewList(std::move(rows));
  return true;
}

bool Sorted(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  Value key, reverse;
  TakeKwarg(&kwargs, "key", &key);
  TakeKwarg(&kwargs, "reverse", &reverse);
  if (!RejectExtraKwargs(ev, "sorted", kwargs) || !Arity(ev, "sorted", args, 1, 1)) return false;
  std::vector<Value> items;
  if (!ev.Collect(args[0], &items)) return false;
  if (!ev.Sort(&items, key, ev.Truthy(reverse))) return false;
  *out = ev.NewList(std::move(items));
  return true;
}

bool Reversed(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "reversed", kwargs) || !Arity(ev, "reversed", args, 1, 1)) return false;
  const Value& v = args[0];
  if (!v.is_list() && !v.is_tuple() && !v.is_str() && v.kind() != Kind::kRange && !v.is_dict()) {
    return ev.Fail(ErrorType::kTypeError,
                   absl::StrCat("'", v.TypeName(), "' object is not reversible"));
  }
  std::vector<Value> items;
  if (!ev.Collect(v, &items)) return false;
  std::reverse(items.begin(), items.end());
  *out = ev.NewList(std::move(items));
  return true;
}

bool IsInstance(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "isinstance", kwargs) || !Arity(ev, "isinstance", args, 2, 2)) return false;
  std::vector<Value> types;
  if (args[1].is_tuple()) {
    types = args[1].items();
  } else {
    types.push_back(args[1]);
  }
  bool result = false;
  for (const Value& t : types) {
    if (t.kind() == Kind::kClass) {
      const ClassObj* cls = t.cls();
      if (cls == ObjectClass().cls() ||
          (args[0].kind() == Kind::kInstance &&
           args[0].instance()->class_obj()->IsSubclassOf(cls))) {
        result = true;
      }
      continue;
    }
    if (t.kind() != Kind::kBuiltin || !static_cast<BuiltinObj*>(t.object())->is_type) {
      return ev.Fail(ErrorType::kTypeError,
                     "isinstance() arg 2 must be a type, a tuple of types, or a union");
    }
    if (IsInstanceOfBuiltinType(args[0], *static_cast<BuiltinObj*>(t.object()))) result = true;
  }
  *out = BoolValue(result);
  return true;
}

bool IsSubclass(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "issubclass", kwargs) || !Arity(ev, "issubclass", args, 2, 2)) return false;
  const bool is_type = args[0].kind() == Kind::kClass ||
                       (args[0].kind() == Kind::kBuiltin &&
                        static_cast<BuiltinObj*>(args[0].object())->is_type);
  if (!is_type) return ev.Fail(ErrorType::kTypeError, "issubclass() arg 1 must be a class");
  std::vector<Value> types;
  if (args[1].is_tuple()) {
    types = args[1].items();
  } else {
    types.push_back(args[1]);
  }
  bool result = false;
  for (const Value& t : types) {
    const bool t_is_type = t.kind() == Kind::kClass ||
                           (t.kind() == Kind::kBuiltin &&
                            static_cast<BuiltinObj*>(t.object())->is_type);
    if (!t_is_type) {
      return ev.Fail(ErrorType::kTypeError,
                     "issubclass() arg 2 must be a class, a tuple of classes, or a union");
    }
    if (t.kind() == Kind::kClass && args[0].kind() == Kind::kClass) {
      if (args[0].cls()->IsSubclassOf(t.cls())) result = true;
    } else if (t.kind() == Kind::kClass) {
      if (t.cls() == ObjectClass().cls()) result = true;
    } else if (args[0].object() == t.object()) {
      result = true;
    }
  }
  *out = BoolValue(result);
  return true;
}

bool AnyAll(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out, bool is_all) {
  const char* name = is_all ? "all" : "any";
  if (!NoKwargs(ev, name, kwargs) || !Arity(ev, name, args, 1, 1)) return false;
  std::vector<Value> items;
  if (!ev.Collect(args[0], &items)) return false;
  for (const Value& v : items) {
    if (ev.Truthy(v) != is_all) {
      *out = BoolValue(!is_all);
      return true;
    }
  }
  *out = BoolValue(is_all);
  return true;
}
bool Any(Evaluator& ev, Args& a, Kwargs& k, Value* out) { return AnyAll(ev, a, k, out, false); }
bool All(Evaluator& ev, Args& a, Kwargs& k, Value* out) { return AnyAll(ev, a, k, out, true); }

bool Map(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "map", kwargs)) return false;
  if (args.size() < 2) return ev.Fail(ErrorType::kTypeError, "map() must have at least two arguments.");
  std::vector<std::vector<Value>> columns(args.size() - 1);
  size_t n = SIZE_MAX;
  for (size_t i = 1; i < args.size(); ++i) {
    if (!ev.Collect(args[i], &columns[i - 1])) return false;
    n = std::min(n, columns[i - 1].size());
  }
  std::vector<Value> results;
  for (size_t r = 0; r < n; ++r) {
    Args call_args;
    for (auto& c : columns) call_args.push_back(c[r]);
    Kwargs none;
    Value v;
    if (!ev.Call(args[0], call_args, none, &v)) return false;
    results.push_back(std::move(v));
  }
  *out = ev.NewList(std::move(results));
  return true;
}

bool Filter(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "filter", kwargs) || !Arity(ev, "filter", args, 2, 2)) return false;
  std::vector<Value> items, kept;
  if (!ev.Collect(args[1], &items)) return false;
  for (Value& v : items) {
    bool keep;
    if (args[0].is_none()) {
      keep = ev.Truthy(v);
    } else {
      Args a{v};
      Kwargs none;
      Value r;
      if (!ev.Call(args[0], a, none, &r)) return false;
      keep = ev.Truthy(r);
    }
    if (keep) kept.push_back(std::move(v));
  }
  *out = ev.NewList(std::move(kept));
  return true;
}

bool DivMod(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "divmod", kwargs) || !Arity(ev, "divmod", args, 2, 2)) return false;
  const Value& a = args[0];
  const Value& b = args[1];
  if (!a.is_number() || !b.is_number()) {
    return ev.Fail(ErrorType::kTypeError,
                   absl::StrCat("unsupported operand type(s) for divmod(): '", a.TypeName(),
                                "' and '", b.TypeName(), "'"));
  }
  if (a.is_integer() && b.is_integer()) {
    int64_t x = a.int_value(), y = b.int_value();
    if (y == 0) return ev.Fail(ErrorType::kZeroDivisionError, "integer division or modulo by zero");
    if (x == INT64_MIN && y == -1) {
      return ev.Fail(ErrorType::kOverflowError, "integer overflow (ints are 64-bit here)");
    }
    int64_t q = x / y, r = x % y;
    if (r != 0 && ((r < 0) != (y < 0))) {
      r += y;
      --q;
    }
    *out = ev.NewTuple({Value::Int(q), Value::Int(r)});
    return true;
  }
  double x = a.ToDouble(), y = b.ToDouble();
  if (y == 0) return ev.Fail(ErrorType::kZeroDivisionError, "float divmod()");
  double mod = std::fmod(x, y);
  double div = (x - mod) / y;
  if (mod != 0) {
    if ((y < 0) != (mod < 0)) {
      mod += y;
      div -= 1.0;
    }
  } else {
    mod = std::copysign(0.0, y);
  }
  double floordiv = div != 0 ? std::floor(div) : std::copysign(0.0, x / y);
  if (div != 0 && div - floordiv > 0.5) floordiv += 1.0;
  *out = ev.NewTuple({Value::Float(floordiv), Value::Float(mod)});
  return true;
}

bool Chr(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "chr", kwargs) || !Arity(ev, "chr", args, 1, 1)) return false;
  int64_t cp;
  if (!ToIndex(ev, args[0], &cp)) return false;
  if (cp < 0 || cp > 0x10FFFF) return ev.Fail(ErrorType::kValueError, "chr() arg not in range(0x110000)");
  // Every str is UTF-8 (a script's output ends up in results whose text must be valid UTF-8):
  // a lone surrogate, which has no UTF-8 form, gives U+FFFD.
  std::string s;
  base::AppendUtf8(static_cast<char32_t>(cp), &s);
  *out = Value::Str(std::move(s));
  return true;
}

bool Ord(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "ord", kwargs) || !Arity(ev, "ord", args, 1, 1)) return false;
  if (!args[0].is_str() || StrLength(args[0].str()) != 1) {
    return ev.Fail(ErrorType::kTypeError, "ord() expected a character");
  }
  const std::string& s = args[0].str();
  unsigned char c0 = static_cast<unsigned char>(s[0]);
  uint32_t cp = c0;
  if (s.size() > 1) {
    int n = static_cast<int>(s.size());
    cp = c0 & (0xFF >> (n + 1));
    for (int k = 1; k < n; ++k) cp = (cp << 6) | (static_cast<unsigned char>(s[static_cast<size_t>(k)]) & 0x3F);
  }
  *out = Value::Int(cp);
  return true;
}

bool Pow(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);

bool TypeCannotCreate(Evaluator& ev, Args&, Kwargs&, Value*) {
  return ev.Fail(ErrorType::kTypeError, "cannot create instances of this type");
}

bool Type(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);

// ---- the builtin table ----

struct BuiltinTable {
  absl::flat_hash_map<std::string, Value> names;
  absl::flat_hash_map<std::string, Value> types_by_name;  // type(x) results
};

Value MakeImmortal(Object* o) {
  o->MakeImmortal();
  return Value::FromObject(o);
}

// ---- builtin classes: object and the exceptions ----

struct ClassSpec {
  const char* name;
  const char* base;  // Null for object.
  int error_type;    // ErrorType, or -1.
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

const BuiltinTable& Table() {
  static const BuiltinTable* table = [] {
    auto* t = new BuiltinTable();
    struct Entry {
      const char* name;
      BuiltinFn fn;
      bool is_type;
    };
    const Entry entries[] = {
        {"print", Print, false},       {"range", Range, true},         {"len", Len, false},
        {"abs", Abs, false},           {"min", Min, false},            {"max", Max, false},
        {"round", Round, false},       {"int", Int, true},             {"float", Float, true},
        {"str", Str, true},            {"bool", Bool, true},           {"list", List, true},
        {"tuple", Tuple, true},        {"dict", Dict, true},           {"sum", Sum, false},
        {"enumerate", Enumerate, false}, {"zip", Zip, false},          {"sorted", Sorted, false},
        {"reversed", Reversed, false}, {"isinstance", IsInstance, false}, {"any", Any, false},
        {"all", All, false},           {"map", Map, false},            {"filter", Filter, false},
        {"divmod", DivMod, false},     {"pow", Pow, false},            {"repr", Repr, false},
        {"format", FormatBuiltin, false}, {"chr", Chr, false},         {"ord", Ord, false},
        {"type", Type, false},         {"set", Set, true},             {"super", Super, false},
        {"issubclass", IsSubclass, false},
    };
    for (const Entry& e : entries) {
      t->names[e.name] = MakeImmortal(new BuiltinObj(e.name, e.fn, e.is_type));
      if (e.is_type) t->types_by_name[e.name] = t->names[e.name];
    }
    for (const char* name : {"NoneType", "function", "builtin_function_or_method", "method",
                             "module", "AirSimWrapper", "type"}) {
      t->types_by_name[name] = MakeImmortal(new BuiltinObj(name, TypeCannotCreate, true));
    }
    AddClasses(t);
    return t;
  }();
  return *table;
}

bool Type(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "type", kwargs) || !Arity(ev, "type", args, 1, 1)) return false;
  if (args[0].kind() == Kind::kInstance) {
    *out = args[0].instance()->cls;
    return true;
  }
  const auto& types = Table().types_by_name;
  auto it = types.find(std::string(args[0].TypeName()));
  if (it == types.end()) it = types.find("function");
  *out = it->second;
  return true;
}

bool Pow(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "pow", kwargs) || !Arity(ev, "pow", args, 2, 3)) return false;
  if (args.size() == 3 && !args[2].is_none()) {
    int64_t b, e, m;
    if (!ToIndex(ev, args[0], &b) || !ToIndex(ev, args[1], &e) || !ToIndex(ev, args[2], &m)) {
      return ev.Fail(ErrorType::kTypeError,
                     "pow() 3rd argument not allowed unless all arguments are integers");
    }
    if (m == 0) return ev.Fail(ErrorType::kValueError, "pow() 3rd argument cannot be 0");
    if (e < 0) return ev.Fail(ErrorType::kValueError, "pow() negative exponent with modulus is not supported here");
    __int128 mod = m < 0 ? -static_cast<__int128>(m) : m;
    __int128 result = 1 % mod, base = ((b % mod) + mod) % mod;
    while (e > 0) {
      if (e & 1) result = result * base % mod;
      base = base * base % mod;
      e >>= 1;
    }
    int64_t r = static_cast<int64_t>(result);
    if (m < 0 && r != 0) r += m;
    *out = Value::Int(r);
    return true;
  }
  // pow(a, b) is a ** b.
  Value fn = Value();
  (void)fn;
  const Value& a = args[0];
  const Value& b = args[1];
  if (!a.is_number() || !b.is_number()) {
    return ev.Fail(ErrorType::kTypeError, absl::StrCat("unsupported operand type(s) for ** or pow(): '",
                                                       a.TypeName(), "' and '", b.TypeName(), "'"));
  }
  // Reuse the operator through a tiny expression-free path.
  if (a.is_integer() && b.is_integer() && b.int_value() >= 0) {
    int64_t result = 1, base = a.int_value();
    uint64_t e = static_cast<uint64_t>(b.int_value());
    while (e > 0) {
      if ((e & 1) && __builtin_mul_overflow(result, base, &result)) {
        return ev.Fail(ErrorType::kOverflowError, "integer overflow (ints are 64-bit here)");
      }
      e >>= 1;
      if (e > 0 && __builtin_mul_overflow(base, base, &base)) {
        return ev.Fail(ErrorType::kOverflowError, "integer overflow (ints are 64-bit here)");
      }
    }
    *out = Value::Int(result);
    return true;
  }
  double x = a.ToDouble(), y = b.ToDouble();
  if (x == 0 && y < 0) {
    return ev.Fail(ErrorType::kZeroDivisionError, "0.0 cannot be raised to a negative power");
  }
  if (x < 0 && std::isfinite(y) && y != std::floor(y)) {
    return ev.Fail(ErrorType::kValueError,
                   "negative number cannot be raised to a fractional power (complex numbers are "
                   "not supported)");
  }
  double r = std::pow(x, y);
  if (std::isinf(r) && std::isfinite(x) && std::isfinite(y)) {
    return ev.Fail(ErrorType::kOverflowError, "(34, 'Numerical result out of range')");
  }
  *out = Value::Float(r);
  return true;
}

// ---- math ----

bool MathResult(Evaluator& ev, double x, double r, bool can_overflow, Value* out) {
  if (std::isnan(r) && !std::isnan(x)) return ev.Fail(ErrorType::kValueError, "math domain error");
  if (std::isinf(r) && std::isfinite(x)) {
    return can_overflow ? ev.Fail(ErrorType::kOverflowError, "math range error")
                        : ev.Fail(ErrorType::kValueError, "math domain error");
  }
  *out = Value::Float(r);
  return true;
}

template <double (*F)(double), bool kCanOverflow>
bool Math1(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "math function", kwargs) ||
      !Arity(ev, "math function", args, 1, 1)) {
    return false;
  }
  double x;
  if (!ToDouble(ev, args[0], &x)) return false;
  return MathResult(ev, x, F(x), kCanOverflow, out);
}

double Degrees(double x) { return x * (180.0 / M_PI); }
double Radians(double x) { return x * (M_PI / 180.0); }
double Sqrt(double x) { return std::sqrt(x); }
double Sin(double x) { return std::sin(x); }
double Cos(double x) { return std::cos(x); }
double Tan(double x) { return std::tan(x); }
double Asin(double x) { return std::asin(x); }
double Acos(double x) { return std::acos(x); }
double Atan(double x) { return std::atan(x); }
double Sinh(double x) { return std::sinh(x); }
double Cosh(double x) { return std::cosh(x); }
double Tanh(double x) { return std::tanh(x); }
double Asinh(double x) { return std::asinh(x); }
double Acosh(double x) { return std::acosh(x); }
double Atanh(double x) { return std::atanh(x); }
double Exp(double x) { return std::exp(x); }
double Expm1(double x) { return std::expm1(x); }
double Log10(double x) { return x <= 0 ? std::nan("") : std::log10(x); }
double Log2(double x) { return x <= 0 ? std::nan("") : std::log2(x); }
double Log1p(double x) { return x <= -1 ? std::nan("") : std::log1p(x); }
double Fabs(double x) { return std::fabs(x); }
double Cbrt(double x) { return std::cbrt(x); }
double Erf(double x) { return std::erf(x); }

bool Log(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "log", kwargs) || !Arity(ev, "log", args, 1, 2)) return false;
  double x;
  if (!ToDouble(ev, args[0], &x)) return false;
  if (x <= 0) return ev.Fail(ErrorType::kValueError, "math domain error");
  double r = std::log(x);
  if (args.size() == 2) {
    double base;
    if (!ToDouble(ev, args[1], &base)) return false;
    if (base <= 0) return ev.Fail(ErrorType::kValueError, "math domain error");
    double lb = std::log(base);
    if (lb == 0) return ev.Fail(ErrorType::kZeroDivisionError, "float division by zero");
    r /= lb;
  }
  *out = Value::Float(r);
  return true;
}

bool Atan2(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "atan2", kwargs) || !Arity(ev, "atan2", args, 2, 2)) return false;
  double y, x;
  if (!ToDouble(ev, args[0], &y) || !ToDouble(ev, args[1], &x)) return false;
  *out = Value::Float(std::atan2(y, x));
  return true;
}

bool Hypot(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "hypot", kwargs)) return false;
  double acc = 0;
  double maxv = 0;
  std::vector<double> xs;
  for (const Value& v : args) {
    double x = 0;
    if (!ToDouble(ev, v, &x)) return false;
    xs.push_back(std::fabs(x));
    maxv = std::max(maxv, std::fabs(x));
  }
  if (args.size() == 2) {
    *out = Value::Float(std::hypot(xs[0], xs[1]));
    return true;
  }
  for (double x : xs) {
    if (std::isinf(x)) {
      *out = Value::Float(HUGE_VAL);
      return true;
    }
  }
  if (maxv == 0 || std::isnan(maxv)) {
    *out = Value::Float(maxv);
    return true;
  }
  for (double x : xs) acc += (x / maxv) * (x / maxv);
  *out = Value::Float(maxv * std::sqrt(acc));
  return true;
}

bool Dist(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "dist", kwargs) || !Arity(ev, "dist", args, 2, 2)) return false;
  for (const Value& v : args) {
    if (!v.is_list() && !v.is_tuple()) {
      return ev.Fail(ErrorType::kTypeError, "dist(): both points must be sequences");
    }
  }
  const auto& p = args[0].items();
  const auto& q = args[1].items();
  if (p.size() != q.size()) {
    return ev.Fail(ErrorType::kValueError, "both points must have the same number of dimensions");
  }
  Args diffs;
  for (size_t i = 0; i < p.size(); ++i) {
    double a, b;
    if (!ToDouble(ev, p[i], &a) || !ToDouble(ev, q[i], &b)) return false;
    diffs.push_back(Value::Float(a - b));
  }
  Kwargs none;
  return Hypot(ev, diffs, none, out);
}

bool FloorCeil(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out, int mode) {
  const char* name = mode == 0 ? "floor" : mode == 1 ? "ceil" : "trunc";
  if (!NoKwargs(ev, name, kwargs) || !Arity(ev, name, args, 1, 1)) return false;
  if (args[0].is_integer()) {
    *out = Value::Int(args[0].int_value());
    return true;
  }
  double x;
  if (!ToDouble(ev, args[0], &x)) return false;
  double r = mode == 0 ? std::floor(x) : mode == 1 ? std::ceil(x) : std::trunc(x);
  return FloatToInt(ev, r, out);
}
bool Floor(Evaluator& ev, Args& a, Kwargs& k, Value* out) { return FloorCeil(ev, a, k, out, 0); }
bool Ceil(Evaluator& ev, Args& a, Kwargs& k, Value* out) { return FloorCeil(ev, a, k, out, 1); }
bool Trunc(Evaluator& ev, Args& a, Kwargs& k, Value* out) { return FloorCeil(ev, a, k, out, 2); }

bool MathPow(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "pow", kwargs) || !Arity(ev, "pow", args, 2, 2)) return false;
  double x, y;
  if (!ToDouble(ev, args[0], &x) || !ToDouble(ev, args[1], &y)) return false;
  if ((x == 0 && y < 0) || (x < 0 && std::isfinite(y) && y != std::floor(y))) {
    return ev.Fail(ErrorType::kValueError, "math domain error");
  }
  double r = std::pow(x, y);
  if (std::isinf(r) && std::isfinite(x) && std::isfinite(y)) {
    return ev.Fail(ErrorType::kOverflowError, "math range error");
  }
  *out = Value::Float(r);
  return true;
}

bool Fmod(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "fmod", kwargs) || !Arity(ev, "fmod", args, 2, 2)) return false;
  double x, y;
  if (!ToDouble(ev, args[0], &x) || !ToDouble(ev, args[1], &y)) return false;
  if (y == 0 || std::isinf(x)) return ev.Fail(ErrorType::kValueError, "math domain error");
  *out = Value::Float(std::fmod(x, y));
  return true;
}

bool Remainder(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "remainder", kwargs) || !Arity(ev, "remainder", args, 2, 2)) return false;
  double x, y;
  if (!ToDouble(ev, args[0], &x) || !ToDouble(ev, args[1], &y)) return false;
  if (y == 0 || std::isinf(x)) return ev.Fail(ErrorType::kValueError, "math domain error");
  *out = Value::Float(std::remainder(x, y));
  return true;
}

bool CopySign(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "copysign", kwargs) || !Arity(ev, "copysign", args, 2, 2)) return false;
  double x, y;
  if (!ToDouble(ev, args[0], &x) || !ToDouble(ev, args[1], &y)) return false;
  *out = Value::Float(std::copysign(x, y));
  return true;
}

bool IsClose(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  Value rel = Value::Float(1e-9), abs_tol = Value::Float(0.0);
  TakeKwarg(&kwargs, "rel_tol", &rel);
  TakeKwarg(&kwargs, "abs_tol", &abs_tol);
  if (!RejectExtraKwargs(ev, "isclose", kwargs) || !Arity(ev, "isclose", args, 2, 2)) return false;
  double a, b, r, t;
  if (!ToDouble(ev, args[0], &a) || !ToDouble(ev, args[1], &b) || !ToDouble(ev, rel, &r) ||
      !ToDouble(ev, abs_tol, &t)) {
    return false;
  }
  if (r < 0 || t < 0) return ev.Fail(ErrorType::kValueError, "tolerances must be non-negative");
  if (a == b) {
    *out = BoolValue(true);
    return true;
  }
  if (std::isinf(a) || std::isinf(b)) {
    *out = BoolValue(false);
    return true;
  }
  double diff = std::fabs(b - a);
  *out = BoolValue((diff <= std::fabs(r * b)) || (diff <= std::fabs(r * a)) || diff <= t);
  return true;
}

template <int kWhich>
bool FloatPredicate(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "math predicate", kwargs) || !Arity(ev, "math predicate", args, 1, 1)) return false;
  double x;
  if (!ToDouble(ev, args[0], &x)) return false;
  *out = BoolValue(kWhich == 0 ? std::isfinite(x) : kWhich == 1 ? std::isinf(x) : std::isnan(x));
  return true;
}

bool Fsum(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "fsum", kwargs) || !Arity(ev, "fsum", args, 1, 1)) return false;
  std::vector<Value> items;
  if (!ev.Collect(args[0], &items)) return false;
  // Neumaier summation: close to CPython's exact fsum for the values scripts use.
  double sum = 0, c = 0;
  for (const Value& v : items) {
    double x;
    if (!ToDouble(ev, v, &x)) return false;
    double t = sum + x;
    if (std::fabs(sum) >= std::fabs(x)) {
      c += (sum - t) + x;
    } else {
      c += (x - t) + sum;
    }
    sum = t;
  }
  *out = Value::Float(sum + c);
  return true;
}

bool Prod(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  Value start = Value::Int(1);
  TakeKwarg(&kwargs, "start", &start);
  if (!RejectExtraKwargs(ev, "prod", kwargs) || !Arity(ev, "prod", args, 1, 1)) return false;
  std::vector<Value> items;
  if (!ev.Collect(args[0], &items)) return false;
  Value acc = start;
  for (const Value& v : items) {
    if (!acc.is_number() || !v.is_number()) {
      return ev.Fail(ErrorType::kTypeError, absl::StrCat("unsupported operand type(s) for *: '",
                                                         acc.TypeName(), "' and '", v.TypeName(), "'"));
    }
    if (acc.is_integer() && v.is_integer()) {
      int64_t r;
      if (__builtin_mul_overflow(acc.int_value(), v.int_value(), &r)) {
        return ev.Fail(ErrorType::kOverflowError, "integer overflow (ints are 64-bit here)");
      }
      acc = Value::Int(r);
    } else {
      acc = Value::Float(acc.ToDouble() * v.ToDouble());
    }
  }
  *out = std::move(acc);
  return true;
}

bool Factorial(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "factorial", kwargs) || !Arity(ev, "factorial", args, 1, 1)) return false;
  int64_t n;
  if (!ToIndex(ev, args[0], &n)) return false;
  if (n < 0) return ev.Fail(ErrorType::kValueError, "factorial() not defined for negative values");
  int64_t r = 1;
  for (int64_t k = 2; k <= n; ++k) {
    if (__builtin_mul_overflow(r, k, &r)) {
      return ev.Fail(ErrorType::kOverflowError, "integer overflow (ints are 64-bit here)");
    }
  }
  *out = Value::Int(r);
  return true;
}

bool Gcd(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "gcd", kwargs)) return false;
  uint64_t g = 0;
  for (const Value& v : args) {
    int64_t x = 0;
    if (!ToIndex(ev, v, &x)) return false;
    uint64_t m = x < 0 ? ~static_cast<uint64_t>(x) + 1 : static_cast<uint64_t>(x);
    g = std::gcd(g, m);
  }
  if (g > static_cast<uint64_t>(INT64_MAX)) {
    return ev.Fail(ErrorType::kOverflowError, "integer overflow (ints are 64-bit here)");
  }
  *out = Value::Int(static_cast<int64_t>(g));
  return true;
}

bool Modf(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "modf", kwargs) || !Arity(ev, "modf", args, 1, 1)) return false;
  double x, ip;
  if (!ToDouble(ev, args[0], &x)) return false;
  double fp = std::modf(x, &ip);
  *out = ev.NewTuple({Value::Float(fp), Value::Float(ip)});
  return true;
}

}  // namespace

const absl::flat_hash_map<std::string, Value>& Builtins() { return Table().names; }

const Value& MathModule() {
  static const Value* module = [] {
    auto* m = new ModuleObj("math");
    auto add = [m](const char* name, Value v) {
      m->attrs[name] = v;
      m->ordered.emplace_back(name, v);
    };
    auto fn = [&](const char* name, BuiltinFn f) {
      add(name, MakeImmortal(new BuiltinObj(name, f, false)));
    };
    add("pi", Value::Float(M_PI));
    add("e", Value::Float(M_E));
    add("tau", Value::Float(2 * M_PI));
    add("inf", Value::Float(HUGE_VAL));
    add("nan", Value::Float(std::nan("")));
    fn("sqrt", Math1<Sqrt, false>);
    fn("sin", Math1<Sin, false>);
    fn("cos", Math1<Cos, false>);
    fn("tan", Math1<Tan, false>);
    fn("asin", Math1<Asin, false>);
    fn("acos", Math1<Acos, false>);
    fn("atan", Math1<Atan, false>);
    fn("sinh", Math1<Sinh, true>);
    fn("cosh", Math1<Cosh, true>);
    fn("tanh", Math1<Tanh, false>);
    fn("asinh", Math1<Asinh, false>);
    fn("acosh", Math1<Acosh, false>);
    fn("atanh", Math1<Atanh, false>);
    fn("exp", Math1<Exp, true>);
    fn("expm1", Math1<Expm1, true>);
    fn("log10", Math1<Log10, false>);
    fn("log2", Math1<Log2, false>);
    fn("log1p", Math1<Log1p, false>);
    fn("fabs", Math1<Fabs, false>);
    fn("cbrt", Math1<Cbrt, false>);
    fn("erf", Math1<Erf, false>);
    fn("degrees", Math1<Degrees, true>);
    fn("radians", Math1<Radians, false>);
    fn("log", Log);
    fn("atan2", Atan2);
    fn("hypot", Hypot);
    fn("dist", Dist);
    fn("floor", Floor);
    fn("ceil", Ceil);
    fn("trunc", Trunc);
    fn("pow", MathPow);
    fn("fmod", Fmod);
    fn("remainder", Remainder);
    fn("copysign", CopySign);
    fn("isclose", IsClose);
    fn("isfinite", FloatPredicate<0>);
    fn("isinf", FloatPredicate<1>);
    fn("isnan", FloatPredicate<2>);
    fn("fsum", Fsum);
    fn("prod", Prod);
    fn("factorial", Factorial);
    fn("gcd", Gcd);
    fn("modf", Modf);
    m->MakeImmortal();
    return new Value(Value::FromObject(m));
  }();
  return *module;
}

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

bool IsInstanceOfBuiltinType(const Value& v, const BuiltinObj& type) {
  if (v.kind() == Kind::kInstance) return false;
  const std::string& t = type.name;
  if (t == "int") return v.is_integer();
  if (t == "float") return v.is_float();
  if (t == "bool") return v.is_bool();
  if (t == "str") return v.is_str();
  if (t == "list") return v.is_list();
  if (t == "tuple") return v.is_tuple();
  if (t == "dict") return v.is_dict();
  if (t == "range") return v.kind() == Kind::kRange;
  return v.TypeName() == t;
}

}  // namespace uavfarm::script::internal
