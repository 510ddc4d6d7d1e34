#include "io/torch_state_dict.h"

#include <zip.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>
#include <memory>
#include <sys/stat.h>
#include <unordered_map>

#include "common/half.h"

namespace focustune::io {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "storages are read as little-endian bytes in place");

const storage::TensorFile* StateDict::find(const std::string& name) const {
  for (const auto& t : tensors)
    if (t.name == name) return &t;
  return nullptr;
}

const storage::TensorFile& StateDict::at(const std::string& name) const {
  const storage::TensorFile* t = find(name);
  if (!t) fail(ErrorCode::Format, path + ": no tensor named '" + name + "'");
  return *t;
}

namespace {

// ---- the zip archive ----

class ZipArchive {
 public:
  explicit ZipArchive(const std::string& path) : path_(path) {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) fail(ErrorCode::Io, path + ": cannot open: " + std::strerror(errno));
    int code = 0;
    zip_ = zip_open(path.c_str(), ZIP_RDONLY, &code);
    if (!zip_) {
      zip_error_t err;
      zip_error_init_with_code(&err, code);
      const std::string why = zip_error_strerror(&err);
      zip_error_fini(&err);
      const bool io = code == ZIP_ER_OPEN || code == ZIP_ER_READ || code == ZIP_ER_SEEK || code == ZIP_ER_NOENT ||
                      code == ZIP_ER_MEMORY;
      fail(io ? ErrorCode::Io : ErrorCode::Format,
           path + ": not a readable PyTorch zip archive (" + why +
               "); torch.save writes zip files since PyTorch 1.6, older pickle-only files are not supported");
    }
  }
  ~ZipArchive() {
    if (zip_) zip_discard(zip_);
  }
  ZipArchive(const ZipArchive&) = delete;
  ZipArchive& operator=(const ZipArchive&) = delete;

  std::vector<std::string> names() const {
    std::vector<std::string> out;
    const zip_int64_t n = zip_get_num_entries(zip_, 0);
    for (zip_int64_t i = 0; i < n; ++i) {
      const char* name = zip_get_name(zip_, static_cast<zip_uint64_t>(i), 0);
      if (name) out.emplace_back(name);
    }
    return out;
  }

  bool has(const std::string& name) const { return zip_name_locate(zip_, name.c_str(), 0) >= 0; }

  // The whole record; reading to its end makes libzip check the CRC.
  std::string read(const std::string& name) const {
    const zip_int64_t index = zip_name_locate(zip_, name.c_str(), 0);
    if (index < 0) fail(ErrorCode::Format, path_ + ": the archive has no record '" + name + "'");
    zip_stat_t st;
    zip_stat_init(&st);
    if (zip_stat_index(zip_, static_cast<zip_uint64_t>(index), 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE))
      fail(ErrorCode::Format, path_ + ": cannot read the size of record '" + name + "': " + zip_strerror(zip_));
    zip_file_t* f = zip_fopen_index(zip_, static_cast<zip_uint64_t>(index), 0);
    if (!f) fail(ErrorCode::Format, path_ + ": cannot open record '" + name + "': " + zip_strerror(zip_));
    // The recorded size is the file's claim, not a promise: a damaged or hostile directory may
    // say gigabytes for a record of a few bytes. So memory grows with the data libzip actually
    // delivers, in bounded chunks, and the claim is checked against it at the end.
    constexpr zip_uint64_t kChunk = zip_uint64_t(1) << 20;
    std::string bytes;
    std::string error;
    for (;;) {
      const size_t got = bytes.size();
      // Up to the recorded size, then one byte more to catch a record longer than recorded.
      const size_t want = static_cast<size_t>(got < st.size ? std::min<zip_uint64_t>(st.size - got, kChunk) : 1);
      bytes.resize(got + want);
      const zip_int64_t n = zip_fread(f, &bytes[got], want);
      bytes.resize(got + static_cast<size_t>(std::max<zip_int64_t>(n, 0)));
      if (n < 0) {
        error = zip_file_strerror(f);
        break;
      }
      if (n == 0) break;
      if (bytes.size() > st.size) {
        error = "more data than its recorded size " + std::to_string(st.size);
        break;
      }
    }
    zip_fclose(f);
    if (error.empty() && bytes.size() != st.size)
      error = "ends after " + std::to_string(bytes.size()) + " of its recorded " + std::to_string(st.size) + " bytes";
    if (!error.empty()) fail(ErrorCode::Format, path_ + ": record '" + name + "' is corrupt (" + error + ")");
    return bytes;
  }

