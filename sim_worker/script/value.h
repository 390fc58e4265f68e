// Values of the script language and the heap that owns them.
//
// A Value is a small tagged union: None, bool, int (64-bit), float inline; str, list, tuple,
// dict, range, functions, modules and the skill object as reference-counted heap Objects.
// Reference counts are not atomic: one script run (and every Value it creates) belongs to one
// thread. Objects created while a Heap is current are tracked by it, so that reference cycles a
// script builds (`a.append(a)`) are broken and freed when the run ends. Literal constants of a
// parsed program and the builtins are immortal (never counted), so one parsed program can be run
// from several threads at once.
//
// A SkillHost receives and returns Values; it must not keep them after its call returns.
#ifndef UAVFARM_SIM_WORKER_SCRIPT_VALUE_H_
#define UAVFARM_SIM_WORKER_SCRIPT_VALUE_H_

#include <cstddef>
#include <cstdint>
#include <string>

#include "absl/strings/string_view.h"
#include <string_view>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"

namespace uavfarm::script {

enum class Kind : uint8_t {
  kNone,
  kBool,
  kInt,
  kFloat,
  // Heap kinds from here on.
  kStr,
  kList,
  kTuple,
  kDict,
  kRange,
  kFunction,
  kBuiltin,
  kBoundMethod,
  kModule,
  kSkillHost,
  kSet,
  kClass,     // A class: one the script defines, `object`, or a builtin exception class.
  kInstance,  // An instance of a kClass (exceptions included).
  kSuper,     // What `super()` returns: attribute lookup that starts above a class.
  kScope,  // Internal: a function's variables, held by closures. Never a script-visible value.
};

class Heap;
class Object;
class StrObj;
class ListObj;
class TupleObj;
class DictObj;
class RangeObj;
class SetObj;
class ClassObj;
class InstanceObj;

class Value {
 public:
  Value() noexcept : kind_(Kind::kNone), i_(0) {}
  Value(const Value& other) noexcept : kind_(other.kind_), i_(other.i_) { IncRef(); }
  Value(Value&& other) noexcept : kind_(other.kind_), i_(other.i_) {
    other.kind_ = Kind::kNone;
    other.i_ = 0;
  }
  Value& operator=(const Value& other) noexcept;
  Value& operator=(Value&& other) noexcept;
  ~Value() { DecRef(); }

  static Value None() { return Value(); }
  static Value Bool(bool b) {
    Value v;
    v.kind_ = Kind::kBool;
    v.b_ = b;
    return v;
  }
  static Value Int(int64_t i) {
    Value v;
    v.kind_ = Kind::kInt;
    v.i_ = i;
    return v;
  }
  static Value Float(double f) {
    Value v;
    v.kind_ = Kind::kFloat;
    v.f_ = f;
    return v;
  }
  static Value Str(std::string s);
  static Value List(std::vector<Value> items);
  static Value Tuple(std::vector<Value> items);
  static Value FloatList(const std::vector<double>& items);  // For skill hosts: positions.
  // Takes a new reference to `object` (which may have just been allocated).
  static Value FromObject(Object* object);

  Kind kind() const { return kind_; }
  bool is_none() const { return kind_ == Kind::kNone; }
  bool is_bool() const { return kind_ == Kind::kBool; }
  bool is_int() const { return kind_ == Kind::kInt; }
  bool is_float() const { return kind_ == Kind::kFloat; }
  bool is_str() const { return kind_ == Kind::kStr; }
  bool is_list() const { return kind_ == Kind::kList; }
  bool is_tuple() const { return kind_ == Kind::kTuple; }
  bool is_dict() const { return kind_ == Kind::kDict; }
  bool is_set() const { return kind_ == Kind::kSet; }
  bool is_heap() const { return kind_ >= Kind::kStr; }
  // bool, int or float (bool is an int subtype, as in Python).
  bool is_number() const {
    return kind_ == Kind::kInt || kind_ == Kind::kFloat || kind_ == Kind::kBool;
  }
  // bool or int.
  bool is_integer() const { return kind_ == Kind::kInt || kind_ == Kind::kBool; }

