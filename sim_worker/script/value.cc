#include "sim_worker/script/value.h"

#include <cmath>
#include <cstring>

#include "absl/hash/hash.h"

namespace uavfarm::script {
namespace {

thread_local Heap* g_current_heap = nullptr;

// Deeply nested containers (`a = [a]` in a loop) would free recursively, one C++ frame per
// level. Past a small depth the children are parked here and freed iteratively by the
// outermost release (CPython's "trashcan").
constexpr int kMaxReleaseDepth = 32;
thread_local int g_release_depth = 0;
thread_local std::vector<Value>* g_parked = nullptr;

void ReleaseValues(std::vector<Value>* values) {
  if (g_release_depth >= kMaxReleaseDepth) {
    if (g_parked == nullptr) g_parked = new std::vector<Value>();
    for (Value& v : *values) {
      if (v.is_heap()) g_parked->push_back(std::move(v));
    }
    values->clear();
    return;
  }
  ++g_release_depth;
  values->clear();
  if (g_release_depth == 1 && g_parked != nullptr) {
    while (!g_parked->empty()) {
      Value v = std::move(g_parked->back());
      g_parked->pop_back();
      v = Value();
    }
    delete g_parked;
    g_parked = nullptr;
  }
  --g_release_depth;
}

}  // namespace

// ---- Value ------------------------------------------------------------------------------------

Value& Value::operator=(const Value& other) noexcept {
  if (this != &other) {
    other.IncRef();
    DecRef();
    kind_ = other.kind_;
    i_ = other.i_;
  }
  return *this;
}

Value& Value::operator=(Value&& other) noexcept {
  if (this != &other) {
    Kind k = other.kind_;
    int64_t bits = other.i_;
    other.kind_ = Kind::kNone;
    other.i_ = 0;
    DecRef();
    kind_ = k;
    i_ = bits;
  }
  return *this;
}

void Value::IncRef() const {
  if (is_heap()) o_->IncRef();
}

void Value::DecRef() {
  if (is_heap()) {
    Object* o = o_;
    kind_ = Kind::kNone;
    i_ = 0;
    o->DecRef();
  }
}

Value Value::FromObject(Object* object) {
  Value v;
  v.kind_ = object->kind();
  v.o_ = object;
  object->IncRef();
  return v;
}

Value Value::Str(std::string s) { return FromObject(new StrObj(std::move(s))); }
Value Value::List(std::vector<Value> items) { return FromObject(new ListObj(std::move(items))); }
Value Value::Tuple(std::vector<Value> items) {
  return FromObject(new TupleObj(std::move(items)));
}
Value Value::FloatList(const std::vector<double>& items) {
  std::vector<Value> values;
  values.reserve(items.size());
  for (double d : items) values.push_back(Float(d));
  return List(std::move(values));
}

const std::string& Value::str() const { return static_cast<StrObj*>(o_)->value; }
ListObj* Value::list() const { return static_cast<ListObj*>(o_); }
TupleObj* Value::tuple() const { return static_cast<TupleObj*>(o_); }
DictObj* Value::dict() const { return static_cast<DictObj*>(o_); }
RangeObj* Value::range() const { return static_cast<RangeObj*>(o_); }
SetObj* Value::set() const { return static_cast<SetObj*>(o_); }
ClassObj* Value::cls() const { return static_cast<ClassObj*>(o_); }
InstanceObj* Value::instance() const { return static_cast<InstanceObj*>(o_); }
const std::vector<Value>& Value::items() const {
  return kind_ == Kind::kList ? list()->items : tuple()->items;
}

absl::string_view Value::TypeName() const {
  switch (kind_) {
    case Kind::kNone: return "NoneType";
    case Kind::kBool: return "bool";
    case Kind::kInt: return "int";
    case Kind::kFloat: return "float";
    case Kind::kStr: return "str";
    case Kind::kList: return "list";
    case Kind::kTuple: return "tuple";
    case Kind::kDict: return "dict";
    case Kind::kRange: return "range";
    case Kind::kFunction: return "function";
    case Kind::kBuiltin: return "builtin_function_or_method";
    case Kind::kBoundMethod: return "method";
    case Kind::kModule: return "module";
    case Kind::kSkillHost: return "AirSimWrapper";
    case Kind::kSet: return "set";
    case Kind::kClass: return "type";
    case Kind::kInstance: return instance()->class_obj()->name;
    case Kind::kSuper: return "super";
    case Kind::kScope: return "scope";
  }
  return "object";
}

// ---- Object -----------------------------------------------------------------------------------

Object::Object(Kind kind) : kind_(kind) {
  if (g_current_heap != nullptr) g_current_heap->Link(this);
}

Object::~Object() {
  if (heap_ != nullptr) heap_->Unlink(this);
}

void Object::MakeImmortal() {
  immortal_ = true;
  if (heap_ != nullptr) heap_->Unlink(this);
}

void Object::Account(size_t bytes) {
  if (heap_ != nullptr) {
    heap_->bytes_ = heap_->bytes_ - accounted_ + bytes;
  }
  accounted_ = bytes;
}

StrObj::StrObj(std::string s) : Object(Kind::kStr), value(std::move(s)) {
  Account(sizeof(StrObj) + value.size());
}

ListObj::ListObj(std::vector<Value> v) : Object(Kind::kList), items(std::move(v)) {
  Account(sizeof(ListObj) + items.size() * sizeof(Value));
}
ListObj::~ListObj() { ReleaseValues(&items); }
void ListObj::ClearReferences() { ReleaseValues(&items); }

TupleObj::TupleObj(std::vector<Value> v) : Object(Kind::kTuple), items(std::move(v)) {
  Account(sizeof(TupleObj) + items.size() * sizeof(Value));
}
TupleObj::~TupleObj() { ReleaseValues(&items); }
void TupleObj::ClearReferences() { ReleaseValues(&items); }

int64_t RangeObj::Length() const {
  // Computed in unsigned arithmetic: stop - start can overflow int64.
  if (step > 0 && start < stop) {
    uint64_t span = static_cast<uint64_t>(stop) - static_cast<uint64_t>(start);
    uint64_t n = (span - 1) / static_cast<uint64_t>(step) + 1;
    return n > static_cast<uint64_t>(INT64_MAX) ? INT64_MAX : static_cast<int64_t>(n);
  }
  if (step < 0 && start > stop) {
    uint64_t span = static_cast<uint64_t>(start) - static_cast<uint64_t>(stop);
    uint64_t mag = step == INT64_MIN ? (uint64_t{1} << 63) : static_cast<uint64_t>(-step);
    uint64_t n = (span - 1) / mag + 1;
    return n > static_cast<uint64_t>(INT64_MAX) ? INT64_MAX : static_cast<int64_t>(n);
  }
  return 0;
}

// ---- dict -------------------------------------------------------------------------------------

size_t KeyHash::operator()(const Value& v) const {
  switch (v.kind()) {
    case Kind::kNone: return 0x9e3779b97f4a7c15ull;
    case Kind::kBool:
    case Kind::kInt: return absl::HashOf(v.int_value());
    case Kind::kFloat: {
      double d = v.float_value();
      if (std::isnan(d)) return 0x7ff8;
      if (d >= -9.2e18 && d <= 9.2e18 && d == std::floor(d)) {
        return absl::HashOf(static_cast<int64_t>(d));
      }
      return absl::HashOf(d);
    }
    case Kind::kStr: return absl::HashOf(v.str());
    case Kind::kTuple: {
      size_t h = 0x345678;
      for (const Value& item : v.items()) h = h * 1000003 ^ (*this)(item);
      return h;
    }
    default: return absl::HashOf(static_cast<const void*>(v.object()));
  }
}

bool KeyEq::operator()(const Value& a, const Value& b) const {
  if (a.is_number() && b.is_number()) {
    if (a.is_float() || b.is_float()) return a.ToDouble() == b.ToDouble();
    return a.int_value() == b.int_value();
  }
  if (a.kind() != b.kind()) return false;
  switch (a.kind()) {
    case Kind::kNone: return true;
    case Kind::kStr: return a.str() == b.str();
    case Kind::kTuple: {
      const auto& x = a.items();
      const auto& y = b.items();
      if (x.size() != y.size()) return false;
      for (size_t i = 0; i < x.size(); ++i) {
        if (!(*this)(x[i], y[i])) return false;
      }
      return true;
    }
    default: return a.object() == b.object();
  }
}

DictObj::~DictObj() { Clear(); }
void DictObj::ClearReferences() { Clear(); }

void DictObj::Clear() {
  index_.clear();
  std::vector<Value> flat;
  flat.reserve(entries.size() * 2);
  for (auto& [k, v] : entries) {
    flat.push_back(std::move(k));
    flat.push_back(std::move(v));
  }
  entries.clear();
  ReleaseValues(&flat);
  Account(sizeof(DictObj));
}

Value* DictObj::Find(const Value& key) {
  auto it = index_.find(key);
  return it == index_.end() ? nullptr : &entries[it->second].second;
}

void DictObj::Set(const Value& key, Value value) {
  auto [it, inserted] = index_.try_emplace(key, entries.size());
  if (inserted) {
    entries.emplace_back(key, std::move(value));
    Account(sizeof(DictObj) + entries.size() * (3 * sizeof(Value)));
  } else {
    entries[it->second].second = std::move(value);
  }
}

bool DictObj::Erase(const Value& key) {
  auto it = index_.find(key);
  if (it == index_.end()) return false;
  size_t pos = it->second;
  index_.erase(it);
  Value old_key = std::move(entries[pos].first);
  Value old_value = std::move(entries[pos].second);
  entries.erase(entries.begin() + static_cast<std::ptrdiff_t>(pos));
  if (pos != entries.size()) Reindex();
  Account(sizeof(DictObj) + entries.size() * (3 * sizeof(Value)));
  return true;
}

void DictObj::Reindex() {
  index_.clear();
  for (size_t i = 0; i < entries.size(); ++i) index_.emplace(entries[i].first, i);
}

// ---- hash ---------------------------------------------------------------------------------------

namespace {

constexpr uint64_t kHashModulus = (uint64_t{1} << 61) - 1;  // CPython's _PyHASH_MODULUS.
constexpr int kHashBits = 61;

int64_t NotMinusOne(int64_t h) { return h == -1 ? -2 : h; }

int64_t HashInt(int64_t x) {
  uint64_t magnitude = x < 0 ? uint64_t{0} - static_cast<uint64_t>(x) : static_cast<uint64_t>(x);
  int64_t h = static_cast<int64_t>(magnitude % kHashModulus);
  return NotMinusOne(x < 0 ? -h : h);
}

// _Py_HashDouble.
int64_t HashDouble(double v) {
  if (std::isinf(v)) return v > 0 ? 314159 : -314159;
  if (std::isnan(v)) return 0;  // CPython hashes NaN by identity.
  int e = 0;
  double m = std::frexp(v, &e);
  int sign = 1;
  if (m < 0) {
    sign = -1;
    m = -m;
  }
  uint64_t x = 0;
  while (m != 0) {
    x = ((x << 28) & kHashModulus) | x >> (kHashBits - 28);
    m *= 268435456.0;  // 2**28
    e -= 28;
    uint64_t y = static_cast<uint64_t>(m);
    m -= static_cast<double>(y);
    x += y;
    if (x >= kHashModulus) x -= kHashModulus;
  }
  e = e >= 0 ? e % kHashBits : kHashBits - 1 - ((-1 - e) % kHashBits);
  x = ((x << e) & kHashModulus) | x >> (kHashBits - e);
  x = x * static_cast<uint64_t>(static_cast<int64_t>(sign));
  return NotMinusOne(static_cast<int64_t>(x));
}

int64_t HashPointer(const void* p) {
  uint64_t y = reinterpret_cast<uintptr_t>(p);
  y = (y >> 4) | (y << 60);
  return NotMinusOne(static_cast<int64_t>(y));
}

}  // namespace

int64_t PyHash(const Value& v) {
  switch (v.kind()) {
    case Kind::kNone: return 0x5f3759df;  // CPython 3.11 hashes None by address.
    case Kind::kBool:
    case Kind::kInt: return HashInt(v.int_value());
    case Kind::kFloat: {
      double d = v.float_value();
      if (d >= -9.2e18 && d <= 9.2e18 && d == std::floor(d)) {
        return HashInt(static_cast<int64_t>(d));
      }
      return HashDouble(d);
    }
    case Kind::kStr: {
      uint64_t h = 1469598103934665603ull;  // FNV-1a.
      for (unsigned char c : v.str()) {
        h ^= c;
        h *= 1099511628211ull;
      }
      return NotMinusOne(static_cast<int64_t>(h));
    }
    case Kind::kTuple: {  // tuplehash (xxHash-based since 3.8).
      constexpr uint64_t kPrime1 = 11400714785074694791ull;
      constexpr uint64_t kPrime2 = 14029467366897019727ull;
      constexpr uint64_t kPrime5 = 2870177450012600261ull;
      uint64_t acc = kPrime5;
      for (const Value& item : v.items()) {
        uint64_t lane = static_cast<uint64_t>(PyHash(item));
        acc += lane * kPrime2;
        acc = (acc << 31) | (acc >> 33);
        acc *= kPrime1;
      }
      acc += v.items().size() ^ (kPrime5 ^ 3527539ull);
      if (acc == static_cast<uint64_t>(-1)) return 1546275796;
      return static_cast<int64_t>(acc);
    }
    default: return HashPointer(v.object());
  }
}

// ---- set (Objects/setobject.c) ----------------------------------------------------------------

namespace {
constexpr size_t kSetMinSize = 8;
constexpr size_t kLinearProbes = 9;
constexpr int kPerturbShift = 5;
}  // namespace

SetObj::SetObj() : Object(Kind::kSet), table_(kSetMinSize) { Reaccount(); }
SetObj::~SetObj() { Clear(); }
void SetObj::ClearReferences() { Clear(); }

void SetObj::Reaccount() { Account(sizeof(SetObj) + table_.size() * sizeof(Entry)); }

size_t SetObj::FindSlot(const Value& key, int64_t hash) const {
  const size_t mask = table_.size() - 1;
  size_t i = static_cast<size_t>(hash) & mask;
  size_t perturb = static_cast<size_t>(hash);
  KeyEq eq;
  while (true) {
    size_t probes = i + kLinearProbes <= mask ? kLinearProbes : 0;
    size_t j = i;
    while (true) {
      const Entry& e = table_[j];
      if (e.state == kEmpty) return table_.size();
      if (e.state == kActive && e.hash == hash && eq(e.key, key)) return j;
      if (probes-- == 0) break;
      ++j;
    }
    perturb >>= kPerturbShift;
    i = (i * 5 + 1 + perturb) & mask;
  }
}

bool SetObj::Contains(const Value& key, int64_t hash) const {
  return FindSlot(key, hash) != table_.size();
}

void SetObj::Add(const Value& key, int64_t hash) {
  const size_t mask = table_.size() - 1;
  size_t i = static_cast<size_t>(hash) & mask;
  size_t perturb = static_cast<size_t>(hash);
  size_t freeslot = table_.size();
  KeyEq eq;
  while (true) {
    size_t probes = i + kLinearProbes <= mask ? kLinearProbes : 0;
    size_t j = i;
    while (true) {
      Entry& e = table_[j];
      if (e.state == kEmpty) {
        if (freeslot != table_.size()) {
          Entry& f = table_[freeslot];
          f.key = key;
          f.hash = hash;
          f.state = kActive;
          ++used_;
          return;
        }
        e.key = key;
        e.hash = hash;
        e.state = kActive;
        ++fill_;
        ++used_;
        if (fill_ * 5 >= mask * 3) Resize(used_ > 50000 ? used_ * 2 : used_ * 4);
        return;
      }
      if (e.state == kActive) {
        if (e.hash == hash && eq(e.key, key)) return;
      } else if (freeslot == table_.size()) {
        freeslot = j;
      }
      if (probes-- == 0) break;
      ++j;
    }
    perturb >>= kPerturbShift;
    i = (i * 5 + 1 + perturb) & mask;
  }
}

void SetObj::InsertClean(Value key, int64_t hash) {
  const size_t mask = table_.size() - 1;
  size_t i = static_cast<size_t>(hash) & mask;
  size_t perturb = static_cast<size_t>(hash);
  while (true) {
    if (table_[i].state == kEmpty) break;
    bool found = false;
    if (i + kLinearProbes <= mask) {
      for (size_t j = 0; j < kLinearProbes; ++j) {
        if (table_[i + j + 1].state == kEmpty) {
          i = i + j + 1;
          found = true;
          break;
        }
      }
    }
    if (found) break;
    perturb >>= kPerturbShift;
    i = (i * 5 + 1 + perturb) & mask;
  }
  Entry& e = table_[i];
  e.key = std::move(key);
  e.hash = hash;
  e.state = kActive;
}

void SetObj::Resize(size_t min_used) {
  size_t new_size = kSetMinSize;
  while (new_size <= min_used) new_size <<= 1;
  std::vector<Entry> old(new_size);
  old.swap(table_);
  fill_ = used_;
  for (Entry& e : old) {
    if (e.state == kActive) InsertClean(std::move(e.key), e.hash);
  }
  Reaccount();
}

bool SetObj::Discard(const Value& key, int64_t hash) {
  size_t slot = FindSlot(key, hash);
  if (slot == table_.size()) return false;
  Entry& e = table_[slot];
  Value old = std::move(e.key);
  e.key = Value();
  e.hash = -1;
  e.state = kDummy;
  --used_;
  return true;
}

Value SetObj::Pop() {
  const size_t mask = table_.size() - 1;
  size_t i = finger_ & mask;
  while (table_[i].state != kActive) i = (i + 1) & mask;
  Entry& e = table_[i];
  Value key = std::move(e.key);
  e.key = Value();
  e.hash = -1;
  e.state = kDummy;
  --used_;
  finger_ = i + 1;
  return key;
}

void SetObj::Clear() {
  std::vector<Value> flat;
  flat.reserve(used_);
  for (Entry& e : table_) {
    if (e.state == kActive) flat.push_back(std::move(e.key));
  }
  table_.assign(kSetMinSize, Entry());
  fill_ = used_ = 0;
  ReleaseValues(&flat);
  Reaccount();
}

void SetObj::Merge(const SetObj& other) {
  if (&other == this || other.used_ == 0) return;
  if ((fill_ + other.used_) * 5 >= (table_.size() - 1) * 3) Resize((used_ + other.used_) * 2);
  if (fill_ == 0 && table_.size() == other.table_.size() && other.fill_ == other.used_) {
    for (size_t i = 0; i < table_.size(); ++i) {
      if (other.table_[i].state == kActive) table_[i] = other.table_[i];
    }
    fill_ = other.fill_;
    used_ = other.used_;
    return;
  }
  if (fill_ == 0) {
    fill_ = used_ = other.used_;
    for (const Entry& e : other.table_) {
      if (e.state == kActive) InsertClean(e.key, e.hash);
    }
    return;
  }
  for (const Entry& e : other.table_) {
    if (e.state == kActive) Add(e.key, e.hash);
  }
}

void SetObj::PrepareForDict(size_t n) {
  if ((fill_ + n) * 5 >= (table_.size() - 1) * 3) Resize((used_ + n) * 2);
}

void SetObj::CompactAfterRemovals() {
  if (fill_ - used_ <= (table_.size() - 1) / 4) return;
  Resize(used_ > 50000 ? used_ * 2 : used_ * 4);
}

void SetObj::SwapContents(SetObj* other) {
  table_.swap(other->table_);
  std::swap(fill_, other->fill_);
  std::swap(used_, other->used_);
  Reaccount();
  other->Reaccount();
}

std::vector<Value> SetObj::Keys() const {
  std::vector<Value> keys;
  keys.reserve(used_);
  for (const Entry& e : table_) {
    if (e.state == kActive) keys.push_back(e.key);
  }
  return keys;
}

// ---- classes and instances --------------------------------------------------------------------

namespace {
void ReleaseAttrs(absl::flat_hash_map<std::string, Value>* attrs) {
  std::vector<Value> flat;
  flat.reserve(attrs->size());
  for (auto& [name, v] : *attrs) flat.push_back(std::move(v));
  attrs->clear();
  ReleaseValues(&flat);
}
}  // namespace

ClassObj::ClassObj(std::string n, Value b) : Object(Kind::kClass), name(std::move(n)), base(std::move(b)) {
  Account(sizeof(ClassObj));
}
ClassObj::~ClassObj() { ClearReferences(); }
void ClassObj::ClearReferences() {
  ReleaseAttrs(&attrs);
  base = Value();
}

const Value* ClassObj::Lookup(const std::string& attr) const {
  for (const ClassObj* c = this; c != nullptr; c = c->base_class()) {
    auto it = c->attrs.find(attr);
    if (it != c->attrs.end()) return &it->second;
  }
  return nullptr;
}

bool ClassObj::IsSubclassOf(const ClassObj* other) const {
  for (const ClassObj* c = this; c != nullptr; c = c->base_class()) {
    if (c == other) return true;
  }
  return false;
}

InstanceObj::InstanceObj(Value c) : Object(Kind::kInstance), cls(std::move(c)) {
  Account(sizeof(InstanceObj));
}
InstanceObj::~InstanceObj() { ClearReferences(); }
void InstanceObj::ClearReferences() {
  ReleaseAttrs(&attrs);
  // The class stays: TypeName() of an instance may still be asked while a cycle is torn down.
}

void InstanceObj::SetAttr(const std::string& attr, Value value) {
  attrs[attr] = std::move(value);
  Account(sizeof(InstanceObj) + attrs.size() * (sizeof(Value) + 48));
}

// ---- Heap -------------------------------------------------------------------------------------

Heap::Activation::Activation(Heap* heap) : previous_(g_current_heap) { g_current_heap = heap; }
Heap::Activation::~Activation() { g_current_heap = previous_; }

Heap* Heap::Current() { return g_current_heap; }

void Heap::Link(Object* o) {
  o->heap_ = this;
  o->prev_ = nullptr;
  o->next_ = head_;
  if (head_ != nullptr) head_->prev_ = o;
  head_ = o;
  ++live_;
}

void Heap::Unlink(Object* o) {
  if (o->prev_ != nullptr) o->prev_->next_ = o->next_;
  if (o->next_ != nullptr) o->next_->prev_ = o->prev_;
  if (head_ == o) head_ = o->next_;
  bytes_ -= o->accounted_;
  o->heap_ = nullptr;
  o->prev_ = o->next_ = nullptr;
  --live_;
}

Heap::~Heap() {
  // Everything still alive is either garbage held by a cycle or (against the contract) held
  // outside the run. Hold a reference to each, drop what they reference, then release.
  Activation none(nullptr);
  std::vector<Value> survivors;
  survivors.reserve(live_);
  for (Object* o = head_; o != nullptr; o = o->next_) survivors.push_back(Value::FromObject(o));
  for (Value& v : survivors) v.object()->ClearReferences();
  for (Value& v : survivors) {
    Object* o = v.object();
    if (o->heap_ != nullptr) Unlink(o);
  }
  ReleaseValues(&survivors);
}

}  // namespace uavfarm::script
