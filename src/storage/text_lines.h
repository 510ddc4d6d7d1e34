#pragma once
// Line-oriented text input with the line number kept, so that every parse error of every text
// format (COLMAP .txt, NVM, ACE poses, Cambridge lists) reads "file:line: message" and the user
// can open the file at the offending line. Binary inputs report "file: byte offset N: message".
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

namespace focustune::storage {

// Reads the whole file at construction (Error(Io) naming it if it cannot be read). Lines end at
// '\n'; a trailing '\r' is dropped so that files written on Windows parse the same.
class TextLines {
 public:
  explicit TextLines(const std::string& path);

  // Advances to the next line; false at the end of the file.
  bool next();
  // Advances to the next line that is neither blank nor a '#' comment; false at the end.
  bool next_data();

  std::string_view line() const { return line_; }
  size_t line_number() const { return line_number_; }
  const std::string& path() const { return path_; }
  std::string where() const;  // "path:line"

  [[noreturn]] void fail(const std::string& message) const;  // Error(Format, "path:line: message")

 private:
  std::string path_;
  std::string text_;
  size_t pos_ = 0;
  size_t line_number_ = 0;
  std::string_view line_;
};

// The largest magnitude a real value of a pose, calibration or SfM file may have. Beyond it the
// file is corrupt (no scene spans 1e12 m, no sensor 1e12 px), and accepting it would overflow to
// infinity in the first squared distance downstream.
constexpr double kMaxFileValue = 1e12;

// Whitespace-separated fields of one line; every failure names the line through `lines`.
class Fields {
 public:
  explicit Fields(const TextLines& lines) : lines_(lines), rest_(lines.line()) {}
  Fields(const TextLines& lines, std::string_view text) : lines_(lines), rest_(text) {}

  bool at_end();
  std::string_view token(const char* what);
  double number(const char* what);  // finite and within ±kMaxFileValue, or Error(Format)
  int64_t integer(const char* what);
  uint64_t count(const char* what);  // a non-negative integer
  // What is left of the line after the fields read so far, without leading/trailing spaces.
  std::string_view rest();
  void expect_end(const char* after_what);

  size_t fields_read() const { return read_; }

 private:
  const TextLines& lines_;
  std::string_view rest_;
  size_t read_ = 0;
};

// Little-endian binary input (COLMAP .bin) with the byte offset in every error.
class BinaryReader {
 public:
  explicit BinaryReader(const std::string& path);
  // Bytes already in memory (read_whole_file's); errors still name `path`.
  BinaryReader(std::string path, std::string data) : path_(std::move(path)), data_(std::move(data)) {}

  template <typename T>
  T read(const char* what) {
    T v;
    read_bytes(&v, sizeof(T), what);
    return v;
  }
  double read_finite(const char* what);  // finite and within ±kMaxFileValue
  std::string read_cstring(const char* what);  // NUL-terminated
  void read_bytes(void* out, size_t n, const char* what);

  size_t offset() const { return pos_; }
  size_t size() const { return data_.size(); }
  size_t remaining() const { return data_.size() - pos_; }
  const std::string& path() const { return path_; }
  // Error(Format, "path: byte offset N: message"); `at` defaults to the current offset.
  [[noreturn]] void fail(const std::string& message) const { fail_at(pos_, message); }
  [[noreturn]] void fail_at(size_t at, const std::string& message) const;

 private:
  std::string path_;
  std::string data_;
  size_t pos_ = 0;
};

// The whole file, or Error(Io) naming it.
std::string read_whole_file(const std::string& path);

}  // namespace focustune::storage
