// Builtins over iterables and output: print, range, len, enumerate, zip, sorted, reversed, any,
// all, map, filter.
#include <algorithm>

#include "absl/strings/str_cat.h"
#include "sim_worker/script/builtins_internal.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {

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

bool Enumerate(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  Value start_v = Value::Int(0);
  if (TakeKwarg(&kwargs, "start", &start_v) && args.size() > 1) {
    return ev.Fail(ErrorType::kTypeError, "enumerate() got multiple values for argument 'start'");
  }
  if (!RejectExtraKwargs(ev, "enumerate", kwargs) || !Arity(ev, "enumerate", args, 1, 2)) return false;
  if (args.size() == 2) start_v = args[1];
  int64_t start = 0;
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

namespace {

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

}  // namespace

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
    bool keep = false;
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

}  // namespace uavfarm::script::internal