 private:
  std::string path_;
  zip_t* zip_ = nullptr;
};

// ---- pickle values ----

struct Storage {
  storage::StoredType type = storage::StoredType::F32;
  size_t element_bytes = 4;
  int64_t numel = 0;
  std::shared_ptr<const std::string> bytes;
};

struct Value;
using ValuePtr = std::shared_ptr<Value>;

struct Value {
  enum class Kind { None, Bool, Int, Float, String, Tuple, List, Dict, Global, Storage, Tensor };
  Kind kind = Kind::None;
  int64_t i = 0;
  double f = 0.0;
  std::string s;  // String; Global: "module.name"
  std::vector<ValuePtr> items;  // Tuple, List
  std::vector<std::pair<ValuePtr, ValuePtr>> entries;  // Dict, in insertion order
  Storage storage;
  std::shared_ptr<storage::TensorFile> tensor;
};

const char* kind_name(Value::Kind k) {
  switch (k) {
    case Value::Kind::None: return "None";
    case Value::Kind::Bool: return "bool";
    case Value::Kind::Int: return "int";
    case Value::Kind::Float: return "float";
    case Value::Kind::String: return "str";
    case Value::Kind::Tuple: return "tuple";
    case Value::Kind::List: return "list";
    case Value::Kind::Dict: return "dict";
    case Value::Kind::Global: return "global";
    case Value::Kind::Storage: return "storage";
    case Value::Kind::Tensor: return "tensor";
  }
  return "?";
}

ValuePtr new_value(Value::Kind k) {
  auto v = std::make_shared<Value>();
  v->kind = k;
  return v;
}

struct StorageKind {
  storage::StoredType type;
  size_t bytes;
};

// The globals a state_dict needs; anything else is refused before it could mean anything.
const std::map<std::string, StorageKind>& storage_globals() {
  static const std::map<std::string, StorageKind> m = {
      {"torch.FloatStorage", {storage::StoredType::F32, 4}},  {"torch.HalfStorage", {storage::StoredType::F16, 2}},
      {"torch.BFloat16Storage", {storage::StoredType::BF16, 2}}, {"torch.DoubleStorage", {storage::StoredType::F64, 8}},
      {"torch.LongStorage", {storage::StoredType::I64, 8}},   {"torch.IntStorage", {storage::StoredType::I32, 4}},
  };
  return m;
}
const char* const kOrderedDict = "collections.OrderedDict";
const char* const kRebuildTensor = "torch._utils._rebuild_tensor_v2";
const char* const kRebuildParameter = "torch._utils._rebuild_parameter";

float element(const Storage& s, int64_t index, int64_t* exact) {
  const char* p = s.bytes->data() + static_cast<size_t>(index) * s.element_bytes;
  switch (s.type) {
    case storage::StoredType::F32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case storage::StoredType::F16: {
      uint16_t h;
      std::memcpy(&h, p, 2);
      return half_to_float(h);
    }
    case storage::StoredType::BF16: {
      uint16_t h;
      std::memcpy(&h, p, 2);
      const uint32_t x = static_cast<uint32_t>(h) << 16;
      float v;
      std::memcpy(&v, &x, 4);
      return v;
    }
    case storage::StoredType::F64: {
      double v;
      std::memcpy(&v, p, 8);
      return static_cast<float>(v);
    }
    case storage::StoredType::I64: {
      std::memcpy(exact, p, 8);
      return static_cast<float>(*exact);
    }
    case storage::StoredType::I32: {
      int32_t v;
      std::memcpy(&v, p, 4);
      *exact = v;
      return static_cast<float>(v);
    }
    case storage::StoredType::Other: break;
  }
  return 0.0f;
}

// ---- the unpickler ----

