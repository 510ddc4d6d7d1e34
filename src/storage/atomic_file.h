#pragma once
// The project-wide rule for output files: write a temporary file next to the target, fsync it and
// rename it over the target. A reader sees the old file or the complete new one, never a torn
// one; on any failure the temporary file is removed and an existing target stays untouched.
#include <cstddef>
#include <string>

namespace focustune::storage {

class AtomicFile {
 public:
  // Creates "<path>.tmp-<pid>-<n>" beside `path`; Error(Io) naming `path` if it cannot.
  explicit AtomicFile(std::string path);
  // Removes the temporary file unless commit() succeeded.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, size_t bytes);  // Error(Io) naming `path`
  // fsync, close and rename over the target; Error(Io) (and the temporary file removed) on failure.
  void commit();

  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_; }

 private:
  void discard() noexcept;
  [[noreturn]] void fail_io(const std::string& what, int err);

  std::string path_, temp_;
  int fd_ = -1;
  bool committed_ = false;
};

// The whole file in one call.
void write_file_atomically(const std::string& path, const void* data, size_t bytes);
inline void write_file_atomically(const std::string& path, const std::string& bytes) {
  write_file_atomically(path, bytes.data(), bytes.size());
}

}  // namespace focustune::storage
