#pragma once
// `focustune prepare folds`: validation folds of a mapping split (jobs/validation_folds.h), each
// an ACE-layout scene of its own (train/, test/, sfm/) that `map` and `eval` take as they are.
namespace CLI {
class App;
}  // namespace CLI

namespace focustune::cli {

void add_prepare_folds_command(CLI::App* prepare, int& code);

}  // namespace focustune::cli
