// The Evaluator's calls: argument evaluation, dispatch by callee kind, skill calls on the host,
// parameter binding and script function frames.
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {

bool Evaluator::MakeFunction(const FunctionDef& def, Value* out) {
  // A function defined in a class body does not see the class's names (Python's scoping).
  ScopeObj* closure = current_;
  while (closure->type == ScopeObj::Type::kClass) closure = closure->parent;
  auto* f = new FunctionObj(&def, closure);
  Value fv = Value::FromObject(f);
  f->defaults.resize(def.params.size());
  f->has_default.assign(def.params.size(), false);
  for (size_t i = 0; i < def.params.size(); ++i) {
    if (def.params[i].default_value) {
      if (!Eval(*def.params[i].default_value, &f->defaults[i])) return false;
      f->has_default[i] = true;
    }
  }
  *out = std::move(fv);
  return true;
}

bool Evaluator::EvalArgs(const CallExpr& e, Args* args, Kwargs* kwargs) {
  args->reserve(e.args.size());
  for (const auto& a : e.args) {
    if (a->kind == ExprKind::kStarred) {
      Value v;
      std::vector<Value> spread;
      if (!Eval(*static_cast<const StarredExpr&>(*a).value, &v)) return false;
      if (v.kind() != Kind::kList && v.kind() != Kind::kTuple && v.kind() != Kind::kStr &&
          v.kind() != Kind::kRange && v.kind() != Kind::kDict) {
        return Fail(ErrorType::kTypeError,
                    absl::StrCat("argument after * must be an iterable, not ", v.TypeName()));
      }
      if (!Collect(v, &spread)) return false;
      for (Value& s : spread) args->push_back(std::move(s));
      continue;
    }
    Value v;
    if (!Eval(*a, &v)) return false;
    args->push_back(std::move(v));
  }
  for (const auto& k : e.keywords) {
    Value v;
    if (!Eval(*k.value, &v)) return false;
    if (k.name.empty()) {
      if (!v.is_dict()) {
        return Fail(ErrorType::kTypeError,
                    absl::StrCat("argument after ** must be a mapping, not ", v.TypeName()));
      }
      for (const auto& [key, val] : v.dict()->entries) {
        if (!key.is_str()) return Fail(ErrorType::kTypeError, "keywords must be strings");
        for (const auto& existing : *kwargs) {
          if (existing.first == key.str()) {
            return Fail(ErrorType::kTypeError,
                        absl::StrCat("got multiple values for keyword argument '", key.str(), "'"));
          }
        }
        kwargs->emplace_back(key.str(), val);
      }
    } else {
      kwargs->emplace_back(k.name, std::move(v));
    }
  }
  return true;
}

bool Evaluator::EvalCall(const CallExpr& e, Value* out) {
  // Method calls (`lst.append(x)`, `aw.fly_to(p)`) are dispatched without a bound-method object.
  if (e.func->kind == ExprKind::kAttribute) {
    const auto& a = static_cast<const AttributeExpr&>(*e.func);
    Value self;
    if (!Eval(*a.object, &self)) return false;
    line_ = e.line;
    if (self.kind() == Kind::kSkillHost) {
      SkillHost* host = static_cast<SkillHostObj*>(self.object())->host;
      if (!host->HasSkill(a.name)) {
        return Fail(ErrorType::kAttributeError, absl::StrCat("'", host->TypeName(),
                                                             "' object has no attribute '",
                                                             a.name, "'"));
      }
      Args args;
      Kwargs kwargs;
      if (!EvalArgs(e, &args, &kwargs)) return false;
      line_ = e.line;
      return CallSkill(host, a.name, args, kwargs, out);
    }
    if (self.kind() != Kind::kModule) {
      MethodFn fn = FindMethod(self.kind(), a.name);
      if (fn != nullptr) {
        Args args;
        Kwargs kwargs;
        if (!EvalArgs(e, &args, &kwargs)) return false;
        line_ = e.line;
        if (!Step()) return false;
        return fn(*this, self, args, kwargs, out);
      }
    }
    Value callee;
    if (!GetAttr(self, a.name, &callee)) return false;
    Args args;
    Kwargs kwargs;
    if (!EvalArgs(e, &args, &kwargs)) return false;
    line_ = e.line;
    return Call(callee, args, kwargs, out);
  }
  Value callee;
  if (!Eval(*e.func, &callee)) return false;
  Args args;
  Kwargs kwargs;
  if (!EvalArgs(e, &args, &kwargs)) return false;
  line_ = e.line;
  return Call(callee, args, kwargs, out);
}

bool Evaluator::Call(const Value& callee, Args& args, Kwargs& kwargs, Value* out) {
  switch (callee.kind()) {
    case Kind::kFunction:
      return CallFunction(static_cast<FunctionObj*>(callee.object()), args, kwargs, out);
    case Kind::kBuiltin: {
      if (!Step()) return false;
      auto* b = static_cast<BuiltinObj*>(callee.object());
      return b->fn(*this, args, kwargs, out);
    }
    case Kind::kClass:
      return Instantiate(callee, args, kwargs, out);
    case Kind::kBoundMethod: {
      auto* m = static_cast<BoundMethodObj*>(callee.object());
      if (m->func.kind() == Kind::kFunction) {
        Value function = m->func;
        args.insert(args.begin(), m->self);
        return CallFunction(static_cast<FunctionObj*>(function.object()), args, kwargs, out);
      }
      if (m->fn == nullptr) {
        return CallSkill(static_cast<SkillHostObj*>(m->self.object())->host, m->name, args,
                         kwargs, out);
      }
      if (!Step()) return false;
      Value self = m->self;
      return m->fn(*this, self, args, kwargs, out);
    }
    default:
      return Fail(ErrorType::kTypeError,
                  absl::StrCat("'", callee.TypeName(), "' object is not callable"));
  }
}

bool Evaluator::CallSkill(SkillHost* host, const std::string& method, Args& args,
                          Kwargs& kwargs, Value* out) {
  if (!Step()) return false;
  if (result_.skill_calls >= limits_.max_skill_calls) {
    return FailFatal(ErrorType::kRuntimeError,
                     absl::StrCat("script exceeded the limit of ", limits_.max_skill_calls,
                                  " calls to aw"));
  }
  ++result_.skill_calls;
  int line = line_;
  absl::StatusOr<Value> r = host->CallSkill(method, args, kwargs, line);
  if (!r.ok()) {
    if (!failed_) {
      ScriptError error = SkillErrorToScriptError(r.status(), line);
      Fail(error.type, std::move(error.message));
      result_.error.line = line;
      // Argument errors and refused skills are the script's to handle, as an exception from
      // AirSim would be; the flight-time budget, a cancelled run or a broken simulation are not.
      const absl::StatusCode code = r.status().code();
      error_fatal_ = !(code == absl::StatusCode::kInvalidArgument ||
                       code == absl::StatusCode::kNotFound ||
                       code == absl::StatusCode::kOutOfRange ||
                       code == absl::StatusCode::kFailedPrecondition);
    }
    return false;
  }
  *out = std::move(*r);
  return true;
}

bool Evaluator::BindArguments(FunctionObj* f, Args& args, Kwargs& kwargs, ScopeObj* scope) {
  const FunctionDef& def = *f->def;
  const auto& params = def.params;
  std::vector<bool> bound(params.size(), false);
  size_t next_positional = 0;
  int varargs = -1, varkw = -1;
  size_t positional_count = 0;
  for (size_t i = 0; i < params.size(); ++i) {
    if (params[i].type == Param::Type::kPositional) ++positional_count;
    if (params[i].type == Param::Type::kVarArgs) varargs = static_cast<int>(i);
    if (params[i].type == Param::Type::kVarKeywords) varkw = static_cast<int>(i);
  }
  std::vector<Value> extra;
  for (Value& a : args) {
    while (next_positional < params.size() &&
           params[next_positional].type != Param::Type::kPositional) {
      ++next_positional;
    }
    if (next_positional < params.size()) {
      scope->vars[params[next_positional].name] = std::move(a);
      bound[next_positional] = true;
      ++next_positional;
    } else if (varargs >= 0) {
      extra.push_back(std::move(a));
    } else {
      size_t defaults = 0;
      for (size_t i = 0; i < params.size(); ++i) {
        if (params[i].type == Param::Type::kPositional && f->has_default[i]) ++defaults;
      }
      std::string takes = defaults > 0 ? absl::StrCat("from ", positional_count - defaults,
                                                      " to ", positional_count)
                                       : absl::StrCat(positional_count);
      return Fail(ErrorType::kTypeError,
                  absl::StrCat(def.name, "() takes ", takes, " positional argument",
                               positional_count == 1 && defaults == 0 ? "" : "s", " but ",
                               args.size(), args.size() == 1 ? " was" : " were", " given"));
    }
  }
  if (varargs >= 0) {
    bound[static_cast<size_t>(varargs)] = true;
    scope->vars[params[static_cast<size_t>(varargs)].name] = NewTuple(std::move(extra));
  }
  Value kwdict;
  if (varkw >= 0) {
    kwdict = Value::FromObject(new DictObj());
    bound[static_cast<size_t>(varkw)] = true;
  }
  for (auto& [name, value] : kwargs) {
    size_t i = 0;
    for (; i < params.size(); ++i) {
      if (params[i].name == name && (params[i].type == Param::Type::kPositional ||
                                     params[i].type == Param::Type::kKeywordOnly)) {
        break;
      }
    }
    if (i < params.size()) {
      if (bound[i]) {
        return Fail(ErrorType::kTypeError, absl::StrCat(def.name, "() got multiple values for argument '",
                                                        name, "'"));
      }
      scope->vars[name] = std::move(value);
      bound[i] = true;
    } else if (varkw >= 0) {
      kwdict.dict()->Set(Value::Str(name), std::move(value));
    } else {
      return Fail(ErrorType::kTypeError, absl::StrCat(def.name, "() got an unexpected keyword argument '",
                                                      name, "'"));
    }
  }
  if (varkw >= 0) scope->vars[params[static_cast<size_t>(varkw)].name] = std::move(kwdict);
  std::vector<std::string> missing_positional, missing_keyword;
  for (size_t i = 0; i < params.size(); ++i) {
    if (bound[i]) continue;
    if (f->has_default[i]) {
      scope->vars[params[i].name] = f->defaults[i];
    } else if (params[i].type == Param::Type::kPositional) {
      missing_positional.push_back(absl::StrCat("'", params[i].name, "'"));
    } else {
      missing_keyword.push_back(absl::StrCat("'", params[i].name, "'"));
    }
  }
  auto join = [](const std::vector<std::string>& names) {
    if (names.size() == 1) return names[0];
    return absl::StrCat(absl::StrJoin(names.begin(), names.end() - 1, ", "), " and ", names.back());
  };
  if (!missing_positional.empty()) {
    return Fail(ErrorType::kTypeError,
                absl::StrCat(def.name, "() missing ", missing_positional.size(),
                             " required positional argument",
                             missing_positional.size() == 1 ? "" : "s", ": ",
                             join(missing_positional)));
  }
  if (!missing_keyword.empty()) {
    return Fail(ErrorType::kTypeError,
                absl::StrCat(def.name, "() missing ", missing_keyword.size(),
                             " required keyword-only argument",
                             missing_keyword.size() == 1 ? "" : "s", ": ", join(missing_keyword)));
  }
  return true;
}

bool Evaluator::CallFunction(FunctionObj* f, Args& args, Kwargs& kwargs, Value* out) {
  if (!Step()) return false;
  if (call_depth_ >= limits_.max_call_depth) {
    return Fail(ErrorType::kRecursionError,
                absl::StrCat("maximum recursion depth exceeded (limit: ", limits_.max_call_depth,
                             " nested calls)"));
  }
  if (!CheckNativeStack()) return false;
  Value fn_hold = Value::FromObject(f);  // The callee may rebind the name it was called by.
  auto* scope = new ScopeObj(ScopeObj::Type::kFunction, &f->def->scope, f->closure);
  Value scope_hold = Value::FromObject(scope);
  if (!BindArguments(f, args, kwargs, scope)) return false;
  ScopeObj* saved_scope = current_;
  FunctionObj* saved_function = current_function_;
  int saved_line = line_;
  current_ = scope;
  current_function_ = f;
  ++call_depth_;
  bool ok = false;
  if (f->def->lambda_body) {
    ok = Eval(*f->def->lambda_body, out);
  } else {
    Flow flow = ExecBlock(f->def->body);
    ok = flow != Flow::kError;
    if (ok) {
      *out = flow == Flow::kReturn ? std::move(return_value_) : Value();
      return_value_ = Value();
    }
  }
  --call_depth_;
  current_ = saved_scope;
  current_function_ = saved_function;
  if (ok) line_ = saved_line;
  return ok;
}

}  // namespace uavfarm::script::internal
