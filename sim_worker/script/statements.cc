// The Evaluator's statements (blocks, loops, import, del, augmented assignment) and name
// binding (lookup and assignment through the scope chain). Classes, try, raise and with are in
// objects.cc.
#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"
#include "sim_worker/script/interpreter_internal.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {

Evaluator::Flow Evaluator::ExecBlock(const Block& block) {
  for (const auto& s : block) {
    Flow f = ExecStmt(*s);
    if (f != Flow::kNormal) return f;
  }
  return Flow::kNormal;
}

Evaluator::Flow Evaluator::ExecStmt(const Stmt& s) {
  line_ = s.line;
  if (!Step()) return Flow::kError;
  switch (s.kind) {
    case StmtKind::kExpr: {
      Value v;
      return Eval(*static_cast<const ExprStmt&>(s).value, &v) ? Flow::kNormal : Flow::kError;
    }
    case StmtKind::kAssign: {
      const auto& a = static_cast<const AssignStmt&>(s);
      Value v;
      if (!Eval(*a.value, &v)) return Flow::kError;
      for (const auto& t : a.targets) {
        line_ = s.line;
        if (!Assign(*t, v)) return Flow::kError;
      }
      return Flow::kNormal;
    }
    case StmtKind::kAugAssign:
      return ExecAugAssign(static_cast<const AugAssignStmt&>(s)) ? Flow::kNormal : Flow::kError;
    case StmtKind::kIf: {
      const auto& i = static_cast<const IfStmt&>(s);
      for (const auto& b : i.branches) {
        Value t;
        if (!Eval(*b.test, &t)) return Flow::kError;
        if (Truthy(t)) return ExecBlock(b.body);
      }
      return ExecBlock(i.orelse);
    }
    case StmtKind::kWhile: return ExecWhile(static_cast<const WhileStmt&>(s));
    case StmtKind::kFor: return ExecFor(static_cast<const ForStmt&>(s));
    case StmtKind::kBreak: return Flow::kBreak;
    case StmtKind::kContinue: return Flow::kContinue;
    case StmtKind::kPass: return Flow::kNormal;
    case StmtKind::kReturn: {
      const auto& r = static_cast<const ReturnStmt&>(s);
      if (r.value) {
        Value v;
        if (!Eval(*r.value, &v)) return Flow::kError;
        return_value_ = std::move(v);
      } else {
        return_value_ = Value();
      }
      return Flow::kReturn;
    }
    case StmtKind::kDef: {
      const auto& d = static_cast<const DefStmt&>(s);
      Value f;
      if (!MakeFunction(*d.def, &f)) return Flow::kError;
      return AssignName(d.def->name, std::move(f)) ? Flow::kNormal : Flow::kError;
    }
    case StmtKind::kGlobal:
    case StmtKind::kNonlocal:
      return Flow::kNormal;  // Resolved at parse time.
    case StmtKind::kImport:
      return ExecImport(static_cast<const ImportStmt&>(s)) ? Flow::kNormal : Flow::kError;
    case StmtKind::kImportFrom:
      return ExecImportFrom(static_cast<const ImportFromStmt&>(s)) ? Flow::kNormal : Flow::kError;
    case StmtKind::kDel:
      for (const auto& t : static_cast<const DelStmt&>(s).targets) {
        if (!ExecDel(*t)) return Flow::kError;
      }
      return Flow::kNormal;
    case StmtKind::kAssert: {
      const auto& a = static_cast<const AssertStmt&>(s);
      Value t;
      if (!Eval(*a.test, &t)) return Flow::kError;
      if (Truthy(t)) return Flow::kNormal;
      std::string message;
      if (a.message) {
        Value m;
        if (!Eval(*a.message, &m) || !Str(m, &message)) return Flow::kError;
      }
      line_ = s.line;
      Fail(ErrorType::kAssertionError, std::move(message));
      return Flow::kError;
    }
    case StmtKind::kTry: return ExecTry(static_cast<const TryStmt&>(s));
    case StmtKind::kRaise:
      ExecRaise(static_cast<const RaiseStmt&>(s));
      return Flow::kError;
    case StmtKind::kClass:
      return ExecClass(static_cast<const ClassStmt&>(s)) ? Flow::kNormal : Flow::kError;
    case StmtKind::kWith: return ExecWith(static_cast<const WithStmt&>(s), 0);
  }
  return Flow::kNormal;
}

