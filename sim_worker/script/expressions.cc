// The Evaluator's expression dispatch (Eval) and the displays and chained comparisons it
// evaluates directly. Calls, comprehensions, operators and text are in their own files.
#include <utility>

#include "absl/strings/str_cat.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {

bool Evaluator::Eval(const Expr& e, Value* out) {
  switch (e.kind) {
    case ExprKind::kConst:
      *out = static_cast<const ConstExpr&>(e).value;
      return true;
    case ExprKind::kName:
      return Lookup(static_cast<const NameExpr&>(e).name, out);
    case ExprKind::kFString: {
      std::string s;
      if (!EvalFString(static_cast<const FStringExpr&>(e), &s)) return false;
      *out = Value::Str(std::move(s));
      return true;
    }
    case ExprKind::kList: {
      std::vector<Value> items;
      if (!EvalSequence(static_cast<const SequenceExpr&>(e), &items)) return false;
      *out = NewList(std::move(items));
      return true;
    }
    case ExprKind::kTuple: {
      std::vector<Value> items;
      if (!EvalSequence(static_cast<const SequenceExpr&>(e), &items)) return false;
      *out = NewTuple(std::move(items));
      return true;
    }
    case ExprKind::kDict:
      return EvalDict(static_cast<const DictExpr&>(e), out);
    case ExprKind::kSet:
      return EvalSet(static_cast<const SequenceExpr&>(e), out);
    case ExprKind::kComp:
      return EvalComp(static_cast<const CompExpr&>(e), out);
    case ExprKind::kAttribute: {
      const auto& a = static_cast<const AttributeExpr&>(e);
      Value obj;
      if (!Eval(*a.object, &obj)) return false;
      line_ = e.line;
      return GetAttr(obj, a.name, out);
    }
    case ExprKind::kSubscript: {
      const auto& s = static_cast<const SubscriptExpr&>(e);
      Value obj;
      if (!Eval(*s.object, &obj)) return false;
      if (s.index->kind == ExprKind::kSlice) {
        Value lo, hi, st;
        if (!EvalSliceBounds(static_cast<const SliceExpr&>(*s.index), &lo, &hi, &st)) return false;
        line_ = e.line;
        return GetSlice(obj, lo, hi, st, out);
      }
      Value index;
      if (!Eval(*s.index, &index)) return false;
      line_ = e.line;
      return GetItem(obj, index, out);
    }
    case ExprKind::kSlice:
      return Fail(ErrorType::kSyntaxError, "invalid slice");
    case ExprKind::kCall:
      return EvalCall(static_cast<const CallExpr&>(e), out);
    case ExprKind::kUnary: {
      const auto& u = static_cast<const UnaryExpr&>(e);
      Value v;
      if (!Eval(*u.operand, &v)) return false;
      line_ = e.line;
      return UnaryOp(u.op, v, out);
    }
    case ExprKind::kBinary: {
      const auto& b = static_cast<const BinaryExpr&>(e);
      Value l, r;
      if (!Eval(*b.left, &l) || !Eval(*b.right, &r)) return false;
      line_ = e.line;
      return BinaryOp(b.op, l, r, out);
    }
    case ExprKind::kBoolOp: {
      const auto& b = static_cast<const BoolOpExpr&>(e);
      for (size_t i = 0; i < b.values.size(); ++i) {
        if (!Eval(*b.values[i], out)) return false;
        bool t = Truthy(*out);
        if (i + 1 < b.values.size() && (b.is_and ? !t : t)) return true;
      }
      return true;
    }
    case ExprKind::kCompare:
      return EvalCompare(static_cast<const CompareExpr&>(e), out);
    case ExprKind::kIfExp: {
      const auto& c = static_cast<const IfExpExpr&>(e);
      Value t;
      if (!Eval(*c.test, &t)) return false;
      return Eval(Truthy(t) ? *c.body : *c.orelse, out);
    }
    case ExprKind::kLambda:
      return MakeFunction(*static_cast<const LambdaExpr&>(e).def, out);
    case ExprKind::kStarred:
      return Fail(ErrorType::kSyntaxError, "can't use starred expression here");
  }
  return Fail(ErrorType::kRuntimeError, "unknown expression");
}

bool Evaluator::EvalSequence(const SequenceExpr& e, std::vector<Value>* out) {
  out->reserve(e.elements.size());
  for (const auto& el : e.elements) {
    if (el->kind == ExprKind::kStarred) {
      Value v;
      std::vector<Value> spread;
      if (!Eval(*static_cast<const StarredExpr&>(*el).value, &v) || !Collect(v, &spread)) {
        return false;
      }
      for (Value& s : spread) out->push_back(std::move(s));
      if (!CheckContainerSize(out->size(), e.kind == ExprKind::kList ? "list" : "tuple")) {
        return false;
      }
      continue;
    }
    Value v;
    if (!Eval(*el, &v)) return false;
    out->push_back(std::move(v));
  }
  return true;
}

bool Evaluator::EvalDict(const DictExpr& e, Value* out) {
  Value d = Value::FromObject(new DictObj());
  for (size_t i = 0; i < e.values.size(); ++i) {
    if (!e.keys[i]) {
      Value m;
      if (!Eval(*e.values[i], &m)) return false;
      if (!m.is_dict()) {
        return Fail(ErrorType::kTypeError,
                    absl::StrCat("'", m.TypeName(), "' object is not a mapping"));
      }
      for (const auto& [k, v] : m.dict()->entries) d.dict()->Set(k, v);
    } else {
      Value k, v;
      if (!Eval(*e.keys[i], &k) || !Eval(*e.values[i], &v)) return false;
      line_ = e.line;
      if (!CheckHashable(k)) return false;
      d.dict()->Set(k, std::move(v));
    }
    if (!CheckContainerSize(d.dict()->size(), "dict")) return false;
  }
  *out = std::move(d);
  return true;
}

bool Evaluator::EvalCompare(const CompareExpr& e, Value* out) {
  Value left;
  if (!Eval(*e.left, &left)) return false;
  for (size_t i = 0; i < e.ops.size(); ++i) {
    Value right;
    if (!Eval(*e.comparators[i], &right)) return false;
    line_ = e.line;
    bool result = false;
    if (!CompareOp(e.ops[i], left, right, &result)) return false;
    if (!result) {
      *out = Value::Bool(false);
      return true;
    }
    left = std::move(right);
  }
  *out = Value::Bool(true);
  return true;
}

bool Evaluator::EvalSliceBounds(const SliceExpr& s, Value* lower, Value* upper, Value* step) {
  if (s.lower && !Eval(*s.lower, lower)) return false;
  if (s.upper && !Eval(*s.upper, upper)) return false;
  if (s.step && !Eval(*s.step, step)) return false;
  return true;
}

}  // namespace uavfarm::script::internal
