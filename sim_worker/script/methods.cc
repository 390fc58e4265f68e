// Methods of builtin values: list, tuple, dict, str and float.
#include <algorithm>
#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {
namespace {

bool Arity(Evaluator& ev, const char* name, const Args& args, const Kwargs& kwargs, size_t min,
           size_t max) {
  if (!kwargs.empty()) {
    return ev.Fail(ErrorType::kTypeError, absl::StrCat(name, "() takes no keyword arguments"));
  }
  if (args.size() >= min && args.size() <= max) return true;
  if (min == max) {
    return ev.Fail(ErrorType::kTypeError,
                   absl::StrCat(name, "() takes exactly ", min, " argument", min == 1 ? "" : "s",
                                " (", args.size(), " given)"));
  }
  return ev.Fail(ErrorType::kTypeError, absl::StrCat(name, "() takes from ", min, " to ", max,
                                                     " arguments (", args.size(), " given)"));
}

bool Index(Evaluator& ev, const Value& v, int64_t* out) {
  if (!v.is_integer()) {
    return ev.Fail(ErrorType::kTypeError,
                   absl::StrCat("'", v.TypeName(), "' object cannot be interpreted as an integer"));
  }
  *out = v.int_value();
  return true;
}

void Reaccount(ListObj* l) { l->Account(sizeof(ListObj) + l->items.size() * sizeof(Value)); }

// ---- list ----

bool ListAppend(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "append", args, kwargs, 1, 1)) return false;
  auto& items = self.list()->items;
  if (!ev.CheckContainerSize(items.size() + 1, "list")) return false;
  items.push_back(std::move(args[0]));
  if ((items.size() & 63) == 0) Reaccount(self.list());
  *out = Value();
  return true;
}

bool ListExtend(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "extend", args, kwargs, 1, 1)) return false;
  std::vector<Value> extra;
  if (!ev.Collect(args[0], &extra)) return false;
  auto& items = self.list()->items;
  if (!ev.CheckContainerSize(items.size() + extra.size(), "list")) return false;
  items.insert(items.end(), extra.begin(), extra.end());
  Reaccount(self.list());
  *out = Value();
  return true;
}

bool ListInsert(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "insert", args, kwargs, 2, 2)) return false;
  int64_t i = 0;
  if (!Index(ev, args[0], &i)) return false;
  auto& items = self.list()->items;
  if (!ev.CheckContainerSize(items.size() + 1, "list")) return false;
  int64_t n = static_cast<int64_t>(items.size());
  if (i < 0) i = std::max<int64_t>(0, i + n);
  i = std::min(i, n);
  items.insert(items.begin() + i, std::move(args[1]));
  Reaccount(self.list());
  *out = Value();
  return ev.Charge(static_cast<uint64_t>(n - i));
}

bool ListPop(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "pop", args, kwargs, 0, 1)) return false;
  auto& items = self.list()->items;
  if (items.empty()) return ev.Fail(ErrorType::kIndexError, "pop from empty list");
  int64_t i = -1;
  if (!args.empty() && !Index(ev, args[0], &i)) return false;
  int64_t n = static_cast<int64_t>(items.size());
  if (i < 0) i += n;
  if (i < 0 || i >= n) return ev.Fail(ErrorType::kIndexError, "pop index out of range");
  *out = std::move(items[static_cast<size_t>(i)]);
  items.erase(items.begin() + i);
  return ev.Charge(static_cast<uint64_t>(n - i));
}

bool SeqIndexOf(Evaluator& ev, const std::vector<Value>& items, const Value& x, size_t* at) {
  for (size_t i = 0; i < items.size(); ++i) {
    bool eq = false;
    if (!ev.Equal(items[i], x, &eq)) return false;
    if (eq) {
      *at = i;
      return true;
    }
  }
  *at = items.size();
  return ev.Charge(items.size());
}

bool ListRemove(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "remove", args, kwargs, 1, 1)) return false;
  auto& items = self.list()->items;
  size_t at = 0;
  if (!SeqIndexOf(ev, items, args[0], &at)) return false;
  if (at == items.size()) return ev.Fail(ErrorType::kValueError, "list.remove(x): x not in list");
  Value removed = std::move(items[at]);
  items.erase(items.begin() + static_cast<std::ptrdiff_t>(at));
  *out = Value();
  return true;
}

