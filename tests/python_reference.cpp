#include "python_reference.h"

#include <sys/wait.h>

#include <cstdlib>
#include <map>

namespace focustune::test {

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

namespace {

bool imports(const std::string& python, const std::string& modules) {
  std::string script = "import sys\n";
  for (size_t b = 0; b < modules.size();) {
    size_t e = modules.find(' ', b);
    if (e == std::string::npos) e = modules.size();
    if (e > b) script += "import " + modules.substr(b, e - b) + "\n";
    b = e + 1;
  }
  const std::string cmd = shell_quote(python) + " -c " + shell_quote(script) + " >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

}  // namespace

std::string python_with(const std::string& modules) {
  static std::map<std::string, std::string> cache;
  auto it = cache.find(modules);
  if (it != cache.end()) return it->second;
  std::string found;
  const char* env = std::getenv("FOCUSTUNE_PYTHON");
  for (const std::string& candidate : {std::string(env ? env : ""), std::string("/usr/bin/python3"),
                                      std::string("python3")}) {
    if (!candidate.empty() && imports(candidate, modules)) {
      found = candidate;
      break;
    }
  }
  return cache[modules] = found;
}

int run_python(const std::string& python, const std::string& script, const std::string& args,
               const std::string& stdout_path) {
  std::string cmd = shell_quote(python) + " -c " + shell_quote(script) + " " + args;
  if (!stdout_path.empty()) cmd += " > " + shell_quote(stdout_path);
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace focustune::test
