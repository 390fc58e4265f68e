// The builtin namespace: the table of builtin names (functions, types, classes) and type().
// The builtins themselves are in builtins_iteration.cc, builtins_numeric.cc, builtins_types.cc,
// builtin_classes.cc and math_module.cc; the methods of builtin values in methods.cc.
//
// Only pure computation lives here: nothing in this file can reach files, the network, the
// environment, processes or clocks. Names a script might use for those (open, exec, eval,
// __import__, input, getattr, globals, ...) are simply not defined, so they raise NameError.

#include "sim_worker/script/builtins_internal.h"
#include "sim_worker/script/runtime.h"

namespace uavfarm::script::internal {
namespace {

bool TypeCannotCreate(Evaluator& ev, Args&, Kwargs&, Value*) {
  return ev.Fail(ErrorType::kTypeError, "cannot create instances of this type");
}

bool Type(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out);

}  // namespace

const BuiltinTable& Table() {
  static const BuiltinTable* table = [] {
    auto* t = new BuiltinTable();
    struct Entry {
      const char* name;
      BuiltinFn fn;
      bool is_type = false;
    };
    const Entry entries[] = {
        {"print", Print, false},       {"range", Range, true},         {"len", Len, false},
        {"abs", Abs, false},           {"min", Min, false},            {"max", Max, false},
        {"round", Round, false},       {"int", Int, true},             {"float", Float, true},
        {"str", Str, true},            {"bool", Bool, true},           {"list", List, true},
        {"tuple", Tuple, true},        {"dict", Dict, true},           {"sum", Sum, false},
        {"enumerate", Enumerate, false}, {"zip", Zip, false},          {"sorted", Sorted, false},
        {"reversed", Reversed, false}, {"isinstance", IsInstance, false}, {"any", Any, false},
        {"all", All, false},           {"map", Map, false},            {"filter", Filter, false},
        {"divmod", DivMod, false},     {"pow", Pow, false},            {"repr", Repr, false},
        {"format", FormatBuiltin, false}, {"chr", Chr, false},         {"ord", Ord, false},
        {"type", Type, false},         {"set", Set, true},             {"super", Super, false},
        {"issubclass", IsSubclass, false},
    };
    for (const Entry& e : entries) {
      t->names[e.name] = MakeImmortal(new BuiltinObj(e.name, e.fn, e.is_type));
      if (e.is_type) t->types_by_name[e.name] = t->names[e.name];
    }
    for (const char* name : {"NoneType", "function", "builtin_function_or_method", "method",
                             "module", "AirSimWrapper", "type"}) {
      t->types_by_name[name] = MakeImmortal(new BuiltinObj(name, TypeCannotCreate, true));
    }
    AddClasses(t);
    return t;
  }();
  return *table;
}

namespace {

bool Type(Evaluator& ev, Args& args, Kwargs& kwargs, Value* out) {
  if (!NoKwargs(ev, "type", kwargs) || !Arity(ev, "type", args, 1, 1)) return false;
  if (args[0].kind() == Kind::kInstance) {
    *out = args[0].instance()->cls;
    return true;
  }
  const auto& types = Table().types_by_name;
  auto it = types.find(std::string(args[0].TypeName()));
  if (it == types.end()) it = types.find("function");
  *out = it->second;
  return true;
}

}  // namespace

const absl::flat_hash_map<std::string, Value>& Builtins() { return Table().names; }

bool IsInstanceOfBuiltinType(const Value& v, const BuiltinObj& type) {
  if (v.kind() == Kind::kInstance) return false;
  const std::string& t = type.name;
  if (t == "int") return v.is_integer();
  if (t == "float") return v.is_float();
  if (t == "bool") return v.is_bool();
  if (t == "str") return v.is_str();
  if (t == "list") return v.is_list();
  if (t == "tuple") return v.is_tuple();
  if (t == "dict") return v.is_dict();
  if (t == "range") return v.kind() == Kind::kRange;
  return v.TypeName() == t;
}

}  // namespace uavfarm::script::internal