bool SeqIndex(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "index", args, kwargs, 1, 1)) return false;
  size_t at = 0;
  if (!SeqIndexOf(ev, self.items(), args[0], &at)) return false;
  if (at == self.items().size()) {
    return ev.Fail(ErrorType::kValueError,
                   self.is_list() ? "list.index(x): x not in list" : "tuple.index(x): x not in tuple");
  }
  *out = Value::Int(static_cast<int64_t>(at));
  return true;
}

bool SeqCount(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "count", args, kwargs, 1, 1)) return false;
  int64_t n = 0;
  for (const Value& v : self.items()) {
    bool eq = false;
    if (!ev.Equal(v, args[0], &eq)) return false;
    if (eq) ++n;
  }
  *out = Value::Int(n);
  return ev.Charge(self.items().size());
}

bool ListReverse(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "reverse", args, kwargs, 0, 0)) return false;
  std::reverse(self.list()->items.begin(), self.list()->items.end());
  *out = Value();
  return ev.Charge(self.list()->items.size());
}

bool ListSort(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!args.empty()) return ev.Fail(ErrorType::kTypeError, "sort() takes no positional arguments");
  Value key, reverse;
  for (auto& [name, v] : kwargs) {
    if (name == "key") {
      key = v;
    } else if (name == "reverse") {
      reverse = v;
    } else {
      return ev.Fail(ErrorType::kTypeError,
                     absl::StrCat("sort() got an unexpected keyword argument '", name, "'"));
    }
  }
  std::vector<Value> items = self.list()->items;
  if (!ev.Sort(&items, key, ev.Truthy(reverse))) return false;
  self.list()->items = std::move(items);
  *out = Value();
  return true;
}

bool ListCopy(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "copy", args, kwargs, 0, 0)) return false;
  *out = ev.NewList(self.list()->items);
  return ev.Charge(self.list()->items.size());
}

bool ListClear(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "clear", args, kwargs, 0, 0)) return false;
  std::vector<Value> old;
  old.swap(self.list()->items);
  Reaccount(self.list());
  *out = Value();
  return true;
}

// ---- dict ----

bool DictGet(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "get", args, kwargs, 1, 2)) return false;
  if (!ev.CheckHashable(args[0])) return false;
  Value* v = self.dict()->Find(args[0]);
  *out = v != nullptr ? *v : (args.size() == 2 ? args[1] : Value());
  return true;
}

bool DictKeys(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "keys", args, kwargs, 0, 0)) return false;
  std::vector<Value> keys;
  for (const auto& [k, v] : self.dict()->entries) keys.push_back(k);
  *out = ev.NewList(std::move(keys));
  return ev.Charge(self.dict()->size());
}

bool DictValues(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "values", args, kwargs, 0, 0)) return false;
  std::vector<Value> values;
  for (const auto& [k, v] : self.dict()->entries) values.push_back(v);
  *out = ev.NewList(std::move(values));
  return ev.Charge(self.dict()->size());
}

bool DictItems(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "items", args, kwargs, 0, 0)) return false;
  std::vector<Value> items;
  for (const auto& [k, v] : self.dict()->entries) items.push_back(ev.NewTuple({k, v}));
  *out = ev.NewList(std::move(items));
  return ev.Charge(self.dict()->size());
}

bool DictPop(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "pop", args, kwargs, 1, 2)) return false;
  if (!ev.CheckHashable(args[0])) return false;
  Value* v = self.dict()->Find(args[0]);
  if (v == nullptr) {
    if (args.size() == 2) {
      *out = args[1];
      return true;
    }
    return ev.FailKeyError(args[0]);
  }
  *out = *v;
  self.dict()->Erase(args[0]);
  return true;
}

bool DictSetDefault(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "setdefault", args, kwargs, 1, 2)) return false;
  if (!ev.CheckHashable(args[0])) return false;
  Value* v = self.dict()->Find(args[0]);
  if (v != nullptr) {
    *out = *v;
    return true;
  }
  Value def = args.size() == 2 ? args[1] : Value();
  self.dict()->Set(args[0], def);
  *out = def;
  return ev.CheckContainerSize(self.dict()->size(), "dict");
}

