#include "storage/text_lines.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "common/error.h"
#include "common/parse_number.h"

namespace focustune::storage {

std::string read_whole_file(const std::string& path) {
  // stdio with one sized read: the 40 MB COLMAP images.txt should cost a memcpy, not a stream loop.
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) fail(ErrorCode::Io, "cannot open '" + path + "': " + std::strerror(errno));
  std::string data;
  if (std::fseek(f, 0, SEEK_END) == 0) {
    const long size = std::ftell(f);
    if (size > 0) data.resize(static_cast<size_t>(size));
    std::fseek(f, 0, SEEK_SET);
  }
  size_t got = data.empty() ? 0 : std::fread(data.data(), 1, data.size(), f);
  if (got != data.size()) {
    const int err = errno;
    std::fclose(f);
    fail(ErrorCode::Io, "cannot read '" + path + "': " + std::strerror(err));
  }
  // Not seekable (a pipe): read what is there.
  if (data.empty()) {
    char buf[65536];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) data.append(buf, n);
  }
  const bool bad = std::ferror(f);
  std::fclose(f);
  if (bad) fail(ErrorCode::Io, "cannot read '" + path + "'");
  return data;
}

// ---- TextLines ----

TextLines::TextLines(const std::string& path) : path_(path), text_(read_whole_file(path)) {}

bool TextLines::next() {
  if (pos_ >= text_.size()) {
    line_ = {};
    return false;
  }
  const char* begin = text_.data() + pos_;
  const void* nl = std::memchr(begin, '\n', text_.size() - pos_);
  size_t len = nl ? static_cast<size_t>(static_cast<const char*>(nl) - begin) : text_.size() - pos_;
  pos_ += len + (nl ? 1 : 0);
  if (len > 0 && begin[len - 1] == '\r') --len;
  line_ = std::string_view(begin, len);
  ++line_number_;
  return true;
}

bool TextLines::next_data() {
  while (next()) {
    size_t i = 0;
    while (i < line_.size() && (line_[i] == ' ' || line_[i] == '\t')) ++i;
    if (i < line_.size() && line_[i] != '#') return true;
  }
  return false;
}

std::string TextLines::where() const { return path_ + ":" + std::to_string(line_number_); }

void TextLines::fail(const std::string& message) const { focustune::fail(ErrorCode::Format, where() + ": " + message); }

// ---- Fields ----

namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::string quoted(std::string_view s) {
  constexpr size_t kMax = 40;
  return "'" + std::string(s.substr(0, kMax)) + (s.size() > kMax ? "...'" : "'");
}

}  // namespace

bool Fields::at_end() {
  size_t i = 0;
  while (i < rest_.size() && is_space(rest_[i])) ++i;
  rest_.remove_prefix(i);
  return rest_.empty();
}

std::string_view Fields::token(const char* what) {
  if (at_end())
    lines_.fail("the line ends after " + std::to_string(read_) + " field" + (read_ == 1 ? "" : "s") +
                ", expected " + what);
  size_t n = 0;
  while (n < rest_.size() && !is_space(rest_[n])) ++n;
  std::string_view t = rest_.substr(0, n);
  rest_.remove_prefix(n);
  ++read_;
  return t;
}

double Fields::number(const char* what) {
  const std::string_view t = token(what);
  const Parsed<double> p = parse_real(t);
  if (p.error == ParseError::Range)
    lines_.fail(std::string(what) + " " + quoted(t) + " is out of range (field " + std::to_string(read_) + ")");
  if (!p) lines_.fail(std::string(what) + " " + quoted(t) + " is not a number (field " + std::to_string(read_) + ")");
  if (!std::isfinite(p.value))
    lines_.fail(std::string(what) + " " + quoted(t) + " is not finite (field " + std::to_string(read_) + ")");
  if (std::abs(p.value) > kMaxFileValue)
    lines_.fail(std::string(what) + " " + quoted(t) + " is beyond ±1e12 (field " + std::to_string(read_) + ")");
  return p.value;
}

int64_t Fields::integer(const char* what) {
  const std::string_view t = token(what);
  const Parsed<int64_t> p = parse_integer(t);
  if (!p) lines_.fail(std::string(what) + " " + quoted(t) + " is not an integer (field " + std::to_string(read_) + ")");
  return p.value;
}

uint64_t Fields::count(const char* what) {
  const int64_t v = integer(what);
  if (v < 0) lines_.fail(std::string(what) + " is negative (" + std::to_string(v) + ")");
  return static_cast<uint64_t>(v);
}

std::string_view Fields::rest() {
  at_end();
  std::string_view r = rest_;
  while (!r.empty() && is_space(r.back())) r.remove_suffix(1);
  return r;
}

void Fields::expect_end(const char* after_what) {
  if (!at_end())
    lines_.fail("unexpected " + quoted(rest()) + " after " + after_what + " (field " + std::to_string(read_ + 1) +
                ")");
}

// ---- BinaryReader ----

BinaryReader::BinaryReader(const std::string& path) : path_(path), data_(read_whole_file(path)) {}

void BinaryReader::read_bytes(void* out, size_t n, const char* what) {
  if (n > data_.size() - pos_)
    fail("the file ends (at " + std::to_string(data_.size()) + " bytes) inside " + what + ", which needs " +
         std::to_string(n) + " bytes");
  std::memcpy(out, data_.data() + pos_, n);
  pos_ += n;
}

double BinaryReader::read_finite(const char* what) {
  const size_t at = pos_;
  const double v = read<double>(what);
  if (!std::isfinite(v)) fail_at(at, std::string(what) + " is not finite");
  if (std::abs(v) > kMaxFileValue) fail_at(at, std::string(what) + " is beyond ±1e12");
  return v;
}

std::string BinaryReader::read_cstring(const char* what) {
  const void* nul = std::memchr(data_.data() + pos_, '\0', data_.size() - pos_);
  if (!nul) fail("the file ends inside " + std::string(what) + " (no terminating NUL)");
  const size_t len = static_cast<size_t>(static_cast<const char*>(nul) - (data_.data() + pos_));
  std::string s = data_.substr(pos_, len);
  pos_ += len + 1;
  return s;
}

void BinaryReader::fail_at(size_t at, const std::string& message) const {
  focustune::fail(ErrorCode::Format, path_ + ": byte offset " + std::to_string(at) + ": " + message);
}

}  // namespace focustune::storage