Evaluator::Flow Evaluator::ExecWhile(const WhileStmt& s) {
  while (true) {
    line_ = s.line;
    if (!Step()) return Flow::kError;
    Value t;
    if (!Eval(*s.test, &t)) return Flow::kError;
    if (!Truthy(t)) break;
    Flow f = ExecBlock(s.body);
    if (f == Flow::kBreak) return Flow::kNormal;
    if (f == Flow::kReturn || f == Flow::kError) return f;
  }
  return ExecBlock(s.orelse);
}

Evaluator::Flow Evaluator::ExecFor(const ForStmt& s) {
  Value iterable;
  if (!Eval(*s.iter, &iterable)) return Flow::kError;
  Iter it;
  if (!it.Init(*this, iterable)) return Flow::kError;
  Value item;
  while (true) {
    line_ = s.line;
    if (!Step()) return Flow::kError;
    if (!it.Next(&item)) break;
    if (!Assign(*s.target, std::move(item))) return Flow::kError;
    Flow f = ExecBlock(s.body);
    if (f == Flow::kBreak) return Flow::kNormal;
    if (f == Flow::kReturn || f == Flow::kError) return f;
  }
  return ExecBlock(s.orelse);
}

bool Evaluator::ExecImport(const ImportStmt& s) {
  for (const auto& alias : s.names) {
    if (alias.module != "math") {
      return FailModuleNotFound(absl::StrCat("No module named '", alias.module,
                                             "' (only 'math' can be imported here)"));
    }
    if (!AssignName(alias.as, MathModule())) return false;
  }
  return true;
}

bool Evaluator::ExecImportFrom(const ImportFromStmt& s) {
  if (s.module != "math") {
    return FailModuleNotFound(absl::StrCat("No module named '", s.module,
                                           "' (only 'math' can be imported here)"));
  }
  const auto* math = static_cast<const ModuleObj*>(MathModule().object());
  if (s.star) {
    for (const auto& [name, value] : math->ordered) {
      if (!AssignName(name, value)) return false;
    }
    return true;
  }
  for (const auto& [name, as] : s.names) {
    auto it = math->attrs.find(name);
    if (it == math->attrs.end()) {
      return Fail(ErrorType::kImportError,
                  absl::StrCat("cannot import name '", name, "' from 'math'"));
    }
    if (!AssignName(as, it->second)) return false;
  }
  return true;
}

bool Evaluator::ExecAugAssign(const AugAssignStmt& s) {
  const Expr& t = *s.target;
  if (t.kind == ExprKind::kName) {
    const auto& n = static_cast<const NameExpr&>(t);
    Value current, rhs, result;
    if (!Lookup(n.name, &current) || !Eval(*s.value, &rhs)) return false;
    line_ = s.line;
    if (!BinaryOp(s.op, current, rhs, &result, /*in_place=*/true)) return false;
    return AssignName(n.name, std::move(result));
  }
  if (t.kind == ExprKind::kSubscript) {
    const auto& sub = static_cast<const SubscriptExpr&>(t);
    Value obj, index, current, rhs, result;
    if (!Eval(*sub.object, &obj)) return false;
    if (sub.index->kind == ExprKind::kSlice) {
      return Fail(ErrorType::kTypeError, "augmented assignment to a slice is not supported");
    }
    if (!Eval(*sub.index, &index) || !GetItem(obj, index, &current) || !Eval(*s.value, &rhs)) {
      return false;
    }
    line_ = s.line;
    if (!BinaryOp(s.op, current, rhs, &result, true)) return false;
    return SetItem(obj, index, std::move(result));
  }
  const auto& a = static_cast<const AttributeExpr&>(t);
  Value obj, current, rhs, result;
  if (!Eval(*a.object, &obj)) return false;
  line_ = s.line;
  if (!GetAttr(obj, a.name, &current) || !Eval(*s.value, &rhs)) return false;
  line_ = s.line;
  if (!BinaryOp(s.op, current, rhs, &result, true)) return false;
  return SetAttr(obj, a.name, std::move(result));
}

