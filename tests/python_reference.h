#pragma once
// Some tests compare against PyTorch / NumPy run in a separate process: the independent reference
// for file formats and backbones. tools/setup.sh installs them (Debian's python3-torch,
// python3-onnx, python3-numpy), so CI runs these tests; elsewhere they skip loudly.
#include <string>

namespace focustune::test {

// A Python 3 interpreter that imports every module in `modules` (space separated), or "" when
// none does. $FOCUSTUNE_PYTHON first, then /usr/bin/python3 (Debian's, where apt installs torch),
// then python3 on PATH.
std::string python_with(const std::string& modules);

// Runs `python -c script args...` (arguments already shell-quoted by the caller) and returns its
// exit status; stdout goes to `stdout_path` when it is not empty.
int run_python(const std::string& python, const std::string& script, const std::string& args,
               const std::string& stdout_path = "");

std::string shell_quote(const std::string& s);

}  // namespace focustune::test

#define FT_REQUIRE_PYTHON(var, modules)                                                                         \
  const std::string var = ::focustune::test::python_with(modules);                                              \
  if (var.empty())                                                                                              \
    GTEST_SKIP() << "PYTHON REFERENCE MISSING: no python3 with '" << (modules)                                  \
                 << "' (run tools/setup.sh, or set FOCUSTUNE_PYTHON); this comparison did not run"