class Unpickler {
 public:
  Unpickler(const ZipArchive& zip, const std::string& path, const std::string& prefix, const std::string& pickle)
      : zip_(zip), path_(path), prefix_(prefix), data_(pickle) {}
  Unpickler(const Unpickler&) = delete;
  Unpickler& operator=(const Unpickler&) = delete;
  // A pickle can put a container into itself (memo + SETITEM/APPEND), which shared_ptr cannot
  // free: every container made is emptied here, after the caller is done with the result.
  ~Unpickler() {
    for (const ValuePtr& c : containers_) {
      c->items.clear();
      c->entries.clear();
    }
  }

  ValuePtr run() {  // valid while the Unpickler lives
    for (;;) {
      op_pos_ = pos_;
      op_ = u8();
      if (op_ == '.') break;  // STOP
      step();
    }
    if (stack_.size() != 1) bad("the pickle ends with " + std::to_string(stack_.size()) + " values on the stack, expected 1");
    return stack_.back();
  }

 private:
  ValuePtr make(Value::Kind k) {
    ValuePtr v = new_value(k);
    if (k == Value::Kind::Tuple || k == Value::Kind::List || k == Value::Kind::Dict) containers_.push_back(v);
    return v;
  }
  [[noreturn]] void bad(const std::string& msg) const {
    fail(ErrorCode::Format, path_ + ": " + prefix_ + "data.pkl byte " + std::to_string(op_pos_) + ": " + msg);
  }
  std::string op_text() const {
    char buf[32];
    if (op_ >= 0x20 && op_ < 0x7f)
      std::snprintf(buf, sizeof(buf), "opcode 0x%02x ('%c')", op_, op_);
    else
      std::snprintf(buf, sizeof(buf), "opcode 0x%02x", op_);
    return buf;
  }

  // ---- reading the stream ----
  const char* take(size_t n) {
    if (n > data_.size() - pos_) bad("the pickle ends inside " + op_text() + " (truncated or corrupt)");
    const char* p = data_.data() + pos_;
    pos_ += n;
    return p;
  }
  uint8_t u8() { return static_cast<uint8_t>(*take(1)); }
  template <typename T>
  T little() {
    T v;
    std::memcpy(&v, take(sizeof(T)), sizeof(T));
    return v;
  }
  std::string line() {
    const size_t end = data_.find('\n', pos_);
    if (end == std::string::npos) bad("the pickle ends inside " + op_text() + " (no newline)");
    std::string s = data_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return s;
  }
  std::string counted(uint64_t n) {
    if (n > data_.size()) bad("string length " + std::to_string(n) + " exceeds the pickle");
    return std::string(take(static_cast<size_t>(n)), static_cast<size_t>(n));
  }

  // ---- the stack ----
  void push(ValuePtr v) { stack_.push_back(std::move(v)); }
  ValuePtr pop() {
    if (stack_.empty() || (!marks_.empty() && stack_.size() == marks_.back()))
      bad("stack underflow at " + op_text() + " (corrupt pickle)");
    ValuePtr v = std::move(stack_.back());
    stack_.pop_back();
    return v;
  }
  ValuePtr& top() {
    if (stack_.empty() || (!marks_.empty() && stack_.size() == marks_.back()))
      bad("stack underflow at " + op_text() + " (corrupt pickle)");
    return stack_.back();
  }
  std::vector<ValuePtr> pop_to_mark() {
    if (marks_.empty()) bad(op_text() + " without a MARK (corrupt pickle)");
    const size_t mark = marks_.back();
    marks_.pop_back();
    std::vector<ValuePtr> items(stack_.begin() + static_cast<std::ptrdiff_t>(mark), stack_.end());
    stack_.resize(mark);
    return items;
  }
  ValuePtr tuple(std::vector<ValuePtr> items) {
    ValuePtr t = make(Value::Kind::Tuple);
    t->items = std::move(items);
    return t;
  }
  ValuePtr integer(int64_t x) {
    ValuePtr v = make(Value::Kind::Int);
    v->i = x;
    return v;
  }
  ValuePtr string(std::string s) {
    ValuePtr v = make(Value::Kind::String);
    v->s = std::move(s);
    return v;
  }
  void memo_put(uint64_t index) { memo_[index] = top(); }
  void memo_get(uint64_t index) {
    auto it = memo_.find(index);
    if (it == memo_.end()) bad("memo entry " + std::to_string(index) + " read before it was written (corrupt pickle)");
    push(it->second);
  }

