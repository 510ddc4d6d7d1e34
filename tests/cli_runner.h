#pragma once
// Runs the focustune command (or any command line) as a user would, in a child process.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace focustune::test {

struct CliRun {
  int code;
  std::string output;  // stdout and stderr together
};

// Any shell command line, with stderr folded into the output.
inline CliRun run_shell(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  CliRun r{-1, {}};
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline CliRun run_cli(const std::string& args, const std::string& env = "") {
  return run_shell(env + " " + FOCUSTUNE_CLI_PATH + " " + args);
}

}  // namespace focustune::test
