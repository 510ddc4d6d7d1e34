#include "storage/npy.h"

#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

#include "common/error.h"
#include "storage/atomic_file.h"
#include "storage/tensor_file.h"

namespace focustune::storage {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "'<f4' data is written from memory as is");

namespace {

const char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicLen = 6;
constexpr size_t kAlign = 64;  // numpy's ARRAY_ALIGN
// numpy reserves room for the first dimension to grow to this many digits (GROWTH_AXIS_MAX_DIGITS).
constexpr size_t kGrowthDigits = 21;

std::string shape_tuple(const std::vector<int64_t>& shape) {
  // Python's repr of a tuple: "()", "(5,)", "(2, 3)".
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  if (shape.size() == 1) s += ",";
  return s + ")";
}

}  // namespace

std::string npy_header(const std::vector<int64_t>& shape) {
  for (int64_t d : shape)
    if (d < 0) fail(ErrorCode::InvalidArgument, "npy shape " + shape_string(shape) + " has a negative dimension");
  std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': " + shape_tuple(shape) + ", }";
  if (!shape.empty()) dict += std::string(kGrowthDigits - std::to_string(shape[0]).size(), ' ');
  // Total length (magic, version, length field, dict, newline) to the next multiple of 64; as
  // numpy, a header that is already aligned gets a full 64 bytes of padding.
  const size_t unpadded = kMagicLen + 2 + 2 + dict.size() + 1;
  const size_t pad = kAlign - unpadded % kAlign;
  dict += std::string(pad, ' ') + "\n";
  if (dict.size() > std::numeric_limits<uint16_t>::max())
    fail(ErrorCode::InvalidArgument, "npy shape " + shape_string(shape) + " needs a header too long for format 1.0");
  std::string out(kMagic, kMagicLen);
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(dict.size() & 0xff);
  out += static_cast<char>(dict.size() >> 8);
  return out + dict;
}

void write_npy(const std::string& path, const std::vector<int64_t>& shape, const float* data, size_t count) {
  const std::string header = npy_header(shape);
  int64_t numel = 1;
  for (int64_t d : shape) numel *= d;
  if (static_cast<uint64_t>(numel) != count)
    fail(ErrorCode::InvalidArgument, "write_npy '" + path + "': shape " + shape_string(shape) + " holds " +
                                         std::to_string(numel) + " values, given " + std::to_string(count));
  AtomicFile f(path);
  f.write(header.data(), header.size());
  f.write(data, count * sizeof(float));
  f.commit();
}

void write_npy(const std::string& path, const std::vector<int64_t>& shape, const std::vector<float>& data) {
  write_npy(path, shape, data.data(), data.size());
}

// ---- reading ----

namespace {

// Just enough of Python literal syntax for a .npy header dict.
class HeaderParser {
 public:
  HeaderParser(const std::string& text, const std::string& path) : s_(text), path_(path) {}

  NpyArray parse() {
    bool have_descr = false, have_order = false, have_shape = false;
    NpyArray a;
    expect('{');
    while (!peek('}')) {
      const std::string key = quoted();
      expect(':');
      if (key == "descr") {
        const std::string descr = quoted();
        if (descr != "<f4") bad("element type '" + descr + "' is not supported, only little-endian float32 ('<f4')");
        have_descr = true;
      } else if (key == "fortran_order") {
        if (word() != "False") bad("Fortran-order arrays are not supported");
        have_order = true;
      } else if (key == "shape") {
        a.shape = tuple();
        have_shape = true;
      } else {
        bad("unexpected header key '" + key + "'");
      }
      if (!peek('}')) expect(',');
    }
    expect('}');
    if (!have_descr || !have_order || !have_shape) bad("the header lacks descr, fortran_order or shape");
    return a;
  }

 private:
  [[noreturn]] void bad(const std::string& msg) const { fail(ErrorCode::Format, path_ + ": .npy header: " + msg); }
  void skip() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool peek(char c) {
    skip();
    return i_ < s_.size() && s_[i_] == c;
  }
  void expect(char c) {
    if (!peek(c)) bad(std::string("expected '") + c + "'");
    ++i_;
  }
  std::string quoted() {
    skip();
    if (i_ >= s_.size() || (s_[i_] != '\'' && s_[i_] != '"')) bad("expected a quoted string");
    const char q = s_[i_++];
    const size_t end = s_.find(q, i_);
    if (end == std::string::npos) bad("unterminated string");
    std::string out = s_.substr(i_, end - i_);
    i_ = end + 1;
    return out;
  }
  std::string word() {
    skip();
    const size_t start = i_;
    while (i_ < s_.size() && std::isalpha(static_cast<unsigned char>(s_[i_]))) ++i_;
    return s_.substr(start, i_ - start);
  }
  std::vector<int64_t> tuple() {
    std::vector<int64_t> out;
    expect('(');
    while (!peek(')')) {
      skip();
      const size_t start = i_;
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
      if (i_ == start || i_ - start > 18) bad("expected a dimension in the shape");
      out.push_back(std::stoll(s_.substr(start, i_ - start)));
      if (!peek(')')) expect(',');
    }
    expect(')');
    return out;
  }

  const std::string& s_;
  const std::string& path_;
  size_t i_ = 0;
};

}  // namespace

NpyArray read_npy(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(ErrorCode::Io, path + ": cannot open: " + std::strerror(errno));
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) fail(ErrorCode::Io, path + ": read error: " + std::strerror(errno));

  if (bytes.size() < kMagicLen + 4 || bytes.compare(0, kMagicLen, kMagic, kMagicLen) != 0)
    fail(ErrorCode::Format, path + ": not a .npy file (no \\x93NUMPY magic)");
  const int major = static_cast<uint8_t>(bytes[6]);
  size_t len_bytes = major == 1 ? 2 : (major == 2 || major == 3) ? 4 : 0;
  if (!len_bytes) fail(ErrorCode::Format, path + ": .npy format version " + std::to_string(major) + " is not supported");
  if (bytes.size() < kMagicLen + 2 + len_bytes) fail(ErrorCode::Format, path + ": .npy header is truncated");
  size_t header_len = 0;
  for (size_t k = 0; k < len_bytes; ++k) header_len |= static_cast<size_t>(static_cast<uint8_t>(bytes[8 + k])) << (8 * k);
  const size_t data_start = 8 + len_bytes + header_len;
  if (data_start > bytes.size()) fail(ErrorCode::Format, path + ": .npy header is truncated");

  NpyArray a = HeaderParser(bytes.substr(8 + len_bytes, header_len), path).parse();
  const int64_t numel = checked_numel(a.shape, path);
  const size_t have = bytes.size() - data_start;
  if (have % sizeof(float) != 0 || static_cast<uint64_t>(numel) != have / sizeof(float))
    fail(ErrorCode::Format, path + ": shape " + shape_string(a.shape) + " needs " + std::to_string(numel) +
                                " float32 values, the file holds " + std::to_string(have) + " data bytes");
  const size_t want = have;
  a.data.resize(static_cast<size_t>(numel));
  if (want) std::memcpy(a.data.data(), bytes.data() + data_start, want);
  return a;
}

}  // namespace focustune::storage