bool DictUpdate(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (args.size() > 1) return ev.Fail(ErrorType::kTypeError, "update expected at most 1 argument");
  if (!args.empty()) {
    if (args[0].is_dict()) {
      std::vector<std::pair<Value, Value>> entries = args[0].dict()->entries;
      for (auto& [k, v] : entries) self.dict()->Set(k, std::move(v));
    } else {
      std::vector<Value> pairs;
      if (!ev.Collect(args[0], &pairs)) return false;
      for (const Value& p : pairs) {
        if ((!p.is_list() && !p.is_tuple()) || p.items().size() != 2) {
          return ev.Fail(ErrorType::kValueError, "dictionary update sequence element has wrong length; 2 is required");
        }
        if (!ev.CheckHashable(p.items()[0])) return false;
        self.dict()->Set(p.items()[0], p.items()[1]);
      }
    }
  }
  for (auto& [k, v] : kwargs) self.dict()->Set(Value::Str(k), v);
  *out = Value();
  return ev.CheckContainerSize(self.dict()->size(), "dict");
}

bool DictCopy(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "copy", args, kwargs, 0, 0)) return false;
  Value d = Value::FromObject(new DictObj());
  for (const auto& [k, v] : self.dict()->entries) d.dict()->Set(k, v);
  *out = std::move(d);
  return ev.Charge(self.dict()->size());
}

bool DictClear(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "clear", args, kwargs, 0, 0)) return false;
  self.dict()->Clear();
  *out = Value();
  return true;
}

// ---- str ----

bool StrArg(Evaluator& ev, const Value& v, const char* method, std::string* out) {
  if (!v.is_str()) {
    return ev.Fail(ErrorType::kTypeError,
                   absl::StrCat(method, "() argument must be str, not ", v.TypeName()));
  }
  *out = v.str();
  return true;
}

bool StrCase(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out, int mode) {
  static const char* kNames[] = {"upper", "lower", "title", "capitalize", "swapcase"};
  if (!Arity(ev, kNames[mode], args, kwargs, 0, 0)) return false;
  std::string s = self.str();
  switch (mode) {
    case 0: absl::AsciiStrToUpper(&s); break;
    case 1: absl::AsciiStrToLower(&s); break;
    case 2: {
      bool prev_letter = false;
      for (char& c : s) {
        bool letter = absl::ascii_isalpha(static_cast<unsigned char>(c));
        if (letter) {
          c = prev_letter ? absl::ascii_tolower(static_cast<unsigned char>(c))
                          : absl::ascii_toupper(static_cast<unsigned char>(c));
        }
        prev_letter = letter;
      }
      break;
    }
    case 3:
      absl::AsciiStrToLower(&s);
      if (!s.empty()) s[0] = absl::ascii_toupper(static_cast<unsigned char>(s[0]));
      break;
    default:
      for (char& c : s) {
        unsigned char u = static_cast<unsigned char>(c);
        c = absl::ascii_isupper(u) ? absl::ascii_tolower(u) : absl::ascii_toupper(u);
      }
  }
  *out = Value::Str(std::move(s));
  return ev.Charge(self.str().size() / 64);
}
bool StrUpper(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrCase(ev, s, a, k, o, 0); }
bool StrLower(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrCase(ev, s, a, k, o, 1); }
bool StrTitle(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrCase(ev, s, a, k, o, 2); }
bool StrCapitalize(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrCase(ev, s, a, k, o, 3); }
bool StrSwapCase(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrCase(ev, s, a, k, o, 4); }

bool StrStrip(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out, int side) {
  static const char* kNames[] = {"strip", "lstrip", "rstrip"};
  if (!Arity(ev, kNames[side], args, kwargs, 0, 1)) return false;
  std::string chars = " \t\n\r\f\v";
  if (!args.empty() && !args[0].is_none() && !StrArg(ev, args[0], kNames[side], &chars)) return false;
  const std::string& s = self.str();
  size_t b = 0, e = s.size();
  if (side != 2) {
    while (b < e && chars.find(s[b]) != std::string::npos) ++b;
  }
  if (side != 1) {
    while (e > b && chars.find(s[e - 1]) != std::string::npos) --e;
  }
  *out = Value::Str(s.substr(b, e - b));
  return true;
}
bool StrStripBoth(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrStrip(ev, s, a, k, o, 0); }
bool StrLStrip(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrStrip(ev, s, a, k, o, 1); }
bool StrRStrip(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrStrip(ev, s, a, k, o, 2); }

