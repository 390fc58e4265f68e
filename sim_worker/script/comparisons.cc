// The Evaluator's comparisons: membership, ==/</is and their kin, deep equality and ordering
// of containers, and sorting.
#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "sim_worker/script/interpreter_internal.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {

bool Evaluator::Contains(const Value& container, const Value& item, bool* out) {
  switch (container.kind()) {
    case Kind::kStr:
      if (!item.is_str()) {
        return Fail(ErrorType::kTypeError, absl::StrCat("'in <string>' requires string as left operand, not ",
                                                        item.TypeName()));
      }
      if (!Charge(container.str().size() / 64)) return false;
      *out = container.str().find(item.str()) != std::string::npos;
      return true;
    case Kind::kList:
    case Kind::kTuple:
      for (const Value& v : container.items()) {
        bool eq = false;
        if (!Equal(v, item, &eq)) return false;
        if (eq) {
          *out = true;
          return true;
        }
      }
      *out = false;
      return true;
    case Kind::kDict:
      if (!CheckHashable(item)) return false;
      *out = container.dict()->Find(item) != nullptr;
      return true;
    case Kind::kSet:
      if (!CheckHashable(item)) return false;
      *out = container.set()->Contains(item);
      return true;
    case Kind::kRange: {
      RangeObj* r = container.range();
      *out = false;
      if (item.is_integer() || (item.is_float() && item.float_value() == std::floor(item.float_value()) &&
                                std::fabs(item.float_value()) < 9.2e18)) {
        int64_t x = item.is_float() ? static_cast<int64_t>(item.float_value()) : item.int_value();
        int64_t n = r->Length();
        if (n > 0) {
          // x = start + k*step for 0 <= k < n.
          __int128 diff = static_cast<__int128>(x) - r->start;
          if (diff % r->step == 0) {
            __int128 k = diff / r->step;
            *out = k >= 0 && k < n;
          }
        }
      }
      return true;
    }
    default:
      return Fail(ErrorType::kTypeError,
                  absl::StrCat("argument of type '", container.TypeName(), "' is not iterable"));
  }
}

bool Evaluator::CompareOp(script::CompareOp op, const Value& a, const Value& b, bool* out) {
  if (a.is_set() && b.is_set() && op != CompareOp::kIn && op != CompareOp::kNotIn &&
      op != CompareOp::kIs && op != CompareOp::kIsNot) {
    return SetCompare(op, a, b, out);
  }
  switch (op) {
    case CompareOp::kEq: return Equal(a, b, out);
    case CompareOp::kNe:
      if (!Equal(a, b, out)) return false;
      *out = !*out;
      return true;
    case CompareOp::kLt: return Less(a, b, out);
    case CompareOp::kGt: return Less(b, a, out);
    case CompareOp::kLe:
    case CompareOp::kGe: {
      const Value& x = op == CompareOp::kLe ? a : b;
      const Value& y = op == CompareOp::kLe ? b : a;
      if (x.is_number() && y.is_number()) {
        if (x.is_integer() && y.is_integer()) {
          *out = x.int_value() <= y.int_value();
        } else {
          *out = x.ToDouble() <= y.ToDouble();
        }
        return true;
      }
      bool less = false;
      if (!LessDepth(x, y, 0, &less)) {
        if (!failed_ || result_.error.type != ErrorType::kTypeError) return false;
        result_.error.message = absl::StrCat("'", op == CompareOp::kLe ? "<=" : ">=",
                                             "' not supported between instances of '", a.TypeName(),
                                             "' and '", b.TypeName(), "'");
        return false;
      }
      if (less) {
        *out = true;
        return true;
      }
      return Equal(x, y, out);
    }
    case CompareOp::kIn: return Contains(b, a, out);
    case CompareOp::kNotIn:
      if (!Contains(b, a, out)) return false;
      *out = !*out;
      return true;
    case CompareOp::kIs:
    case CompareOp::kIsNot: {
      bool same = false;
      if (a.kind() != b.kind()) {
        same = false;
      } else if (a.is_heap()) {
        same = a.object() == b.object();
      } else {
        switch (a.kind()) {
          case Kind::kNone: same = true; break;
          case Kind::kBool: same = a.bool_value() == b.bool_value(); break;
          case Kind::kInt: same = a.int_value() == b.int_value(); break;
          default: same = a.float_value() == b.float_value(); break;
        }
      }
      *out = op == CompareOp::kIs ? same : !same;
      return true;
    }
  }
  return false;
}

bool Evaluator::Equal(const Value& a, const Value& b, bool* out) {
  return EqualDepth(a, b, 0, out);
}

