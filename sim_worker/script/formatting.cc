// The Evaluator's conversions to text: str(), repr(), f-strings, format() and %-formatting.
// The number and format-spec rules themselves are in format.cc.
#include <cmath>
#include <cstring>
#include <utility>

#include "absl/strings/str_cat.h"
#include "sim_worker/script/format.h"
#include "sim_worker/script/interpreter_internal.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {

bool Evaluator::EvalFString(const FStringExpr& e, std::string* out) {
  for (const auto& part : e.parts) {
    if (!part.expr) {
      out->append(part.literal);
    } else {
      Value v;
      if (!Eval(*part.expr, &v)) return false;
      line_ = e.line;
      std::string text;
      std::string spec;
      if (part.spec && !EvalFString(*part.spec, &spec)) return false;
      out->append(part.debug_text);
      if (part.conversion == 'r' || part.conversion == 'a') {
        std::string r;
        if (!Repr(v, &r)) return false;
        if (!Format(Value::Str(r), spec, &text)) return false;
      } else if (part.conversion == 's') {
        std::string s;
        if (!Str(v, &s)) return false;
        if (!Format(Value::Str(s), spec, &text)) return false;
      } else if (!Format(v, spec, &text)) {
        return false;
      }
      out->append(text);
    }
    if (!CheckStringSize(out->size())) return false;
  }
  return true;
}

bool Evaluator::Format(const Value& v, absl::string_view spec, std::string* out) {
  std::string str_form;
  if (!Str(v, &str_form)) return false;
  std::string error;
  bool type_error = false;
  if (!ApplyFormatSpec(v, spec, str_form, out, &error, &type_error)) {
    return Fail(type_error ? ErrorType::kTypeError : ErrorType::kValueError, std::move(error));
  }
  return CheckStringSize(out->size());
}