bool StrSplit(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  Value sep_v, max_v = Value::Int(-1);
  if (!args.empty()) sep_v = args[0];
  if (args.size() > 1) max_v = args[1];
  for (auto& [name, v] : kwargs) {
    if (name == "sep") {
      sep_v = v;
    } else if (name == "maxsplit") {
      max_v = v;
    } else {
      return ev.Fail(ErrorType::kTypeError,
                     absl::StrCat("split() got an unexpected keyword argument '", name, "'"));
    }
  }
  if (args.size() > 2) return ev.Fail(ErrorType::kTypeError, "split() takes at most 2 arguments");
  int64_t maxsplit = 0;
  if (!Index(ev, max_v, &maxsplit)) return false;
  const std::string& s = self.str();
  std::vector<Value> parts;
  if (sep_v.is_none()) {
    size_t i = 0;
    while (i < s.size()) {
      while (i < s.size() && absl::ascii_isspace(static_cast<unsigned char>(s[i]))) ++i;
      if (i >= s.size()) break;
      if (maxsplit >= 0 && static_cast<int64_t>(parts.size()) == maxsplit) {
        size_t e = s.size();
        while (e > i && absl::ascii_isspace(static_cast<unsigned char>(s[e - 1]))) --e;
        parts.push_back(Value::Str(s.substr(i, e - i)));
        break;
      }
      size_t j = i;
      while (j < s.size() && !absl::ascii_isspace(static_cast<unsigned char>(s[j]))) ++j;
      parts.push_back(Value::Str(s.substr(i, j - i)));
      i = j;
      if (!ev.CheckContainerSize(parts.size(), "list")) return false;
    }
  } else {
    std::string sep;
    if (!StrArg(ev, sep_v, "split", &sep)) return false;
    if (sep.empty()) return ev.Fail(ErrorType::kValueError, "empty separator");
    size_t start = 0;
    while (true) {
      size_t pos = s.find(sep, start);
      if (pos == std::string::npos ||
          (maxsplit >= 0 && static_cast<int64_t>(parts.size()) == maxsplit)) {
        parts.push_back(Value::Str(s.substr(start)));
        break;
      }
      parts.push_back(Value::Str(s.substr(start, pos - start)));
      start = pos + sep.size();
      if (!ev.CheckContainerSize(parts.size(), "list")) return false;
    }
  }
  if (!ev.Charge(parts.size())) return false;
  *out = ev.NewList(std::move(parts));
  return true;
}

bool StrJoin(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "join", args, kwargs, 1, 1)) return false;
  std::vector<Value> items;
  if (!ev.Collect(args[0], &items)) return false;
  std::string result;
  for (size_t i = 0; i < items.size(); ++i) {
    if (!items[i].is_str()) {
      return ev.Fail(ErrorType::kTypeError,
                     absl::StrCat("sequence item ", i, ": expected str instance, ",
                                  items[i].TypeName(), " found"));
    }
    if (i > 0) result += self.str();
    result += items[i].str();
    if (!ev.CheckStringSize(result.size())) return false;
  }
  *out = Value::Str(std::move(result));
  return true;
}

bool StrReplace(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "replace", args, kwargs, 2, 3)) return false;
  std::string from, to;
  if (!StrArg(ev, args[0], "replace", &from) || !StrArg(ev, args[1], "replace", &to)) return false;
  int64_t count = -1;
  if (args.size() == 3 && !Index(ev, args[2], &count)) return false;
  const std::string& s = self.str();
  std::string result;
  size_t start = 0;
  int64_t done = 0;
  if (from.empty()) {
    // Python inserts `to` between every character (and at both ends).
    for (size_t i = 0; i <= s.size(); ++i) {
      if (count < 0 || done < count) {
        result += to;
        ++done;
      }
      if (i < s.size()) result.push_back(s[i]);
      if (!ev.CheckStringSize(result.size())) return false;
    }
    *out = Value::Str(std::move(result));
    return true;
  }
  while (count < 0 || done < count) {
    size_t pos = s.find(from, start);
    if (pos == std::string::npos) break;
    result.append(s, start, pos - start);
    result += to;
    start = pos + from.size();
    ++done;
    if (!ev.CheckStringSize(result.size())) return false;
  }
  result.append(s, start, std::string::npos);
  if (!ev.CheckStringSize(result.size())) return false;
  *out = Value::Str(std::move(result));
  return true;
}

