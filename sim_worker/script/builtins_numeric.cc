// Numeric builtins: abs, min, max, round, sum, divmod, pow.
#include <charconv>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "sim_worker/script/builtins_internal.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {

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

namespace {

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
    bool better = false;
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

}  // namespace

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
  int64_t n = 0;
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
    int64_t result = 0;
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
      int64_t r = 0;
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

bool Pow(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "pow", kwargs) || !Arity(ev, "pow", args, 2, 3)) return false;
  if (args.size() == 3 && !args[2].is_none()) {
    int64_t b = 0, e = 0, m = 0;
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

}  // namespace uavfarm::script::internal