  void set_item(Value& dict, ValuePtr key, ValuePtr value) {
    if (dict.kind != Value::Kind::Dict) bad("SETITEM on a " + std::string(kind_name(dict.kind)) + ", expected a dict");
    if (key->kind == Value::Kind::String)
      for (auto& e : dict.entries)
        if (e.first->kind == Value::Kind::String && e.first->s == key->s) {
          e.second = std::move(value);
          return;
        }
    dict.entries.emplace_back(std::move(key), std::move(value));
  }

  void global(const std::string& module, const std::string& name) {
    const std::string full = module + "." + name;
    if (full != kOrderedDict && full != kRebuildTensor && full != kRebuildParameter && !storage_globals().count(full))
      bad("global '" + full + "' is not allowed in a state_dict (only OrderedDict, tensors and their storages)");
    ValuePtr g = make(Value::Kind::Global);
    g->s = full;
    push(g);
  }

  // ---- the objects torch puts in a state_dict ----

  // ('storage', storage_type, key, location, numel)
  ValuePtr persistent_load(const ValuePtr& pid) {
    const auto& it = pid->items;
    if (pid->kind != Value::Kind::Tuple || it.size() != 5 || it[0]->kind != Value::Kind::String || it[0]->s != "storage" ||
        it[1]->kind != Value::Kind::Global || it[2]->kind != Value::Kind::String || it[4]->kind != Value::Kind::Int)
      bad("persistent id is not ('storage', type, key, location, numel)");
    auto kind = storage_globals().find(it[1]->s);
    if (kind == storage_globals().end()) bad("persistent id names '" + it[1]->s + "', not a storage type");
    const std::string key = it[2]->s;
    const int64_t numel = it[4]->i;
    if (numel < 0) bad("storage '" + key + "' has a negative size");
    auto& bytes = storages_[key];
    if (!bytes) bytes = std::make_shared<const std::string>(zip_.read(prefix_ + "data/" + key));
    const size_t need = static_cast<size_t>(numel) * kind->second.bytes;
    // Checked by division too: the product wraps around for an absurd numel.
    if (bytes->size() != need || bytes->size() / kind->second.bytes != static_cast<size_t>(numel))
      bad("storage '" + key + "' holds " + std::to_string(bytes->size()) + " bytes, its " + std::to_string(numel) + " " +
          storage::stored_type_name(kind->second.type) + " elements need " + std::to_string(numel) + " x " +
          std::to_string(kind->second.bytes));
    ValuePtr v = make(Value::Kind::Storage);
    v->storage = Storage{kind->second.type, kind->second.bytes, numel, bytes};
    return v;
  }

  std::vector<int64_t> int_tuple(const ValuePtr& v, const char* what) {
    if (v->kind != Value::Kind::Tuple) bad(std::string("tensor ") + what + " is a " + kind_name(v->kind) + ", expected a tuple");
    std::vector<int64_t> out;
    for (const auto& e : v->items) {
      if (e->kind != Value::Kind::Int) bad(std::string("tensor ") + what + " holds a " + kind_name(e->kind));
      out.push_back(e->i);
    }
    return out;
  }