bool StrStartsEnds(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out,
                   bool starts) {
  const char* name = starts ? "startswith" : "endswith";
  if (!Arity(ev, name, args, kwargs, 1, 1)) return false;
  std::vector<Value> options;
  if (args[0].is_tuple()) {
    options = args[0].items();
  } else {
    options.push_back(args[0]);
  }
  const std::string& s = self.str();
  bool result = false;
  for (const Value& o : options) {
    std::string p;
    if (!StrArg(ev, o, name, &p)) return false;
    if (p.size() <= s.size() &&
        (starts ? s.compare(0, p.size(), p) == 0 : s.compare(s.size() - p.size(), p.size(), p) == 0)) {
      result = true;
    }
  }
  *out = Value::Bool(result);
  return true;
}
bool StrStartsWith(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrStartsEnds(ev, s, a, k, o, true); }
bool StrEndsWith(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrStartsEnds(ev, s, a, k, o, false); }

// Byte offset → code point index.
int64_t CodePointIndex(const std::string& s, size_t byte) {
  int64_t n = 0;
  for (size_t i = 0; i < byte && i < s.size(); ++i) {
    if ((static_cast<unsigned char>(s[i]) & 0xC0) != 0x80) ++n;
  }
  return n;
}

bool StrFind(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out, int mode) {
  static const char* kNames[] = {"find", "rfind", "index", "count"};
  if (!Arity(ev, kNames[mode], args, kwargs, 1, 1)) return false;
  std::string sub;
  if (!StrArg(ev, args[0], kNames[mode], &sub)) return false;
  const std::string& s = self.str();
  if (mode == 3) {
    int64_t n = 0;
    if (sub.empty()) {
      n = StrLength(s) + 1;
    } else {
      for (size_t pos = s.find(sub); pos != std::string::npos; pos = s.find(sub, pos + sub.size())) ++n;
    }
    *out = Value::Int(n);
    return true;
  }
  size_t pos = mode == 1 ? s.rfind(sub) : s.find(sub);
  if (pos == std::string::npos) {
    if (mode == 2) return ev.Fail(ErrorType::kValueError, "substring not found");
    *out = Value::Int(-1);
    return true;
  }
  *out = Value::Int(CodePointIndex(s, pos));
  return true;
}
bool StrFindFwd(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrFind(ev, s, a, k, o, 0); }
bool StrRFind(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrFind(ev, s, a, k, o, 1); }
bool StrIndex(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrFind(ev, s, a, k, o, 2); }
bool StrCount(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrFind(ev, s, a, k, o, 3); }

bool StrPad(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out, int mode) {
  static const char* kNames[] = {"center", "ljust", "rjust", "zfill"};
  if (!Arity(ev, kNames[mode], args, kwargs, 1, mode == 3 ? 1 : 2)) return false;
  int64_t width = 0;
  if (!Index(ev, args[0], &width)) return false;
  std::string fill = " ";
  if (args.size() == 2) {
    if (!StrArg(ev, args[1], kNames[mode], &fill)) return false;
    if (StrLength(fill) != 1) {
      return ev.Fail(ErrorType::kTypeError, "The fill character must be exactly one character long");
    }
  }
  const std::string& s = self.str();
  int64_t len = StrLength(s);
  if (width <= len) {
    *out = self;
    return true;
  }
  if (!ev.CheckStringSize(static_cast<uint64_t>(width) * fill.size())) return false;
  size_t pad = static_cast<size_t>(width - len);
  auto repeat = [&](size_t n) {
    std::string r;
    for (size_t i = 0; i < n; ++i) r += fill;
    return r;
  };
  std::string result;
  switch (mode) {
    case 0: {
      size_t left = pad / 2 + (pad & static_cast<size_t>(width) & 1);
      result = repeat(left) + s + repeat(pad - left);
      break;
    }
    case 1: result = s + repeat(pad); break;
    case 2: result = repeat(pad) + s; break;
    default: {
      size_t sign = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
      result = s.substr(0, sign) + std::string(pad, '0') + s.substr(sign);
    }
  }
  *out = Value::Str(std::move(result));
  return true;
}
bool StrCenter(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrPad(ev, s, a, k, o, 0); }
bool StrLJust(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrPad(ev, s, a, k, o, 1); }
bool StrRJust(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrPad(ev, s, a, k, o, 2); }
bool StrZFill(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrPad(ev, s, a, k, o, 3); }