// Long (~135 lines) on purpose: one scan of the format that parses each conversion (mapping key,
// flags, width, precision, type) and consumes its argument; the steps share the scan position
// and the argument cursor.
bool Evaluator::PercentFormat(const std::string& fmt, const Value& args, Value* out) {
  std::vector<Value> values;
  const DictObj* mapping = nullptr;
  if (args.is_tuple()) {
    values = args.items();
  } else if (args.is_dict()) {
    mapping = args.dict();
  } else {
    values.push_back(args);
  }
  size_t next = 0;
  std::string result;
  for (size_t i = 0; i < fmt.size(); ++i) {
    char c = fmt[i];
    if (c != '%') {
      result.push_back(c);
      continue;
    }
    if (++i >= fmt.size()) return Fail(ErrorType::kValueError, "incomplete format");
    if (fmt[i] == '%') {
      result.push_back('%');
      continue;
    }
    Value arg;
    bool have_arg = false;
    if (fmt[i] == '(') {
      size_t close = fmt.find(')', i);
      if (close == std::string::npos || mapping == nullptr) {
        return Fail(ErrorType::kTypeError, "format requires a mapping");
      }
      Value key = Value::Str(fmt.substr(i + 1, close - i - 1));
      const Value* v = const_cast<DictObj*>(mapping)->Find(key);
      if (v == nullptr) return Fail(ErrorType::kKeyError, StrRepr(key.str()));
      arg = *v;
      have_arg = true;
      i = close + 1;
    }
    // Flags, width, precision → a format spec.
    std::string flags;
    while (i < fmt.size() && std::strchr("-+ #0", fmt[i]) != nullptr) flags.push_back(fmt[i++]);
    std::string width, precision;
    while (i < fmt.size() && fmt[i] >= '0' && fmt[i] <= '9') width.push_back(fmt[i++]);
    if (i < fmt.size() && fmt[i] == '.') {
      ++i;
      precision = "";
      while (i < fmt.size() && fmt[i] >= '0' && fmt[i] <= '9') precision.push_back(fmt[i++]);
      if (precision.empty()) precision = "0";
    }
    if (width.size() > 5 || precision.size() > 5) {
      return Fail(ErrorType::kValueError, "width or precision too big");
    }
    if (i >= fmt.size()) return Fail(ErrorType::kValueError, "incomplete format");
    char conv = fmt[i];
    if (!have_arg) {
      if (mapping != nullptr) {
        return Fail(ErrorType::kTypeError, "format requires a mapping");
      }
      if (next >= values.size()) {
        return Fail(ErrorType::kTypeError, "not enough arguments for format string");
      }
      arg = values[next++];
    }
    std::string spec;
    if (flags.find('-') != std::string::npos) spec += "<";
    if (flags.find('+') != std::string::npos) {
      spec += "+";
    } else if (flags.find(' ') != std::string::npos) {
      spec += " ";
    }
    if (flags.find('#') != std::string::npos) spec += "#";
    if (flags.find('0') != std::string::npos && flags.find('-') == std::string::npos) spec += "0";
    spec += width;
    std::string text;
    switch (conv) {
      case 's':
      case 'r':
      case 'a': {
        std::string s;
        if (!(conv == 's' ? Str(arg, &s) : Repr(arg, &s))) return false;
        if (!precision.empty()) spec += "." + precision;
        if (!Format(Value::Str(s), spec, &text)) return false;
        break;
      }
      case 'd':
      case 'i':
      case 'u':
      case 'x':
      case 'X':
      case 'o': {
        if (!arg.is_number()) {
          return Fail(ErrorType::kTypeError, absl::StrCat("%", std::string(1, conv),
                                                          " format: a real number is required, not ",
                                                          arg.TypeName()));
        }
        Value iv = arg;
        if (arg.is_float()) {
          double d = arg.float_value();
          if (!std::isfinite(d) || std::fabs(d) >= 9.2e18) {
            return Fail(ErrorType::kOverflowError, "cannot convert float to integer");
          }
          iv = Value::Int(static_cast<int64_t>(d));
        }
        spec += (conv == 'x' || conv == 'X' || conv == 'o') ? std::string(1, conv) : "d";
        if (!Format(Value::Int(iv.int_value()), spec, &text)) return false;
        break;
      }
      case 'f':
      case 'F':
      case 'e':
      case 'E':
      case 'g':
      case 'G': {
        if (!arg.is_number()) {
          return Fail(ErrorType::kTypeError, absl::StrCat("must be real number, not ", arg.TypeName()));
        }
        if (!precision.empty()) spec += "." + precision;
        spec.push_back(conv);
        if (!Format(Value::Float(arg.ToDouble()), spec, &text)) return false;
        break;
      }
      default:
        return Fail(ErrorType::kValueError,
                    absl::StrCat("unsupported format character '", std::string(1, conv), "'"));
    }
    result += text;
    if (!CheckStringSize(result.size())) return false;
  }
  if (mapping == nullptr && next < values.size()) {
    return Fail(ErrorType::kTypeError, "not all arguments converted during string formatting");
  }
  *out = Value::Str(std::move(result));
  return true;
}

bool Evaluator::Str(const Value& v, std::string* out) {
  if (v.is_str()) {
    *out = v.str();
    return true;
  }
  out->clear();
  if (v.kind() == Kind::kInstance) return InstanceText(v, "__str__", out);
  return ReprDepth(v, out, 0);
}

bool Evaluator::Repr(const Value& v, std::string* out) {
  out->clear();
  return ReprDepth(v, out, 0);
}

