// Builtin types and conversions: int, float, str, repr, format, bool, list, tuple, set, dict,
// super, isinstance, issubclass, chr, ord.
#include <charconv>
#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "base/utf8.h"
#include "sim_worker/script/builtins_internal.h"
#include "sim_worker/script/format.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {

namespace {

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
    int d = 0;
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

}  // namespace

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
    int64_t base = 0;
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

namespace {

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

}  // namespace

bool Dict(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!Arity(ev, "dict", args, 0, 1)) return false;
  Value d = Value::FromObject(new DictObj());
  if (!args.empty() && !DictUpdateFrom(ev, d.dict(), args[0])) return false;
  for (auto& [k, v] : kwargs) d.dict()->Set(Value::Str(k), std::move(v));
  *out = std::move(d);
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

bool Chr(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "chr", kwargs) || !Arity(ev, "chr", args, 1, 1)) return false;
  int64_t cp = 0;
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

}  // namespace uavfarm::script::internal