bool StrPredicate(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out, int mode) {
  if (!Arity(ev, "is*", args, kwargs, 0, 0)) return false;
  const std::string& s = self.str();
  bool result = !s.empty();
  bool any_cased = false;
  for (unsigned char c : s) {
    switch (mode) {
      case 0: result = result && absl::ascii_isdigit(c); break;
      case 1: result = result && absl::ascii_isalpha(c); break;
      case 2: result = result && absl::ascii_isalnum(c); break;
      case 3: result = result && absl::ascii_isspace(c); break;
      case 4:
        if (absl::ascii_islower(c)) result = false;
        if (absl::ascii_isupper(c)) any_cased = true;
        break;
      default:
        if (absl::ascii_isupper(c)) result = false;
        if (absl::ascii_islower(c)) any_cased = true;
        break;
    }
  }
  if (mode >= 4) result = result && any_cased;
  *out = Value::Bool(result);
  return true;
}
bool StrIsDigit(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrPredicate(ev, s, a, k, o, 0); }
bool StrIsAlpha(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrPredicate(ev, s, a, k, o, 1); }
bool StrIsAlnum(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrPredicate(ev, s, a, k, o, 2); }
bool StrIsSpace(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrPredicate(ev, s, a, k, o, 3); }
bool StrIsUpper(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrPredicate(ev, s, a, k, o, 4); }
bool StrIsLower(Evaluator& ev, const Value& s, Args& a, Kwargs& k, Value* o) { return StrPredicate(ev, s, a, k, o, 5); }

bool StrSplitLines(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "splitlines", args, kwargs, 0, 0)) return false;
  const std::string& s = self.str();
  std::vector<Value> lines;
  size_t start = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\n' || s[i] == '\r') {
      lines.push_back(Value::Str(s.substr(start, i - start)));
      if (s[i] == '\r' && i + 1 < s.size() && s[i + 1] == '\n') ++i;
      start = i + 1;
    }
  }
  if (start < s.size()) lines.push_back(Value::Str(s.substr(start)));
  if (!ev.CheckContainerSize(lines.size(), "list")) return false;
  *out = ev.NewList(std::move(lines));
  return true;
}

// str.format: {} {0} {name} with optional !conversion and :spec.
bool StrFormat(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  const std::string& f = self.str();
  std::string result;
  size_t auto_index = 0;
  for (size_t i = 0; i < f.size(); ++i) {
    char c = f[i];
    if (c == '}') {
      if (i + 1 < f.size() && f[i + 1] == '}') {
        result.push_back('}');
        ++i;
        continue;
      }
      return ev.Fail(ErrorType::kValueError, "Single '}' encountered in format string");
    }
    if (c != '{') {
      result.push_back(c);
      continue;
    }
    if (i + 1 < f.size() && f[i + 1] == '{') {
      result.push_back('{');
      ++i;
      continue;
    }
    size_t close = f.find('}', i);
    if (close == std::string::npos) {
      return ev.Fail(ErrorType::kValueError, "Single '{' encountered in format string");
    }
    std::string field = f.substr(i + 1, close - i - 1);
    i = close;
    std::string spec;
    char conversion = 0;
    size_t colon = field.find(':');
    if (colon != std::string::npos) {
      spec = field.substr(colon + 1);
      field = field.substr(0, colon);
    }
    size_t bang = field.find('!');
    if (bang != std::string::npos) {
      if (bang + 2 != field.size()) {
        return ev.Fail(ErrorType::kValueError, "expected ':' after conversion specifier");
      }
      conversion = field[bang + 1];
      field = field.substr(0, bang);
    }
    Value arg;
    if (field.empty()) {
      if (auto_index >= args.size()) {
        return ev.Fail(ErrorType::kIndexError,
                       absl::StrCat("Replacement index ", auto_index, " out of range for positional "
                                    "args tuple"));
      }
      arg = args[auto_index++];
    } else if (absl::ascii_isdigit(static_cast<unsigned char>(field[0]))) {
      size_t k = 0;
      for (char d : field) {
        if (!absl::ascii_isdigit(static_cast<unsigned char>(d)) || k > 100000) {
          return ev.Fail(ErrorType::kValueError, "invalid field name in format string");
        }
        k = k * 10 + static_cast<size_t>(d - '0');
      }
      if (k >= args.size()) {
        return ev.Fail(ErrorType::kIndexError,
                       absl::StrCat("Replacement index ", k, " out of range for positional args tuple"));
      }
      arg = args[k];
    } else {
      bool found = false;
      for (const auto& [name, v] : kwargs) {
        if (name == field) {
          arg = v;
          found = true;
        }
      }
      if (!found) return ev.Fail(ErrorType::kKeyError, absl::StrCat("'", field, "'"));
    }
    std::string text;
    if (conversion == 'r' || conversion == 's' || conversion == 'a') {
      std::string s;
      if (!(conversion == 's' ? ev.Str(arg, &s) : ev.Repr(arg, &s))) return false;
      arg = Value::Str(std::move(s));
    } else if (conversion != 0) {
      return ev.Fail(ErrorType::kValueError,
                     absl::StrCat("Unknown conversion specifier ", std::string(1, conversion)));
    }
    if (!ev.Format(arg, spec, &text)) return false;
    result += text;
    if (!ev.CheckStringSize(result.size())) return false;
  }
  *out = Value::Str(std::move(result));
  return true;
}

