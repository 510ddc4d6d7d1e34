#pragma once
// Runs the focustune command as a user would (a child process), for the CLI tests.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace focustune::test {

struct CliRun {
  int code;
  std::string output;  // stdout and stderr together
};

inline CliRun run_cli(const std::string& args, const std::string& env = "") {
  const std::string cmd = env + " " + FOCUSTUNE_CLI_PATH + " " + args + " 2>&1";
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

}  // namespace focustune::test