  bool bool_value() const { return b_; }
  int64_t int_value() const { return kind_ == Kind::kBool ? (b_ ? 1 : 0) : i_; }
  double float_value() const { return f_; }
  // Any number as a double.
  double ToDouble() const {
    return kind_ == Kind::kFloat ? f_ : static_cast<double>(int_value());
  }
  Object* object() const { return is_heap() ? o_ : nullptr; }
  const std::string& str() const;  // Precondition: is_str().
  ListObj* list() const;           // Precondition: is_list().
  TupleObj* tuple() const;         // Precondition: is_tuple().
  DictObj* dict() const;           // Precondition: is_dict().
  RangeObj* range() const;         // Precondition: kind() == kRange.
  SetObj* set() const;             // Precondition: is_set().
  ClassObj* cls() const;           // Precondition: kind() == kClass.
  InstanceObj* instance() const;   // Precondition: kind() == kInstance.
  // The items of a list or tuple; precondition: is_list() || is_tuple().
  const std::vector<Value>& items() const;

  // Python's type name: "int", "list", "function", ...
  absl::string_view TypeName() const;

 private:
  void IncRef() const;
  void DecRef();

  Kind kind_;
  union {
    bool b_;
    int64_t i_;
    double f_;
    Object* o_;
  };
};

class Object {
 public:
  explicit Object(Kind kind);
  virtual ~Object();
  Object(const Object&) = delete;
  Object& operator=(const Object&) = delete;

  Kind kind() const { return kind_; }
  void IncRef() {
    if (!immortal_) ++refs_;
  }
  void DecRef() {
    if (!immortal_ && --refs_ == 0) delete this;
  }
  // An immortal object is never counted nor freed through Values; its owner deletes it.
  void MakeImmortal();
  bool immortal() const { return immortal_; }

  // Drops every Value this object holds; used to break cycles when the heap is torn down.
  virtual void ClearReferences() {}
  // Tells the heap this object now holds about `bytes` bytes (for the heap budget).
  void Account(size_t bytes);

 private:
  friend class Heap;
  Kind kind_;
  bool immortal_ = false;
  uint32_t refs_ = 0;
  Heap* heap_ = nullptr;
  Object* prev_ = nullptr;
  Object* next_ = nullptr;
  size_t accounted_ = 0;
};

class StrObj : public Object {
 public:
  explicit StrObj(std::string s);
  std::string value;
};

class ListObj : public Object {
 public:
  ListObj() : Object(Kind::kList) {}
  explicit ListObj(std::vector<Value> v);
  ~ListObj() override;
  void ClearReferences() override;
  std::vector<Value> items;
};

class TupleObj : public Object {
 public:
  explicit TupleObj(std::vector<Value> v);
  ~TupleObj() override;
  void ClearReferences() override;
  std::vector<Value> items;
};

class RangeObj : public Object {
 public:
  RangeObj(int64_t start, int64_t stop, int64_t step)
      : Object(Kind::kRange), start(start), stop(stop), step(step) {}
  int64_t Length() const;
  int64_t At(int64_t index) const { return start + index * step; }
  int64_t start, stop, step;
};

// Hash and equality of dict keys. Preconditions (checked by the interpreter before a key is
// used): the key is hashable (None, bool, int, float, str, or a tuple of hashables) and nested
// at most kMaxKeyDepth deep. 1, 1.0 and True are the same key, as in Python.
inline constexpr int kMaxKeyDepth = 64;
struct KeyHash {
  size_t operator()(const Value& v) const;
};
struct KeyEq {
  bool operator()(const Value& a, const Value& b) const;
};

class DictObj : public Object {
 public:
  DictObj() : Object(Kind::kDict) {}
  ~DictObj() override;
  void ClearReferences() override;

  Value* Find(const Value& key);
  void Set(const Value& key, Value value);
  bool Erase(const Value& key);
  size_t size() const { return entries.size(); }
  void Clear();

  // Insertion order, as Python's dict.
  std::vector<std::pair<Value, Value>> entries;

 private:
  void Reindex();
  absl::flat_hash_map<Value, size_t, KeyHash, KeyEq> index_;
};

// Python's hash() of a hashable Value (KeyHash's preconditions), as CPython 3.11 computes it
// for numbers and tuples of them, so that sets iterate (and print) in CPython's order. Strings
// are hashed with a fixed function: CPython randomises theirs per process, so no order of a set
// of strings is "the" CPython order. Other objects hash by identity. Never -1.
int64_t PyHash(const Value& v);

// A set: CPython's open-addressing table (linear probes, then perturbation; dummies on removal;
// the same growth rule), so that iteration order is CPython's for the same operations.
// Preconditions as for dict keys: hashable keys, checked by the interpreter.
class SetObj : public Object {
 public:
  SetObj();
  ~SetObj() override;
  void ClearReferences() override;

