// The Evaluator's attribute access on builtin values and item access (index, slice, store,
// delete) on str, list, tuple, range and dict. Attributes of classes and instances are in
// objects.cc.
#include <utility>

#include "absl/strings/str_cat.h"
#include "sim_worker/script/interpreter_internal.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {

bool Evaluator::GetAttr(const Value& obj, const std::string& name, Value* out) {
  switch (obj.kind()) {
    case Kind::kModule: {
      auto* m = static_cast<ModuleObj*>(obj.object());
      auto it = m->attrs.find(name);
      if (it == m->attrs.end()) {
        return Fail(ErrorType::kAttributeError,
                    absl::StrCat("module '", m->name, "' has no attribute '", name, "'"));
      }
      *out = it->second;
      return true;
    }
    case Kind::kSkillHost: {
      SkillHost* host = static_cast<SkillHostObj*>(obj.object())->host;
      if (!host->HasSkill(name)) {
        return Fail(ErrorType::kAttributeError, absl::StrCat("'", host->TypeName(),
                                                             "' object has no attribute '", name, "'"));
      }
      *out = Value::FromObject(new BoundMethodObj(obj, name, nullptr));
      return true;
    }
    case Kind::kInstance:
    case Kind::kClass:
    case Kind::kSuper:
      return GetObjectAttr(obj, name, out);
    default: {
      MethodFn fn = FindMethod(obj.kind(), name);
      if (fn == nullptr) {
        return Fail(ErrorType::kAttributeError,
                    absl::StrCat("'", obj.TypeName(), "' object has no attribute '", name, "'"));
      }
      *out = Value::FromObject(new BoundMethodObj(obj, name, fn));
      return true;
    }
  }
}

namespace {

// Python's index normalisation; false when out of range.
bool NormalizeIndex(int64_t index, size_t size, size_t* out) {
  int64_t n = static_cast<int64_t>(size);
  if (index < 0) index += n;
  if (index < 0 || index >= n) return false;
  *out = static_cast<size_t>(index);
  return true;
}

}  // namespace

bool Evaluator::GetItem(const Value& obj, const Value& index, Value* out) {
  switch (obj.kind()) {
    case Kind::kList:
    case Kind::kTuple:
    case Kind::kStr:
    case Kind::kRange: {
      const char* type = obj.kind() == Kind::kList ? "list"
                         : obj.kind() == Kind::kTuple ? "tuple"
                         : obj.kind() == Kind::kStr ? "string" : "range object";
      if (!index.is_integer()) {
        return Fail(ErrorType::kTypeError,
                    absl::StrCat(obj.kind() == Kind::kStr ? "string" : obj.TypeName(),
                                 " indices must be integers", obj.kind() == Kind::kRange ? "" : " or slices",
                                 ", not ", index.TypeName()));
      }
      size_t i = 0;
      if (obj.kind() == Kind::kStr) {
        const std::string& s = obj.str();
        if (IsAscii(s)) {
          if (!NormalizeIndex(index.int_value(), s.size(), &i)) {
            return Fail(ErrorType::kIndexError, "string index out of range");
          }
          *out = Value::Str(std::string(1, s[i]));
          return true;
        }
        std::vector<size_t> offsets = CodePointOffsets(s);
        if (!NormalizeIndex(index.int_value(), offsets.size() - 1, &i)) {
          return Fail(ErrorType::kIndexError, "string index out of range");
        }
        *out = Value::Str(s.substr(offsets[i], offsets[i + 1] - offsets[i]));
        return true;
      }
      if (obj.kind() == Kind::kRange) {
        RangeObj* r = obj.range();
        int64_t n = r->Length();
        int64_t k = index.int_value();
        if (k < 0) k += n;
        if (k < 0 || k >= n) return Fail(ErrorType::kIndexError, "range object index out of range");
        *out = Value::Int(r->At(k));
        return true;
      }
      const auto& items = obj.items();
      if (!NormalizeIndex(index.int_value(), items.size(), &i)) {
        return Fail(ErrorType::kIndexError, absl::StrCat(type, " index out of range"));
      }
      *out = items[i];
      return true;
    }
    case Kind::kDict: {
      if (!CheckHashable(index)) return false;
      Value* v = obj.dict()->Find(index);
      if (v == nullptr) return FailKeyError(index);
      *out = *v;
      return true;
    }
    default:
      return Fail(ErrorType::kTypeError,
                  absl::StrCat("'", obj.TypeName(), "' object is not subscriptable"));
  }
}

bool Evaluator::SetItem(const Value& obj, const Value& index, Value value) {
  if (obj.is_list()) {
    if (!index.is_integer()) {
      return Fail(ErrorType::kTypeError, absl::StrCat("list indices must be integers or slices, not ",
                                                      index.TypeName()));
    }
    size_t i = 0;
    auto& items = obj.list()->items;
    if (!NormalizeIndex(index.int_value(), items.size(), &i)) {
      return Fail(ErrorType::kIndexError, "list assignment index out of range");
    }
    items[i] = std::move(value);
    return true;
  }
  if (obj.is_dict()) {
    if (!CheckHashable(index)) return false;
    obj.dict()->Set(index, std::move(value));
    return CheckContainerSize(obj.dict()->size(), "dict");
  }
  if (obj.is_tuple() || obj.is_str() || obj.kind() == Kind::kRange) {
    return Fail(ErrorType::kTypeError,
                absl::StrCat("'", obj.TypeName(), "' object does not support item assignment"));
  }
  return Fail(ErrorType::kTypeError,
              absl::StrCat("'", obj.TypeName(), "' object does not support item assignment"));
}