bool Evaluator::ExecDel(const Expr& target) {
  switch (target.kind) {
    case ExprKind::kName: {
      const std::string& name = static_cast<const NameExpr&>(target).name;
      ScopeObj* scope = current_;
      if (scope->type == ScopeObj::Type::kFunction && scope->info->globals.contains(name)) {
        scope = globals_;
      }
      if (scope->vars.erase(name) == 0) {
        return Fail(ErrorType::kNameError, absl::StrCat("name '", name, "' is not defined"));
      }
      return true;
    }
    case ExprKind::kSubscript: {
      const auto& sub = static_cast<const SubscriptExpr&>(target);
      Value obj;
      if (!Eval(*sub.object, &obj)) return false;
      if (sub.index->kind == ExprKind::kSlice) {
        if (!obj.is_list()) {
          return Fail(ErrorType::kTypeError, absl::StrCat("'", obj.TypeName(),
                                                          "' object does not support item deletion"));
        }
        Value lo, hi, st;
        if (!EvalSliceBounds(static_cast<const SliceExpr&>(*sub.index), &lo, &hi, &st)) return false;
        // Delete by rebuilding without the selected indices.
        Value selected;
        auto& items = obj.list()->items;
        std::vector<Value> indices;
        Value range_obj = Value::FromObject(new RangeObj(0, static_cast<int64_t>(items.size()), 1));
        if (!GetSlice(range_obj, lo, hi, st, &selected)) return false;
        std::vector<bool> drop(items.size(), false);
        RangeObj* r = selected.range();
        for (int64_t k = 0; k < r->Length(); ++k) drop[static_cast<size_t>(r->At(k))] = true;
        std::vector<Value> kept;
        for (size_t k = 0; k < items.size(); ++k) {
          if (!drop[k]) kept.push_back(items[k]);
        }
        items = std::move(kept);
        return Charge(drop.size());
      }
      Value index;
      if (!Eval(*sub.index, &index)) return false;
      return DelItem(obj, index);
    }
    case ExprKind::kTuple:
    case ExprKind::kList:
      for (const auto& e : static_cast<const SequenceExpr&>(target).elements) {
        if (!ExecDel(*e)) return false;
      }
      return true;
    case ExprKind::kAttribute: {
      const auto& a = static_cast<const AttributeExpr&>(target);
      Value obj;
      if (!Eval(*a.object, &obj)) return false;
      return DelAttr(obj, a.name);
    }
    default:
      return Fail(ErrorType::kTypeError, "cannot delete this target");
  }
}

bool Evaluator::Lookup(const std::string& name, Value* out) {
  for (ScopeObj* s = current_; s != nullptr; s = s->parent) {
    if (s == exec_locals_ && s != current_) continue;  // exec() locals: top level only.
    if (s->type == ScopeObj::Type::kFunction) {
      if (s->info->globals.contains(name)) {
        s = globals_;
      } else {
        auto it = s->vars.find(name);
        if (it != s->vars.end()) {
          *out = it->second;
          return true;
        }
        if (s->info->locals.contains(name)) {
          return Fail(ErrorType::kUnboundLocalError,
                      absl::StrCat("cannot access local variable '", name,
                                   "' where it is not associated with a value"));
        }
        continue;
      }
    }
    auto it = s->vars.find(name);
    if (it != s->vars.end()) {
      *out = it->second;
      return true;
    }
    if (s->type == ScopeObj::Type::kModule) break;
  }
  const auto& builtins = Builtins();
  auto it = builtins.find(name);
  if (it != builtins.end()) {
    *out = it->second;
    return true;
  }
  return Fail(ErrorType::kNameError, absl::StrCat("name '", name, "' is not defined"));
}

bool Evaluator::AssignName(const std::string& name, Value value) {
  ScopeObj* s = current_;
  if (s->type == ScopeObj::Type::kFunction) {
    if (s->info->globals.contains(name)) {
      globals_->vars[name] = std::move(value);
      return true;
    }
    if (s->info->nonlocals.contains(name)) {
      for (ScopeObj* p = s->parent; p != nullptr && p->type != ScopeObj::Type::kModule;
           p = p->parent) {
        if (p->type == ScopeObj::Type::kFunction && p->info->locals.contains(name)) {
          p->vars[name] = std::move(value);
          return true;
        }
      }
      return Fail(ErrorType::kNameError, absl::StrCat("no binding for nonlocal '", name, "' found"));
    }
  }
  s->vars[name] = std::move(value);
  return true;
}