  struct Entry {
    Value key;
    int64_t hash = 0;
    uint8_t state = 0;  // kEmpty, kActive, kDummy.
  };
  static constexpr uint8_t kEmpty = 0, kActive = 1, kDummy = 2;

  bool Contains(const Value& key) const { return Contains(key, PyHash(key)); }
  bool Contains(const Value& key, int64_t hash) const;
  void Add(const Value& key) { Add(key, PyHash(key)); }
  void Add(const Value& key, int64_t hash);
  // False when the key was absent.
  bool Discard(const Value& key) { return Discard(key, PyHash(key)); }
  bool Discard(const Value& key, int64_t hash);
  // Precondition: size() > 0.
  Value Pop();
  void Clear();
  // set_update_internal with another set (set_merge).
  void Merge(const SetObj& other);
  // Before adding the n keys of a dict (set_update_internal's one resize for dicts).
  void PrepareForDict(size_t n);
  // Resizes away dummies when more than a quarter of the table is dummies (after removals).
  void CompactAfterRemovals();
  void SwapContents(SetObj* other);

  size_t size() const { return used_; }
  // Table order, as CPython iterates a set.
  const std::vector<Entry>& table() const { return table_; }
  std::vector<Value> Keys() const;

 private:
  size_t FindSlot(const Value& key, int64_t hash) const;  // table_.size() when absent.
  void Resize(size_t min_used);
  void InsertClean(Value key, int64_t hash);
  void Reaccount();

  std::vector<Entry> table_;
  size_t fill_ = 0;  // Active + dummy.
  size_t used_ = 0;  // Active.
  size_t finger_ = 0;
};

// A class: defined by the script (`class A(B): ...`), or `object`, or a builtin exception class
// (immortal and shared by all runs, so never modified).
class ClassObj : public Object {
 public:
  ClassObj(std::string name, Value base);
  ~ClassObj() override;
  void ClearReferences() override;

  // The class or one of its bases defines `name` (searched upwards); null otherwise.
  const Value* Lookup(const std::string& name) const;
  // True when this class is `other` or derives from it.
  bool IsSubclassOf(const ClassObj* other) const;
  ClassObj* base_class() const { return base.kind() == Kind::kClass ? base.cls() : nullptr; }

  std::string name;
  Value base;  // The base class; None only for `object`.
  absl::flat_hash_map<std::string, Value> attrs;
  bool builtin = false;     // `object` and the exception classes.
  bool exception = false;   // BaseException or a subclass.
  int error_type = -1;      // Builtin classes: the ErrorType it is, or -1.
};

// An instance of a class; exception instances keep their arguments in attrs["args"].
class InstanceObj : public Object {
 public:
  explicit InstanceObj(Value cls);
  ~InstanceObj() override;
  void ClearReferences() override;
  void SetAttr(const std::string& name, Value value);
  ClassObj* class_obj() const { return cls.cls(); }

  Value cls;
  absl::flat_hash_map<std::string, Value> attrs;
  int raised_line = 0;  // Exceptions: where first raised (a re-raise keeps it, as a traceback).
};

// Tracks the objects of one script run. While a Heap::Activation is alive on a thread, every
// Object constructed on that thread is linked into the heap; the Heap's destructor breaks all
// remaining reference cycles and frees them.
class Heap {
 public:
  Heap() = default;
  ~Heap();
  Heap(const Heap&) = delete;
  Heap& operator=(const Heap&) = delete;

  class Activation {
   public:
    explicit Activation(Heap* heap);
    ~Activation();

   private:
    Heap* previous_;
  };

  static Heap* Current();
  size_t bytes() const { return bytes_; }

 private:
  friend class Object;
  void Link(Object* o);
  void Unlink(Object* o);

  Object* head_ = nullptr;
  size_t bytes_ = 0;
  size_t live_ = 0;
};

}  // namespace uavfarm::script

#endif  // UAVFARM_SIM_WORKER_SCRIPT_VALUE_H_
