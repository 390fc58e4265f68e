// Internal to the interpreter: what the Evaluator's files share beyond runtime.h (the iterator
// over builtin iterables, UTF-8 code point helpers, the nesting bound of value recursion). Not
// part of the library's public API.
#ifndef UAVFARM_SIM_WORKER_SCRIPT_INTERPRETER_INTERNAL_H_
#define UAVFARM_SIM_WORKER_SCRIPT_INTERPRETER_INTERNAL_H_

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {

// Nesting bound of repr/==/< over containers (CPython raises RecursionError there too).
constexpr int kMaxValueDepth = 100;

inline size_t Utf8CharLen(unsigned char lead) {
  if (lead < 0x80) return 1;
  if (lead >= 0xF0) return 4;
  if (lead >= 0xE0) return 3;
  if (lead >= 0xC0) return 2;
  return 1;
}

inline bool IsAscii(const std::string& s) {
  for (unsigned char c : s) {
    if (c >= 0x80) return false;
  }
  return true;
}

// Byte offsets of each code point of s, plus s.size() at the end.
inline std::vector<size_t> CodePointOffsets(const std::string& s) {
  std::vector<size_t> offsets;
  size_t i = 0;
  while (i < s.size()) {
    offsets.push_back(i);
    i += Utf8CharLen(static_cast<unsigned char>(s[i]));
  }
  offsets.push_back(s.size());
  return offsets;
}

// ---- iteration ----------------------------------------------------------------------------------

class Evaluator::Iter {
 public:
  bool Init(Evaluator& ev, const Value& v) {
    source_ = v;
    switch (v.kind()) {
      case Kind::kList:
      case Kind::kTuple:
      case Kind::kRange:
        return true;
      case Kind::kStr:
        return true;
      case Kind::kDict:
        keys_.reserve(v.dict()->size());
        for (const auto& [k, val] : v.dict()->entries) keys_.push_back(k);
        return true;
      case Kind::kSet:
        keys_ = v.set()->Keys();
        return true;
      default:
        return ev.Fail(ErrorType::kTypeError,
                       absl::StrCat("'", v.TypeName(), "' object is not iterable"));
    }
  }

  bool Next(Value* out) {
    switch (source_.kind()) {
      case Kind::kList: {
        const auto& items = source_.list()->items;  // Live: appends during the loop are seen.
        if (index_ >= items.size()) return false;
        *out = items[index_++];
        return true;
      }
      case Kind::kTuple: {
        const auto& items = source_.tuple()->items;
        if (index_ >= items.size()) return false;
        *out = items[index_++];
        return true;
      }
      case Kind::kRange: {
        RangeObj* r = source_.range();
        if (static_cast<int64_t>(index_) >= r->Length()) return false;
        *out = Value::Int(r->At(static_cast<int64_t>(index_++)));
        return true;
      }
      case Kind::kStr: {
        const std::string& s = source_.str();
        if (index_ >= s.size()) return false;
        size_t len = std::min(Utf8CharLen(static_cast<unsigned char>(s[index_])), s.size() - index_);
        *out = Value::Str(s.substr(index_, len));
        index_ += len;
        return true;
      }
      case Kind::kDict:
      case Kind::kSet:
        if (index_ >= keys_.size()) return false;
        *out = keys_[index_++];
        return true;
      default:
        return false;
    }
  }

 private:
  Value source_;
  size_t index_ = 0;
  std::vector<Value> keys_;
};

}  // namespace uavfarm::script::internal

#endif  // UAVFARM_SIM_WORKER_SCRIPT_INTERPRETER_INTERNAL_H_
