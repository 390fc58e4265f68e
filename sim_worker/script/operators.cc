// The Evaluator's unary and binary arithmetic, bitwise and sequence operators (int, float,
// str, list, tuple; sets are in objects.cc).
#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {

bool Evaluator::UnaryOp(script::UnaryOp op, const Value& v, Value* out) {
  if (op == UnaryOp::kNot) {
    *out = Value::Bool(!Truthy(v));
    return true;
  }
  if (v.is_integer()) {
    int64_t i = v.int_value();
    switch (op) {
      case UnaryOp::kNeg:
        if (i == INT64_MIN) return Fail(ErrorType::kOverflowError, "integer overflow (ints are 64-bit here)");
        *out = Value::Int(-i);
        return true;
      case UnaryOp::kPos: *out = Value::Int(i); return true;
      case UnaryOp::kInvert: *out = Value::Int(~i); return true;
      default: break;
    }
  }
  if (v.is_float()) {
    if (op == UnaryOp::kNeg) {
      *out = Value::Float(-v.float_value());
      return true;
    }
    if (op == UnaryOp::kPos) {
      *out = v;
      return true;
    }
  }
  const char* sym = op == UnaryOp::kNeg ? "-" : op == UnaryOp::kPos ? "+" : "~";
  return Fail(ErrorType::kTypeError,
              absl::StrCat("bad operand type for unary ", sym, ": '", v.TypeName(), "'"));
}

bool Evaluator::IntOp(script::BinaryOp op, int64_t a, int64_t b, Value* out) {
  auto overflow = [&]() {
    return Fail(ErrorType::kOverflowError, "integer overflow (ints are 64-bit here)");
  };
  int64_t r = 0;
  switch (op) {
    case BinaryOp::kAdd:
      if (__builtin_add_overflow(a, b, &r)) return overflow();
      *out = Value::Int(r);
      return true;
    case BinaryOp::kSub:
      if (__builtin_sub_overflow(a, b, &r)) return overflow();
      *out = Value::Int(r);
      return true;
    case BinaryOp::kMul:
      if (__builtin_mul_overflow(a, b, &r)) return overflow();
      *out = Value::Int(r);
      return true;
    case BinaryOp::kDiv:
      if (b == 0) return Fail(ErrorType::kZeroDivisionError, "division by zero");
      *out = Value::Float(static_cast<double>(a) / static_cast<double>(b));
      return true;
    case BinaryOp::kFloorDiv: {
      if (b == 0) return Fail(ErrorType::kZeroDivisionError, "integer division or modulo by zero");
      if (a == INT64_MIN && b == -1) return overflow();
      int64_t q = a / b;
      if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
      *out = Value::Int(q);
      return true;
    }
    case BinaryOp::kMod: {
      if (b == 0) return Fail(ErrorType::kZeroDivisionError, "integer modulo by zero");
      if (b == -1) {
        *out = Value::Int(0);
        return true;
      }
      int64_t m = a % b;
      if (m != 0 && ((m < 0) != (b < 0))) m += b;
      *out = Value::Int(m);
      return true;
    }
    case BinaryOp::kPow: {
      if (b < 0) {
        if (a == 0) {
          return Fail(ErrorType::kZeroDivisionError, "0.0 cannot be raised to a negative power");
        }
        *out = Value::Float(std::pow(static_cast<double>(a), static_cast<double>(b)));
        return true;
      }
      int64_t result = 1, base = a;
      uint64_t e = static_cast<uint64_t>(b);
      while (e > 0) {
        if (e & 1) {
          if (__builtin_mul_overflow(result, base, &result)) return overflow();
        }
        e >>= 1;
        if (e > 0 && __builtin_mul_overflow(base, base, &base)) return overflow();
      }
      *out = Value::Int(result);
      return true;
    }
    case BinaryOp::kLShift: {
      if (b < 0) return Fail(ErrorType::kValueError, "negative shift count");
      if (a == 0) {
        *out = Value::Int(0);
        return true;
      }
      if (b >= 63) return overflow();
      int64_t shifted = static_cast<int64_t>(static_cast<uint64_t>(a) << b);
      if ((shifted >> b) != a) return overflow();
      *out = Value::Int(shifted);
      return true;
    }
    case BinaryOp::kRShift:
      if (b < 0) return Fail(ErrorType::kValueError, "negative shift count");
      *out = Value::Int(b >= 63 ? (a < 0 ? -1 : 0) : (a >> b));
      return true;
    case BinaryOp::kBitAnd: *out = Value::Int(a & b); return true;
    case BinaryOp::kBitOr: *out = Value::Int(a | b); return true;
    case BinaryOp::kBitXor: *out = Value::Int(a ^ b); return true;
    case BinaryOp::kMatMul: break;
  }
  return Fail(ErrorType::kTypeError, "unsupported operand type(s) for @: 'int' and 'int'");
}