bool Evaluator::EqualDepth(const Value& a, const Value& b, int depth, bool* out) {
  if (a.is_number() && b.is_number()) {
    if (a.is_integer() && b.is_integer()) {
      *out = a.int_value() == b.int_value();
    } else {
      *out = a.ToDouble() == b.ToDouble();
    }
    return true;
  }
  if (a.kind() != b.kind()) {
    *out = false;
    return true;
  }
  if (a.is_heap() && a.object() == b.object() && a.kind() != Kind::kFloat) {
    *out = true;  // Identity implies equality for containers (as CPython's list compare).
    return true;
  }
  switch (a.kind()) {
    case Kind::kNone: *out = true; return true;
    case Kind::kStr: *out = a.str() == b.str(); return true;
    case Kind::kList:
    case Kind::kTuple: {
      if (depth > kMaxValueDepth) {
        return Fail(ErrorType::kRecursionError, "maximum recursion depth exceeded in comparison");
      }
      const auto& x = a.items();
      const auto& y = b.items();
      if (x.size() != y.size()) {
        *out = false;
        return true;
      }
      if (!Charge(x.size())) return false;
      for (size_t i = 0; i < x.size(); ++i) {
        Value xi = x[i], yi = y[i];  // Hold: comparison cannot mutate, but be safe.
        if (!EqualDepth(xi, yi, depth + 1, out)) return false;
        if (!*out) return true;
      }
      *out = true;
      return true;
    }
    case Kind::kDict: {
      if (depth > kMaxValueDepth) {
        return Fail(ErrorType::kRecursionError, "maximum recursion depth exceeded in comparison");
      }
      DictObj* x = a.dict();
      DictObj* y = b.dict();
      if (x->size() != y->size()) {
        *out = false;
        return true;
      }
      if (!Charge(x->size())) return false;
      std::vector<std::pair<Value, Value>> entries = x->entries;
      for (const auto& [k, v] : entries) {
        Value* other = y->Find(k);
        if (other == nullptr) {
          *out = false;
          return true;
        }
        Value ov = *other;
        if (!EqualDepth(v, ov, depth + 1, out)) return false;
        if (!*out) return true;
      }
      *out = true;
      return true;
    }
    case Kind::kSet:
      return SetCompare(CompareOp::kEq, a, b, out);
    case Kind::kRange: {
      RangeObj* x = a.range();
      RangeObj* y = b.range();
      int64_t n = x->Length();
      *out = n == y->Length() && (n == 0 || (x->start == y->start && (n == 1 || x->step == y->step)));
      return true;
    }
    default:
      *out = a.object() == b.object();
      return true;
  }
}

bool Evaluator::Less(const Value& a, const Value& b, bool* out) {
  return LessDepth(a, b, 0, out);
}

bool Evaluator::LessDepth(const Value& a, const Value& b, int depth, bool* out) {
  if (a.is_number() && b.is_number()) {
    if (a.is_integer() && b.is_integer()) {
      *out = a.int_value() < b.int_value();
    } else {
      *out = a.ToDouble() < b.ToDouble();
    }
    return true;
  }
  if (a.is_str() && b.is_str()) {
    *out = a.str() < b.str();
    return true;
  }
  if ((a.is_list() && b.is_list()) || (a.is_tuple() && b.is_tuple())) {
    if (depth > kMaxValueDepth) {
      return Fail(ErrorType::kRecursionError, "maximum recursion depth exceeded in comparison");
    }
    const auto& x = a.items();
    const auto& y = b.items();
    size_t n = std::min(x.size(), y.size());
    for (size_t i = 0; i < n; ++i) {
      if (!Charge(1)) return false;
      Value xi = x[i], yi = y[i];
      bool eq = false;
      if (!EqualDepth(xi, yi, depth + 1, &eq)) return false;
      if (!eq) return LessDepth(xi, yi, depth + 1, out);
    }
    *out = x.size() < y.size();
    return true;
  }
  return Fail(ErrorType::kTypeError,
              absl::StrCat("'<' not supported between instances of '", a.TypeName(), "' and '",
                           b.TypeName(), "'"));
}

bool Evaluator::Sort(std::vector<Value>* items, const Value& key_fn, bool reverse) {
  size_t n = items->size();
  std::vector<Value> keys;
  if (!key_fn.is_none()) {
    keys.reserve(n);
    for (const Value& v : *items) {
      Args args{v};
      Kwargs kwargs;
      Value k;
      if (!Call(key_fn, args, kwargs, &k)) return false;
      keys.push_back(std::move(k));
    }
  }
  const std::vector<Value>& sort_keys = key_fn.is_none() ? *items : keys;
  // Stable merge sort of indices: well defined whatever the comparison does (NaN, errors).
  std::vector<size_t> order(n), buffer(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  bool ok = true;
  auto less = [&](size_t x, size_t y) {
    if (!ok) return false;
    bool r = false;
    const Value& kx = sort_keys[x];
    const Value& ky = sort_keys[y];
    if (!(reverse ? Less(ky, kx, &r) : Less(kx, ky, &r)) || !Charge(1)) {
      ok = false;
      return false;
    }
    return r;
  };
  for (size_t width = 1; width < n && ok; width *= 2) {
    for (size_t lo = 0; lo < n; lo += 2 * width) {
      size_t mid = std::min(lo + width, n), hi = std::min(lo + 2 * width, n);
      size_t i = lo, j = mid, k = lo;
      while (i < mid && j < hi) buffer[k++] = less(order[j], order[i]) ? order[j++] : order[i++];
      while (i < mid) buffer[k++] = order[i++];
      while (j < hi) buffer[k++] = order[j++];
    }
    order.swap(buffer);
  }
  if (!ok) return false;
  std::vector<Value> sorted;
  sorted.reserve(n);
  for (size_t i : order) sorted.push_back((*items)[i]);
  *items = std::move(sorted);
  return true;
}

}  // namespace uavfarm::script::internal