  // _rebuild_tensor_v2(storage, storage_offset, size, stride, requires_grad, backward_hooks[, metadata])
  ValuePtr rebuild_tensor(const std::vector<ValuePtr>& args) {
    if (args.size() < 6 || args.size() > 7 || args[0]->kind != Value::Kind::Storage || args[1]->kind != Value::Kind::Int)
      bad("_rebuild_tensor_v2 expects (storage, offset, size, stride, requires_grad, hooks), got " +
          std::to_string(args.size()) + " arguments");
    const Storage& st = args[0]->storage;
    const int64_t offset = args[1]->i;
    const std::vector<int64_t> size = int_tuple(args[2], "size");
    const std::vector<int64_t> stride = int_tuple(args[3], "stride");
    if (size.size() != stride.size()) bad("tensor size and stride have different ranks");
    auto t = std::make_shared<storage::TensorFile>();
    t->shape = size;
    t->dtype = st.type;
    const int64_t numel = storage::checked_numel(size, path_ + ": tensor");
    // Only a broadcast view (stride 0) has more elements than its storage; the cap keeps a corrupt
    // size from turning into a huge allocation.
    if (numel > (int64_t{1} << 31)) bad("tensor of " + std::to_string(numel) + " elements is too large");
    if (numel > 0) {
      // The furthest element the view touches must lie inside the storage.
      if (offset < 0 || offset >= st.numel)
        bad("tensor storage offset " + std::to_string(offset) + " is outside its storage of " + std::to_string(st.numel));
      int64_t last = offset;
      for (size_t d = 0; d < size.size(); ++d) {
        if (stride[d] < 0) bad("negative strides are not supported");
        if (size[d] > 1 && stride[d] > st.numel) bad("tensor stride " + storage::shape_string(stride) + " leaves its storage");
        last += (size[d] - 1) * stride[d];
      }
      if (last >= st.numel)
        bad("tensor view (offset " + std::to_string(offset) + ", size " + storage::shape_string(size) + ", stride " +
            storage::shape_string(stride) + ") reaches element " + std::to_string(last) + " of a storage of " +
            std::to_string(st.numel));
    }
    t->data.resize(static_cast<size_t>(numel));
    if (storage::is_integer_type(st.type)) t->int_data.resize(static_cast<size_t>(numel));
    // Odometer over the index in C order: works for any strides, contiguous or not.
    std::vector<int64_t> idx(size.size(), 0);
    int64_t src = offset;
    for (int64_t n = 0; n < numel; ++n) {
      int64_t exact = 0;
      t->data[static_cast<size_t>(n)] = element(st, src, &exact);
      if (!t->int_data.empty()) t->int_data[static_cast<size_t>(n)] = exact;
      for (size_t d = size.size(); d-- > 0;) {
        src += stride[d];
        if (++idx[d] < size[d]) break;
        src -= stride[d] * size[d];
        idx[d] = 0;
      }
    }
    ValuePtr v = make(Value::Kind::Tensor);
    v->tensor = std::move(t);
    return v;
  }

  ValuePtr reduce(const ValuePtr& callable, const ValuePtr& args) {
    if (callable->kind != Value::Kind::Global || args->kind != Value::Kind::Tuple)
      bad("REDUCE of a " + std::string(kind_name(callable->kind)) + " with " + kind_name(args->kind) + " arguments");
    if (callable->s == kOrderedDict) {
      if (!args->items.empty()) bad("OrderedDict called with arguments");
      return make(Value::Kind::Dict);
    }
    if (callable->s == kRebuildTensor) return rebuild_tensor(args->items);
    if (callable->s == kRebuildParameter) {  // (tensor, requires_grad, hooks): a Parameter is its tensor
      if (args->items.size() != 3 || args->items[0]->kind != Value::Kind::Tensor) bad("malformed _rebuild_parameter");
      return args->items[0];
    }
    bad("'" + callable->s + "' cannot be called");
  }

