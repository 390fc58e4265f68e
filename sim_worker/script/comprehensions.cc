// The Evaluator's list, set and dict comprehensions and generator expressions (each runs in
// its own scope, as in Python 3).
#include <utility>

#include "sim_worker/script/interpreter_internal.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {

bool Evaluator::EvalComp(const CompExpr& e, Value* out) {
  // The comprehension's targets live in their own scope, as in Python 3.
  ScopeObj* scope = new ScopeObj(ScopeObj::Type::kComprehension, nullptr, current_);
  Value hold = Value::FromObject(scope);
  ScopeObj* saved = current_;
  current_ = scope;
  std::vector<Value> list;
  Value dict;
  if (e.type == CompExpr::Type::kDict) dict = Value::FromObject(new DictObj());
  Value set;
  if (e.type == CompExpr::Type::kSet) set = Value::FromObject(new SetObj());
  bool ok = EvalCompClause(e, 0, &list, e.type == CompExpr::Type::kDict ? dict.dict() : nullptr,
                           e.type == CompExpr::Type::kSet ? set.set() : nullptr);
  current_ = saved;
  if (!ok) return false;
  if (e.type == CompExpr::Type::kDict) {
    *out = std::move(dict);
  } else if (e.type == CompExpr::Type::kSet) {
    *out = std::move(set);
  } else {
    *out = NewList(std::move(list));  // Generator expressions are evaluated eagerly.
  }
  return true;
}

bool Evaluator::EvalCompClause(const CompExpr& e, size_t clause, std::vector<Value>* list,
                               DictObj* dict, SetObj* set) {
  const CompExpr::Clause& c = e.clauses[clause];
  Value iterable;
  // The first iterable is evaluated in the enclosing scope.
  if (clause == 0) {
    ScopeObj* inner = current_;
    current_ = inner->parent;
    bool ok = Eval(*c.iter, &iterable);
    current_ = inner;
    if (!ok) return false;
  } else if (!Eval(*c.iter, &iterable)) {
    return false;
  }
  Iter it;
  if (!it.Init(*this, iterable)) return false;
  Value item;
  while (it.Next(&item)) {
    if (!Step()) return false;
    if (!Assign(*c.target, std::move(item))) return false;
    bool keep = true;
    for (const auto& cond : c.conditions) {
      Value t;
      if (!Eval(*cond, &t)) return false;
      if (!Truthy(t)) {
        keep = false;
        break;
      }
    }
    if (!keep) continue;
    if (clause + 1 < e.clauses.size()) {
      if (!EvalCompClause(e, clause + 1, list, dict, set)) return false;
      continue;
    }
    if (dict != nullptr) {
      Value k, v;
      if (!Eval(*e.element, &k) || !Eval(*e.value, &v) || !CheckHashable(k)) return false;
      dict->Set(k, std::move(v));
      if (!CheckContainerSize(dict->size(), "dict")) return false;
    } else if (set != nullptr) {
      Value v;
      if (!Eval(*e.element, &v) || !SetAdd(set, v)) return false;
    } else {
      Value v;
      if (!Eval(*e.element, &v)) return false;
      list->push_back(std::move(v));
      if (!CheckContainerSize(list->size(), "list")) return false;
    }
  }
  return true;
}

}  // namespace uavfarm::script::internal