bool Evaluator::Assign(const Expr& target, Value value) {
  switch (target.kind) {
    case ExprKind::kName:
      return AssignName(static_cast<const NameExpr&>(target).name, std::move(value));
    case ExprKind::kSubscript: {
      const auto& sub = static_cast<const SubscriptExpr&>(target);
      Value obj;
      if (!Eval(*sub.object, &obj)) return false;
      if (sub.index->kind == ExprKind::kSlice) {
        if (!obj.is_list()) {
          return Fail(ErrorType::kTypeError, absl::StrCat("'", obj.TypeName(),
                                                          "' object does not support item assignment"));
        }
        Value lo, hi, st;
        if (!EvalSliceBounds(static_cast<const SliceExpr&>(*sub.index), &lo, &hi, &st)) return false;
        std::vector<Value> replacement;
        if (!Collect(value, &replacement)) return false;
        auto& items = obj.list()->items;
        Value range_obj = Value::FromObject(new RangeObj(0, static_cast<int64_t>(items.size()), 1));
        Value selected;
        if (!GetSlice(range_obj, lo, hi, st, &selected)) return false;
        RangeObj* r = selected.range();
        int64_t n = r->Length();
        if (r->step == 1) {
          int64_t start = n > 0 ? r->start : std::min<int64_t>(std::max<int64_t>(r->start, 0),
                                                                static_cast<int64_t>(items.size()));
          if (!CheckContainerSize(items.size() - static_cast<size_t>(n) + replacement.size(), "list")) {
            return false;
          }
          items.erase(items.begin() + start, items.begin() + start + n);
          items.insert(items.begin() + start, replacement.begin(), replacement.end());
          obj.list()->Account(sizeof(ListObj) + items.size() * sizeof(Value));
          return Charge(items.size());
        }
        if (static_cast<int64_t>(replacement.size()) != n) {
          return Fail(ErrorType::kValueError,
                      absl::StrCat("attempt to assign sequence of size ", replacement.size(),
                                   " to extended slice of size ", n));
        }
        for (int64_t k = 0; k < n; ++k) items[static_cast<size_t>(r->At(k))] = replacement[static_cast<size_t>(k)];
        return true;
      }
      Value index;
      if (!Eval(*sub.index, &index)) return false;
      return SetItem(obj, index, std::move(value));
    }
    case ExprKind::kAttribute: {
      const auto& a = static_cast<const AttributeExpr&>(target);
      Value obj;
      if (!Eval(*a.object, &obj)) return false;
      return SetAttr(obj, a.name, std::move(value));
    }
    case ExprKind::kTuple:
    case ExprKind::kList: {
      const auto& targets = static_cast<const SequenceExpr&>(target).elements;
      std::vector<Value> values;
      if (value.is_list() || value.is_tuple()) {
        values = value.items();
      } else {
        if (value.kind() != Kind::kStr && value.kind() != Kind::kDict &&
            value.kind() != Kind::kRange) {
          return Fail(ErrorType::kTypeError, absl::StrCat("cannot unpack non-iterable ",
                                                          value.TypeName(), " object"));
        }
        if (!Collect(value, &values)) return false;
      }
      size_t star = targets.size();
      for (size_t i = 0; i < targets.size(); ++i) {
        if (targets[i]->kind == ExprKind::kStarred) star = i;
      }
      if (star == targets.size()) {
        if (values.size() != targets.size()) {
          if (values.size() > targets.size()) {
            return Fail(ErrorType::kValueError,
                        absl::StrCat("too many values to unpack (expected ", targets.size(), ")"));
          }
          return Fail(ErrorType::kValueError,
                      absl::StrCat("not enough values to unpack (expected ", targets.size(),
                                   ", got ", values.size(), ")"));
        }
        for (size_t i = 0; i < targets.size(); ++i) {
          if (!Assign(*targets[i], std::move(values[i]))) return false;
        }
        return true;
      }
      size_t before = star, after = targets.size() - star - 1;
      if (values.size() < before + after) {
        return Fail(ErrorType::kValueError,
                    absl::StrCat("not enough values to unpack (expected at least ",
                                 before + after, ", got ", values.size(), ")"));
      }
      for (size_t i = 0; i < before; ++i) {
        if (!Assign(*targets[i], values[i])) return false;
      }
      std::vector<Value> rest(values.begin() + static_cast<std::ptrdiff_t>(before),
                              values.end() - static_cast<std::ptrdiff_t>(after));
      if (!Assign(*static_cast<const StarredExpr&>(*targets[star]).value, NewList(std::move(rest)))) {
        return false;
      }
      for (size_t i = 0; i < after; ++i) {
        if (!Assign(*targets[star + 1 + i], values[values.size() - after + i])) return false;
      }
      return true;
    }
    default:
      return Fail(ErrorType::kSyntaxError, "cannot assign to expression");
  }
}

}  // namespace uavfarm::script::internal