  void step() {
    switch (op_) {
      case 0x80: {  // PROTO
        const int proto = u8();
        if (proto < 2 || proto > 5) bad("pickle protocol " + std::to_string(proto) + " is not supported");
        break;
      }
      case 0x95: take(8); break;  // FRAME: a length hint
      case 'c': {  // GLOBAL
        const std::string module = line();
        global(module, line());
        break;
      }
      case 0x93: {  // STACK_GLOBAL
        ValuePtr name = pop(), module = pop();
        if (name->kind != Value::Kind::String || module->kind != Value::Kind::String) bad("STACK_GLOBAL of non-strings");
        global(module->s, name->s);
        break;
      }
      case 'Q': push(persistent_load(pop())); break;  // BINPERSID
      case 'R': {  // REDUCE
        ValuePtr args = pop();
        ValuePtr callable = pop();
        push(reduce(callable, args));
        break;
      }
      case 'b': {  // BUILD: only OrderedDict's _metadata (per-module versions), which we do not need
        pop();
        if (top()->kind != Value::Kind::Dict) bad("BUILD on a " + std::string(kind_name(top()->kind)));
        break;
      }
      case '(': marks_.push_back(stack_.size()); break;  // MARK
      case ')': push(tuple({})); break;
      case 't': push(tuple(pop_to_mark())); break;
      case 0x85: push(tuple({pop()})); break;
      case 0x86: {
        ValuePtr b = pop(), a = pop();
        push(tuple({a, b}));
        break;
      }
      case 0x87: {
        ValuePtr c = pop(), b = pop(), a = pop();
        push(tuple({a, b, c}));
        break;
      }
      case ']': push(make(Value::Kind::List)); break;  // EMPTY_LIST
      case 'a': {  // APPEND
        ValuePtr v = pop();
        if (top()->kind != Value::Kind::List) bad("APPEND to a " + std::string(kind_name(top()->kind)));
        top()->items.push_back(v);
        break;
      }
      case 'e': {  // APPENDS
        std::vector<ValuePtr> items = pop_to_mark();
        if (top()->kind != Value::Kind::List) bad("APPENDS to a " + std::string(kind_name(top()->kind)));
        for (auto& v : items) top()->items.push_back(v);
        break;
      }
      case '}': push(make(Value::Kind::Dict)); break;  // EMPTY_DICT
      case 's': {  // SETITEM
        ValuePtr value = pop(), key = pop();
        set_item(*top(), key, value);
        break;
      }
      case 'u': {  // SETITEMS
        std::vector<ValuePtr> items = pop_to_mark();
        if (items.size() % 2) bad("SETITEMS with an odd number of values");
        ValuePtr& dict = top();
        for (size_t k = 0; k < items.size(); k += 2) set_item(*dict, items[k], items[k + 1]);
        break;
      }
      case 'q': memo_put(u8()); break;                     // BINPUT
      case 'r': memo_put(little<uint32_t>()); break;       // LONG_BINPUT
      case 0x94: memo_put(memo_.size()); break;            // MEMOIZE
      case 'h': memo_get(u8()); break;                     // BINGET
      case 'j': memo_get(little<uint32_t>()); break;       // LONG_BINGET
      case 'K': push(integer(u8())); break;                // BININT1
      case 'M': push(integer(little<uint16_t>())); break;  // BININT2
      case 'J': push(integer(little<int32_t>())); break;   // BININT
      case 0x8a: {                                         // LONG1: little-endian two's complement
        const int n = u8();
        if (n > 8) bad("integer of " + std::to_string(n) + " bytes is too large");
        uint64_t x = 0;
        const char* p = take(static_cast<size_t>(n));
        for (int k = 0; k < n; ++k) x |= static_cast<uint64_t>(static_cast<uint8_t>(p[k])) << (8 * k);
        if (n > 0 && n < 8 && (static_cast<uint8_t>(p[n - 1]) & 0x80)) x |= ~uint64_t{0} << (8 * n);  // sign-extend
        push(integer(static_cast<int64_t>(x)));
        break;
      }
      case 'G': {  // BINFLOAT: big-endian
        uint64_t bits = 0;
        const char* p = take(8);
        for (int k = 0; k < 8; ++k) bits = (bits << 8) | static_cast<uint8_t>(p[k]);
        ValuePtr v = make(Value::Kind::Float);
        std::memcpy(&v->f, &bits, 8);
        push(v);
        break;
      }
      case 'X': push(string(counted(little<uint32_t>()))); break;  // BINUNICODE
      case 0x8c: push(string(counted(u8()))); break;               // SHORT_BINUNICODE
      case 0x8d: push(string(counted(little<uint64_t>()))); break; // BINUNICODE8
      case 'U': push(string(counted(u8()))); break;                // SHORT_BINSTRING
      case 'T': push(string(counted(little<uint32_t>()))); break;  // BINSTRING
      case 'N': push(make(Value::Kind::None)); break;
      case 0x88:
      case 0x89: {  // NEWTRUE, NEWFALSE
        ValuePtr v = make(Value::Kind::Bool);
        v->i = op_ == 0x88;
        push(v);
        break;
      }
      case '0': pop(); break;  // POP
      default: bad(op_text() + " is not supported in a state_dict (corrupt file, or not written by torch.save?)");
    }
  }

