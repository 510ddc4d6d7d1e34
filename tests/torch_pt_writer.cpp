#include "torch_pt_writer.h"

#include <zip.h>

#include <cstring>
#include <list>

#include "common/error.h"
#include "common/half.h"

namespace focustune::test {

namespace {

size_t type_bytes(PtType t) {
  switch (t) {
    case PtType::F16: return 2;
    case PtType::F32: return 4;
    case PtType::F64:
    case PtType::I64: return 8;
  }
  return 4;
}

const char* storage_global(PtType t) {
  switch (t) {
    case PtType::F16: return "HalfStorage";
    case PtType::F32: return "FloatStorage";
    case PtType::F64: return "DoubleStorage";
    case PtType::I64: return "LongStorage";
  }
  return "FloatStorage";
}

std::string encode(const std::vector<float>& values, PtType t) {
  std::string out(values.size() * type_bytes(t), '\0');
  char* p = out.data();
  for (float v : values) {
    switch (t) {
      case PtType::F16: {
        const uint16_t h = float_to_half(v);
        std::memcpy(p, &h, 2);
        break;
      }
      case PtType::F32: std::memcpy(p, &v, 4); break;
      case PtType::F64: {
        const double d = v;
        std::memcpy(p, &d, 8);
        break;
      }
      case PtType::I64: {
        const int64_t i = static_cast<int64_t>(v);
        std::memcpy(p, &i, 8);
        break;
      }
    }
    p += type_bytes(t);
  }
  return out;
}

const std::vector<float>& storage_values(const PtTensor& t) { return t.storage.empty() ? t.values : t.storage; }

// Storage key per tensor: shared keys map to one storage, numbered in order of first use.
std::vector<std::string> storage_keys(const std::vector<PtTensor>& tensors) {
  std::map<std::string, std::string> shared;
  std::vector<std::string> keys;
  size_t next = 0;
  for (const auto& t : tensors) {
    if (!t.storage_key.empty()) {
      auto it = shared.find(t.storage_key);
      if (it == shared.end()) it = shared.emplace(t.storage_key, std::to_string(next++)).first;
      keys.push_back(it->second);
    } else {
      keys.push_back(std::to_string(next++));
    }
  }
  return keys;
}

class PickleWriter {
 public:
  void op(char c) { out_ += c; }
  void global(const std::string& module, const std::string& name) { out_ += "c" + module + "\n" + name + "\n"; }
  void str(const std::string& s) {
    op('X');
    u32(static_cast<uint32_t>(s.size()));
    out_ += s;
  }
  void integer(int64_t v) {
    if (v >= 0 && v < 256) {
      op('K');
      out_ += static_cast<char>(v);
    } else if (v >= 0 && v < 65536) {
      op('M');
      out_ += static_cast<char>(v & 0xff);
      out_ += static_cast<char>(v >> 8);
    } else if (v >= INT32_MIN && v <= INT32_MAX) {
      op('J');
      u32(static_cast<uint32_t>(static_cast<int32_t>(v)));
    } else {  // LONG1 with 8 bytes: enough for any storage size
      op('\x8a');
      out_ += '\x08';
      for (int k = 0; k < 8; ++k) out_ += static_cast<char>((static_cast<uint64_t>(v) >> (8 * k)) & 0xff);
    }
  }
  void int_tuple(const std::vector<int64_t>& v) {
    op('(');
    for (int64_t x : v) integer(x);
    op('t');
  }
  void empty_ordered_dict() {
    global("collections", "OrderedDict");
    op(')');
    op('R');
  }
  const std::string& bytes() const { return out_; }

 private:
  void u32(uint32_t v) {
    for (int k = 0; k < 4; ++k) out_ += static_cast<char>((v >> (8 * k)) & 0xff);
  }
  std::string out_;
};

}  // namespace

std::vector<int64_t> contiguous_strides(const std::vector<int64_t>& shape) {
  std::vector<int64_t> s(shape.size(), 1);
  for (size_t d = shape.size(); d-- > 1;) s[d - 1] = s[d] * shape[d];
  return s;
}

std::string state_dict_pickle(const std::vector<PtTensor>& tensors) {
  const std::vector<std::string> keys = storage_keys(tensors);
  PickleWriter w;
  w.op('\x80');
  w.op('\x02');  // PROTO 2, as torch.save
  w.empty_ordered_dict();
  w.op('(');
  for (size_t i = 0; i < tensors.size(); ++i) {
    const PtTensor& t = tensors[i];
    w.str(t.name);
    w.global("torch._utils", "_rebuild_tensor_v2");
    w.op('(');
    // persistent id ('storage', torch.<Type>Storage, key, 'cpu', numel)
    w.op('(');
    w.str("storage");
    w.global("torch", storage_global(t.type));
    w.str(keys[i]);
    w.str("cpu");
    w.integer(static_cast<int64_t>(storage_values(t).size()));
    w.op('t');
    w.op('Q');
    w.integer(t.storage.empty() ? 0 : t.storage_offset);
    w.int_tuple(t.shape);
    w.int_tuple(t.storage.empty() || t.strides.empty() ? contiguous_strides(t.shape) : t.strides);
    w.op('\x89');  // requires_grad False
    w.empty_ordered_dict();  // backward hooks
    w.op('t');
    w.op('R');
  }
  w.op('u');
  w.op('.');
  return w.bytes();
}

std::map<std::string, std::string> state_dict_storages(const std::vector<PtTensor>& tensors) {
  const std::vector<std::string> keys = storage_keys(tensors);
  std::map<std::string, std::string> out;
  for (size_t i = 0; i < tensors.size(); ++i)
    if (!out.count(keys[i])) out[keys[i]] = encode(storage_values(tensors[i]), tensors[i].type);
  return out;
}

void write_pt_archive(const std::string& path, const std::string& prefix, const std::string& pickle,
                      const std::map<std::string, std::string>& storages, bool with_version) {
  int code = 0;
  zip_t* zip = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
  if (!zip) fail(ErrorCode::Io, path + ": cannot create the zip archive (libzip error " + std::to_string(code) + ")");
  std::list<std::string> keep;  // libzip reads the buffers only at zip_close
  const auto add = [&](const std::string& name, const std::string& bytes) {
    keep.push_back(bytes);
    zip_source_t* src = zip_source_buffer(zip, keep.back().data(), keep.back().size(), 0);
    const zip_int64_t index = src ? zip_file_add(zip, (prefix + "/" + name).c_str(), src, ZIP_FL_ENC_UTF_8) : -1;
    if (index < 0) {
      if (src) zip_source_free(src);
      const std::string why = zip_strerror(zip);
      zip_discard(zip);
      fail(ErrorCode::Io, path + ": cannot add " + name + ": " + why);
    }
    zip_set_file_compression(zip, static_cast<zip_uint64_t>(index), ZIP_CM_STORE, 0);
  };
  add("data.pkl", pickle);  // first: torch takes the archive's folder name from the first record
  if (with_version) add("byteorder", "little");
  for (const auto& [key, bytes] : storages) add("data/" + key, bytes);
  if (with_version) add("version", "3\n");
  if (zip_close(zip) != 0) {
    const std::string why = zip_strerror(zip);
    zip_discard(zip);
    fail(ErrorCode::Io, path + ": cannot write the zip archive: " + why);
  }
}

void write_torch_pt(const std::string& path, const std::vector<PtTensor>& tensors, const std::string& prefix) {
  write_pt_archive(path, prefix, state_dict_pickle(tensors), state_dict_storages(tensors));
}

}  // namespace focustune::test
