#include "common/shared_data.h"

#include <sys/stat.h>

#include <cstdlib>

#include "common/error.h"

namespace focustune {

namespace {
bool is_dir(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}
bool is_file(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
}  // namespace

std::string shared_root(const std::string& flag) {
  if (!flag.empty()) return flag;
  const char* env = std::getenv("FOCUSTUNE_SHARED");
  if (env && *env) return env;
  if (is_dir(FOCUSTUNE_DEFAULT_SHARED)) return FOCUSTUNE_DEFAULT_SHARED;
  return "../shared";
}

std::string find_shared_file(const std::string& relative, const std::string& flag) {
  const std::string root = shared_root(flag);
  const std::string path = root + "/" + relative;
  if (is_file(path)) return path;
  fail(ErrorCode::Io, path + ": not found (the shared folder is " + root +
                          ": set it with --shared or $FOCUSTUNE_SHARED, or give the file's path)");
}

}  // namespace focustune