  const ZipArchive& zip_;
  const std::string& path_;
  const std::string prefix_;
  const std::string& data_;
  size_t pos_ = 0, op_pos_ = 0;
  uint8_t op_ = 0;
  std::vector<ValuePtr> stack_;
  std::vector<size_t> marks_;
  std::unordered_map<uint64_t, ValuePtr> memo_;
  std::map<std::string, std::shared_ptr<const std::string>> storages_;
  std::vector<ValuePtr> containers_;  // every tuple, list and dict made, to break cycles at the end
};

// torch.save puts every record under one top-level folder (the file's stem, or "archive").
std::string archive_prefix(const ZipArchive& zip, const std::string& path) {
  std::string prefix;
  for (const std::string& name : zip.names()) {
    const size_t slash = name.find('/');
    if (slash == std::string::npos || name.compare(slash, std::string::npos, "/data.pkl") != 0) continue;
    if (!prefix.empty()) fail(ErrorCode::Format, path + ": the archive holds several data.pkl records");
    prefix = name.substr(0, slash + 1);
  }
  if (prefix.empty()) fail(ErrorCode::Format, path + ": the zip archive has no <folder>/data.pkl: not a torch.save file");
  return prefix;
}

}  // namespace

StateDict read_torch_state_dict(const std::string& path) {
  ZipArchive zip(path);
  const std::string prefix = archive_prefix(zip, path);
  if (zip.has(prefix + "byteorder")) {
    std::string order = zip.read(prefix + "byteorder");
    while (!order.empty() && (order.back() == '\n' || order.back() == '\r')) order.pop_back();
    if (order != "little")
      fail(ErrorCode::Format, path + ": storages are stored '" + order + "'-endian; only little-endian is supported");
  }
  const std::string pickle = zip.read(prefix + "data.pkl");
  Unpickler unpickler(zip, path, prefix, pickle);
  const ValuePtr root = unpickler.run();
  if (root->kind != Value::Kind::Dict)
    fail(ErrorCode::Format, path + ": holds a " + std::string(kind_name(root->kind)) + ", expected a state_dict (a dict of tensors)");

  StateDict dict;
  dict.path = path;
  for (const auto& [key, value] : root->entries) {
    if (key->kind != Value::Kind::String)
      fail(ErrorCode::Format, path + ": a state_dict key is a " + std::string(kind_name(key->kind)) + ", expected a string");
    if (value->kind != Value::Kind::Tensor)
      fail(ErrorCode::Format, path + ": entry '" + key->s + "' is a " + kind_name(value->kind) + ", expected a tensor");
    storage::TensorFile t = *value->tensor;
    t.name = key->s;
    dict.tensors.push_back(std::move(t));
  }
  return dict;
}

// ---- checking names and shapes ----

std::string state_dict_mismatch(const StateDict& dict, const std::vector<ExpectedTensor>& expected) {
  std::string missing, extra, shapes;
  const auto add = [](std::string& list, const std::string& item) { list += (list.empty() ? "" : ", ") + item; };
  for (const auto& e : expected) {
    const storage::TensorFile* t = dict.find(e.name);
    if (!t)
      add(missing, e.name);
    else if (t->shape != e.shape)
      add(shapes, e.name + " is " + t->shape_str() + ", expected " + storage::shape_string(e.shape));
  }
  for (const auto& t : dict.tensors) {
    bool known = false;
    for (const auto& e : expected) known = known || e.name == t.name;
    if (!known) add(extra, t.name + " " + t.shape_str());
  }
  std::string out;
  if (!missing.empty()) out += "missing " + missing;
  if (!extra.empty()) out += (out.empty() ? "" : "; ") + std::string("unexpected ") + extra;
  if (!shapes.empty()) out += (out.empty() ? "" : "; ") + std::string("wrong shape: ") + shapes;
  return out;
}

void require_state_dict(const StateDict& dict, const std::vector<ExpectedTensor>& expected, const std::string& what) {
  const std::string mismatch = state_dict_mismatch(dict, expected);
  if (!mismatch.empty()) fail(ErrorCode::Format, dict.path + ": not " + what + ": " + mismatch);
}

}  // namespace focustune::io