// ---- float ----

bool FloatIsInteger(Evaluator& ev, const Value& self, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "is_integer", args, kwargs, 0, 0)) return false;
  double d = self.float_value();
  *out = Value::Bool(std::isfinite(d) && d == std::floor(d));
  return true;
}

struct MethodEntry {
  Kind kind;
  const char* name;
  MethodFn fn;
};

const MethodEntry kMethods[] = {
    {Kind::kList, "append", ListAppend},     {Kind::kList, "extend", ListExtend},
    {Kind::kList, "insert", ListInsert},     {Kind::kList, "pop", ListPop},
    {Kind::kList, "remove", ListRemove},     {Kind::kList, "index", SeqIndex},
    {Kind::kList, "count", SeqCount},        {Kind::kList, "reverse", ListReverse},
    {Kind::kList, "sort", ListSort},         {Kind::kList, "copy", ListCopy},
    {Kind::kList, "clear", ListClear},       {Kind::kTuple, "index", SeqIndex},
    {Kind::kTuple, "count", SeqCount},       {Kind::kDict, "get", DictGet},
    {Kind::kDict, "keys", DictKeys},         {Kind::kDict, "values", DictValues},
    {Kind::kDict, "items", DictItems},       {Kind::kDict, "pop", DictPop},
    {Kind::kDict, "setdefault", DictSetDefault}, {Kind::kDict, "update", DictUpdate},
    {Kind::kDict, "copy", DictCopy},         {Kind::kDict, "clear", DictClear},
    {Kind::kStr, "upper", StrUpper},         {Kind::kStr, "lower", StrLower},
    {Kind::kStr, "title", StrTitle},         {Kind::kStr, "capitalize", StrCapitalize},
    {Kind::kStr, "swapcase", StrSwapCase},   {Kind::kStr, "strip", StrStripBoth},
    {Kind::kStr, "lstrip", StrLStrip},       {Kind::kStr, "rstrip", StrRStrip},
    {Kind::kStr, "split", StrSplit},         {Kind::kStr, "join", StrJoin},
    {Kind::kStr, "replace", StrReplace},     {Kind::kStr, "startswith", StrStartsWith},
    {Kind::kStr, "endswith", StrEndsWith},   {Kind::kStr, "find", StrFindFwd},
    {Kind::kStr, "rfind", StrRFind},         {Kind::kStr, "index", StrIndex},
    {Kind::kStr, "count", StrCount},         {Kind::kStr, "center", StrCenter},
    {Kind::kStr, "ljust", StrLJust},         {Kind::kStr, "rjust", StrRJust},
    {Kind::kStr, "zfill", StrZFill},         {Kind::kStr, "isdigit", StrIsDigit},
    {Kind::kStr, "isnumeric", StrIsDigit},   {Kind::kStr, "isalpha", StrIsAlpha},
    {Kind::kStr, "isalnum", StrIsAlnum},     {Kind::kStr, "isspace", StrIsSpace},
    {Kind::kStr, "isupper", StrIsUpper},     {Kind::kStr, "islower", StrIsLower},
    {Kind::kStr, "splitlines", StrSplitLines}, {Kind::kStr, "format", StrFormat},
    {Kind::kFloat, "is_integer", FloatIsInteger},
};

}  // namespace

MethodFn FindMethod(Kind kind, absl::string_view name) {
  if (kind == Kind::kSet) return FindSetMethod(name);
  for (const MethodEntry& m : kMethods) {
    if (m.kind == kind && name == m.name) return m.fn;
  }
  return nullptr;
}

}  // namespace uavfarm::script::internal
