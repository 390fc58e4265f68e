// The `math` module: CPython's functions and constants over doubles, with its domain and
// overflow errors.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "absl/strings/str_cat.h"
#include "sim_worker/script/builtins_internal.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {

namespace {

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
  double x = 0;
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
  double x = 0;
  if (!ToDouble(ev, args[0], &x)) return false;
  if (x <= 0) return ev.Fail(ErrorType::kValueError, "math domain error");
  double r = std::log(x);
  if (args.size() == 2) {
    double base = 0;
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
  double y = 0, x = 0;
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
    double a = 0, b = 0;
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
  double x = 0;
  if (!ToDouble(ev, args[0], &x)) return false;
  double r = mode == 0 ? std::floor(x) : mode == 1 ? std::ceil(x) : std::trunc(x);
  return FloatToInt(ev, r, out);
}

bool Floor(Evaluator& ev, Args& a, Kwargs& k, Value* out) { return FloorCeil(ev, a, k, out, 0); }

bool Ceil(Evaluator& ev, Args& a, Kwargs& k, Value* out) { return FloorCeil(ev, a, k, out, 1); }

bool Trunc(Evaluator& ev, Args& a, Kwargs& k, Value* out) { return FloorCeil(ev, a, k, out, 2); }

bool MathPow(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "pow", kwargs) || !Arity(ev, "pow", args, 2, 2)) return false;
  double x = 0, y = 0;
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
  double x = 0, y = 0;
  if (!ToDouble(ev, args[0], &x) || !ToDouble(ev, args[1], &y)) return false;
  if (y == 0 || std::isinf(x)) return ev.Fail(ErrorType::kValueError, "math domain error");
  *out = Value::Float(std::fmod(x, y));
  return true;
}

bool Remainder(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "remainder", kwargs) || !Arity(ev, "remainder", args, 2, 2)) return false;
  double x = 0, y = 0;
  if (!ToDouble(ev, args[0], &x) || !ToDouble(ev, args[1], &y)) return false;
  if (y == 0 || std::isinf(x)) return ev.Fail(ErrorType::kValueError, "math domain error");
  *out = Value::Float(std::remainder(x, y));
  return true;
}

bool CopySign(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "copysign", kwargs) || !Arity(ev, "copysign", args, 2, 2)) return false;
  double x = 0, y = 0;
  if (!ToDouble(ev, args[0], &x) || !ToDouble(ev, args[1], &y)) return false;
  *out = Value::Float(std::copysign(x, y));
  return true;
}

bool IsClose(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  Value rel = Value::Float(1e-9), abs_tol = Value::Float(0.0);
  TakeKwarg(&kwargs, "rel_tol", &rel);
  TakeKwarg(&kwargs, "abs_tol", &abs_tol);
  if (!RejectExtraKwargs(ev, "isclose", kwargs) || !Arity(ev, "isclose", args, 2, 2)) return false;
  double a = 0, b = 0, r = 0, t = 0;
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
  double x = 0;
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
    double x = 0;  // Set by ToDouble; GCC at -O3 cannot see that.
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
      int64_t r = 0;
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
  int64_t n = 0;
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
  double x = 0, ip = 0;
  if (!ToDouble(ev, args[0], &x)) return false;
  double fp = std::modf(x, &ip);
  *out = ev.NewTuple({Value::Float(fp), Value::Float(ip)});
  return true;
}

}  // namespace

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

}  // namespace uavfarm::script::internal