bool Evaluator::DelItem(const Value& obj, const Value& index) {
  if (obj.is_list()) {
    if (!index.is_integer()) {
      return Fail(ErrorType::kTypeError, absl::StrCat("list indices must be integers or slices, not ",
                                                      index.TypeName()));
    }
    size_t i = 0;
    auto& items = obj.list()->items;
    if (!NormalizeIndex(index.int_value(), items.size(), &i)) {
      return Fail(ErrorType::kIndexError, "list assignment index out of range");
    }
    Value removed = std::move(items[i]);
    items.erase(items.begin() + static_cast<std::ptrdiff_t>(i));
    return Charge(items.size() - i);
  }
  if (obj.is_dict()) {
    if (!CheckHashable(index)) return false;
    if (!obj.dict()->Erase(index)) return FailKeyError(index);
    return true;
  }
  return Fail(ErrorType::kTypeError,
              absl::StrCat("'", obj.TypeName(), "' object does not support item deletion"));
}

bool Evaluator::GetSlice(const Value& obj, const Value& lower, const Value& upper,
                         const Value& step_value, Value* out) {
  auto as_index = [&](const Value& v, int64_t* out_i) {
    if (!v.is_integer()) {
      return Fail(ErrorType::kTypeError,
                  "slice indices must be integers or None or have an __index__ method");
    }
    *out_i = v.int_value();
    return true;
  };
  int64_t step = 1;
  if (!step_value.is_none() && !as_index(step_value, &step)) return false;
  if (step == 0) return Fail(ErrorType::kValueError, "slice step cannot be zero");
  if (step == INT64_MIN) step = -INT64_MAX;

  bool is_str = obj.is_str();
  std::vector<size_t> offsets;
  int64_t length = 0;
  if (is_str) {
    if (IsAscii(obj.str())) {
      length = static_cast<int64_t>(obj.str().size());
    } else {
      offsets = CodePointOffsets(obj.str());
      length = static_cast<int64_t>(offsets.size() - 1);
    }
  } else if (obj.is_list() || obj.is_tuple()) {
    length = static_cast<int64_t>(obj.items().size());
  } else if (obj.kind() == Kind::kRange) {
    length = obj.range()->Length();
  } else {
    return Fail(ErrorType::kTypeError,
                absl::StrCat("'", obj.TypeName(), "' object is not subscriptable"));
  }
  // PySlice_AdjustIndices.
  int64_t start = 0, stop = 0;
  auto adjust = [&](const Value& v, int64_t def, int64_t* res) {
    if (v.is_none()) {
      *res = def;
      return true;
    }
    int64_t x = 0;  // Set by as_index; GCC at -O3 cannot see that.
    if (!as_index(v, &x)) return false;
    if (x < 0) {
      x = x < -length ? (step < 0 ? -1 : 0) : x + length;
    } else if (x >= length) {
      x = step < 0 ? length - 1 : length;
    }
    *res = x;
    return true;
  };
  if (!adjust(lower, step < 0 ? length - 1 : 0, &start)) return false;
  if (!adjust(upper, step < 0 ? -1 : length, &stop)) return false;
  int64_t count = 0;
  if (step > 0 && start < stop) count = (stop - start - 1) / step + 1;
  if (step < 0 && stop < start) count = (start - stop - 1) / (-step) + 1;
  if (!Charge(static_cast<uint64_t>(count))) return false;

  if (obj.kind() == Kind::kRange) {
    RangeObj* r = obj.range();
    // Elements start..: r->At(start + k*step). Expressed as a new range.
    int64_t new_start = r->start + start * r->step;
    int64_t new_step = r->step * step;
    int64_t new_stop = new_start + count * new_step;
    *out = Value::FromObject(new RangeObj(new_start, new_stop, new_step));
    return true;
  }
  if (is_str) {
    const std::string& s = obj.str();
    std::string result;
    if (offsets.empty()) {
      if (step == 1) {
        result = s.substr(static_cast<size_t>(start), static_cast<size_t>(count));
      } else {
        result.reserve(static_cast<size_t>(count));
        for (int64_t k = 0; k < count; ++k) result.push_back(s[static_cast<size_t>(start + k * step)]);
      }
    } else {
      for (int64_t k = 0; k < count; ++k) {
        size_t cp = static_cast<size_t>(start + k * step);
        result.append(s, offsets[cp], offsets[cp + 1] - offsets[cp]);
      }
    }
    *out = Value::Str(std::move(result));
    return true;
  }
  const auto& items = obj.items();
  std::vector<Value> result;
  result.reserve(static_cast<size_t>(count));
  for (int64_t k = 0; k < count; ++k) result.push_back(items[static_cast<size_t>(start + k * step)]);
  *out = obj.is_list() ? NewList(std::move(result)) : NewTuple(std::move(result));
  return true;
}

}  // namespace uavfarm::script::internal