// Long (~120 lines) on purpose: one case per value kind, each a few lines, that share the depth
// bound, the cycle stack (repr_stack_) and the string limit.
bool Evaluator::ReprDepth(const Value& v, std::string* out, int depth) {
  if (out->size() > limits_.max_string_size) return CheckStringSize(out->size());
  switch (v.kind()) {
    case Kind::kNone: out->append("None"); return true;
    case Kind::kBool: out->append(v.bool_value() ? "True" : "False"); return true;
    case Kind::kInt: absl::StrAppend(out, v.int_value()); return true;
    case Kind::kFloat: out->append(FloatRepr(v.float_value())); return true;
    case Kind::kStr: out->append(StrRepr(v.str())); return CheckStringSize(out->size());
    case Kind::kList:
    case Kind::kTuple:
    case Kind::kDict: {
      if (depth > kMaxValueDepth) {
        return Fail(ErrorType::kRecursionError,
                    "maximum recursion depth exceeded while getting the repr of an object");
      }
      const Object* self = v.object();
      bool is_list = v.is_list(), is_dict = v.is_dict();
      for (const Object* o : repr_stack_) {
        if (o == self) {
          out->append(is_list ? "[...]" : is_dict ? "{...}" : "(...)");
          return true;
        }
      }
      repr_stack_.push_back(self);
      bool ok = true;
      if (is_dict) {
        out->push_back('{');
        std::vector<std::pair<Value, Value>> entries = v.dict()->entries;
        for (size_t i = 0; i < entries.size() && ok; ++i) {
          if (i > 0) out->append(", ");
          ok = Charge(1) && ReprDepth(entries[i].first, out, depth + 1);
          if (ok) out->append(": ");
          ok = ok && ReprDepth(entries[i].second, out, depth + 1);
        }
        out->push_back('}');
      } else {
        out->push_back(is_list ? '[' : '(');
        std::vector<Value> items = v.items();
        for (size_t i = 0; i < items.size() && ok; ++i) {
          if (i > 0) out->append(", ");
          ok = Charge(1) && ReprDepth(items[i], out, depth + 1);
        }
        if (!is_list && items.size() == 1) out->push_back(',');
        out->push_back(is_list ? ']' : ')');
      }
      repr_stack_.pop_back();
      return ok && CheckStringSize(out->size());
    }
    case Kind::kRange: {
      RangeObj* r = v.range();
      if (r->step == 1) {
        absl::StrAppend(out, "range(", r->start, ", ", r->stop, ")");
      } else {
        absl::StrAppend(out, "range(", r->start, ", ", r->stop, ", ", r->step, ")");
      }
      return true;
    }
    case Kind::kFunction:
      absl::StrAppend(out, "<function ", static_cast<FunctionObj*>(v.object())->def->name, ">");
      return true;
    case Kind::kBuiltin: {
      auto* b = static_cast<BuiltinObj*>(v.object());
      absl::StrAppend(out, b->is_type ? "<class '" : "<built-in function ", b->name,
                      b->is_type ? "'>" : ">");
      return true;
    }
    case Kind::kBoundMethod: {
      auto* m = static_cast<BoundMethodObj*>(v.object());
      if (m->fn == nullptr) {
        absl::StrAppend(out, "<bound method ", m->self.TypeName(), ".", m->name, ">");
      } else {
        absl::StrAppend(out, "<built-in method ", m->name, " of ", m->self.TypeName(), " object>");
      }
      return true;
    }
    case Kind::kModule:
      absl::StrAppend(out, "<module '", static_cast<ModuleObj*>(v.object())->name, "' (built-in)>");
      return true;
    case Kind::kSkillHost:
      absl::StrAppend(out, "<", static_cast<SkillHostObj*>(v.object())->host->TypeName(), " object>");
      return true;
    case Kind::kSet: {
      const std::vector<Value> keys = v.set()->Keys();
      if (keys.empty()) {
        out->append("set()");
        return true;
      }
      out->push_back('{');
      for (size_t i = 0; i < keys.size(); ++i) {
        if (i > 0) out->append(", ");
        if (!Charge(1) || !ReprDepth(keys[i], out, depth + 1)) return false;
      }
      out->push_back('}');
      return CheckStringSize(out->size());
    }
    case Kind::kClass: {
      const ClassObj* c = v.cls();
      absl::StrAppend(out, "<class '", c->builtin ? "" : "__main__.", c->name, "'>");
      return true;
    }
    case Kind::kInstance: {
      std::string text;
      if (depth > kMaxValueDepth) {
        return Fail(ErrorType::kRecursionError,
                    "maximum recursion depth exceeded while getting the repr of an object");
      }
      if (!InstanceText(v, "__repr__", &text)) return false;
      out->append(text);
      return CheckStringSize(out->size());
    }
    case Kind::kSuper:
      absl::StrAppend(out, "<super: <class '",
                      static_cast<SuperObj*>(v.object())->start.cls()->name, "'>, <",
                      static_cast<SuperObj*>(v.object())->self.TypeName(), " object>>");
      return true;
    case Kind::kScope:
      out->append("<scope>");
      return true;
  }
  return true;
}

}  // namespace uavfarm::script::internal