bool Evaluator::FloatOp(script::BinaryOp op, double a, double b, Value* out) {
  switch (op) {
    case BinaryOp::kAdd: *out = Value::Float(a + b); return true;
    case BinaryOp::kSub: *out = Value::Float(a - b); return true;
    case BinaryOp::kMul: *out = Value::Float(a * b); return true;
    case BinaryOp::kDiv:
      if (b == 0) return Fail(ErrorType::kZeroDivisionError, "float division by zero");
      *out = Value::Float(a / b);
      return true;
    case BinaryOp::kFloorDiv:
    case BinaryOp::kMod: {
      if (b == 0) {
        return Fail(ErrorType::kZeroDivisionError,
                    op == BinaryOp::kMod ? "float modulo" : "float floor division by zero");
      }
      // CPython's float_divmod.
      double mod = std::fmod(a, b);
      double div = (a - mod) / b;
      if (mod != 0) {
        if ((b < 0) != (mod < 0)) {
          mod += b;
          div -= 1.0;
        }
      } else {
        mod = std::copysign(0.0, b);
      }
      double floordiv = 0;
      if (div != 0) {
        floordiv = std::floor(div);
        if (div - floordiv > 0.5) floordiv += 1.0;
      } else {
        floordiv = std::copysign(0.0, a / b);
      }
      *out = Value::Float(op == BinaryOp::kMod ? mod : floordiv);
      return true;
    }
    case BinaryOp::kPow: {
      if (a == 0 && b < 0) {
        return Fail(ErrorType::kZeroDivisionError, "0.0 cannot be raised to a negative power");
      }
      if (a < 0 && std::isfinite(b) && b != std::floor(b)) {
        return Fail(ErrorType::kValueError,
                    "negative number cannot be raised to a fractional power (complex numbers "
                    "are not supported)");
      }
      double r = std::pow(a, b);
      if (std::isinf(r) && std::isfinite(a) && std::isfinite(b)) {
        return Fail(ErrorType::kOverflowError, "(34, 'Numerical result out of range')");
      }
      *out = Value::Float(r);
      return true;
    }
    default:
      break;
  }
  return Fail(ErrorType::kTypeError, absl::StrCat("unsupported operand type(s) for ",
                                                  BinaryOpSymbol(op), ": 'float' and 'float'"));
}

// Long (~120 lines) on purpose: one dispatch on the operand kinds (sets, ints, numbers, then
// str/list/tuple concatenation and repetition, then str % args), whose order decides which case
// and which TypeError a mixed-type operation gets; split up, that order would be spread out.
bool Evaluator::BinaryOp(script::BinaryOp op, const Value& a, const Value& b, Value* out,
                         bool in_place) {
  if (a.is_set() && b.is_set() &&
      (op == BinaryOp::kBitOr || op == BinaryOp::kBitAnd || op == BinaryOp::kSub ||
       op == BinaryOp::kBitXor)) {
    return SetOp(op, a, b, out, in_place);
  }
  if (a.is_integer() && b.is_integer()) {
    if (a.is_bool() && b.is_bool() &&
        (op == BinaryOp::kBitAnd || op == BinaryOp::kBitOr || op == BinaryOp::kBitXor)) {
      bool x = a.bool_value(), y = b.bool_value();
      *out = Value::Bool(op == BinaryOp::kBitAnd ? (x && y) : op == BinaryOp::kBitOr ? (x || y) : (x != y));
      return true;
    }
    return IntOp(op, a.int_value(), b.int_value(), out);
  }
  if (a.is_number() && b.is_number()) {
    if (op == BinaryOp::kLShift || op == BinaryOp::kRShift || op == BinaryOp::kBitAnd ||
        op == BinaryOp::kBitOr || op == BinaryOp::kBitXor || op == BinaryOp::kMatMul) {
      return Fail(ErrorType::kTypeError,
                  absl::StrCat("unsupported operand type(s) for ", BinaryOpSymbol(op), ": '",
                               a.TypeName(), "' and '", b.TypeName(), "'"));
    }
    return FloatOp(op, a.ToDouble(), b.ToDouble(), out);
  }
  // Sequences.
  if (op == BinaryOp::kAdd) {
    if (a.is_str() && b.is_str()) {
      if (!CheckStringSize(a.str().size() + b.str().size())) return false;
      *out = Value::Str(a.str() + b.str());
      return true;
    }
    if ((a.is_list() && b.is_list()) || (a.is_tuple() && b.is_tuple())) {
      const auto& x = a.items();
      const auto& y = b.items();
      if (!CheckContainerSize(x.size() + y.size(), a.TypeName())) return false;
      if (!Charge(x.size() + y.size())) return false;
      if (in_place && a.is_list()) {
        // `lst += other` extends in place, as in Python.
        std::vector<Value> copy = y;
        auto& items = a.list()->items;
        items.insert(items.end(), copy.begin(), copy.end());
        a.list()->Account(sizeof(ListObj) + items.size() * sizeof(Value));
        *out = a;
        return true;
      }
      std::vector<Value> items;
      items.reserve(x.size() + y.size());
      items.insert(items.end(), x.begin(), x.end());
      items.insert(items.end(), y.begin(), y.end());
      *out = a.is_list() ? NewList(std::move(items)) : NewTuple(std::move(items));
      return true;
    }
    if (in_place && a.is_list() && (b.is_tuple() || b.is_str() || b.kind() == Kind::kRange ||
                                    b.is_dict())) {
      std::vector<Value> extra;
      if (!Collect(b, &extra)) return false;
      auto& items = a.list()->items;
      if (!CheckContainerSize(items.size() + extra.size(), "list")) return false;
      items.insert(items.end(), extra.begin(), extra.end());
      a.list()->Account(sizeof(ListObj) + items.size() * sizeof(Value));
      *out = a;
      return true;
    }
    if (a.is_list() || a.is_tuple() || a.is_str()) {
      return Fail(ErrorType::kTypeError,
                  absl::StrCat("can only concatenate ", a.is_str() ? "str" : a.TypeName(),
                               " (not \"", b.TypeName(), "\") to ", a.is_str() ? "str" : a.TypeName()));
    }
  }
  if (op == BinaryOp::kMul) {
    const Value* seq = nullptr;
    const Value* count = nullptr;
    if ((a.is_str() || a.is_list() || a.is_tuple()) && b.is_integer()) {
      seq = &a;
      count = &b;
    } else if ((b.is_str() || b.is_list() || b.is_tuple()) && a.is_integer()) {
      seq = &b;
      count = &a;
    }
    if (seq != nullptr) {
      int64_t n = std::max<int64_t>(count->int_value(), 0);
      if (seq->is_str()) {
        const std::string& s = seq->str();
        if (!s.empty() && static_cast<uint64_t>(n) > limits_.max_string_size / s.size() + 1) {
          return CheckStringSize(limits_.max_string_size + 1);
        }
        if (!CheckStringSize(s.size() * static_cast<uint64_t>(n))) return false;
        std::string r;
        r.reserve(s.size() * static_cast<size_t>(n));
        for (int64_t k = 0; k < n; ++k) r += s;
        *out = Value::Str(std::move(r));
        return true;
      }
      const auto& items = seq->items();
      if (!items.empty() && static_cast<uint64_t>(n) > limits_.max_container_size / items.size() + 1) {
        return CheckContainerSize(limits_.max_container_size + 1, seq->TypeName());
      }
      uint64_t total = items.size() * static_cast<uint64_t>(n);
      if (!CheckContainerSize(total, seq->TypeName())) return false;
      if (!Charge(total)) return false;
      std::vector<Value> r;
      r.reserve(static_cast<size_t>(total));
      for (int64_t k = 0; k < n; ++k) r.insert(r.end(), items.begin(), items.end());
      if (in_place && seq == &a && a.is_list()) {
        a.list()->items = std::move(r);
        a.list()->Account(sizeof(ListObj) + total * sizeof(Value));
        *out = a;
        return true;
      }
      *out = seq->is_list() ? NewList(std::move(r)) : NewTuple(std::move(r));
      return true;
    }
  }
  if (op == BinaryOp::kMod && a.is_str()) return PercentFormat(a.str(), b, out);
  std::string sym = BinaryOpSymbol(op);
  if (in_place) sym += "=";
  return Fail(ErrorType::kTypeError,
              absl::StrCat("unsupported operand type(s) for ", sym, ": '", a.TypeName(), "' and '",
                           b.TypeName(), "'"));
}

}  // namespace uavfarm::script::internal
