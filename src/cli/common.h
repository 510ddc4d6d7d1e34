#pragma once
// Shared by the subcommands: global options, the exit-code contract, and the one place where an
// Error becomes a message on stderr and an exit code.
#include <functional>
#include <sstream>
#include <string>

#include "backbone/backbone.h"
#include "common/error.h"
#include "gpu/context.h"
#include "nn/precision.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace focustune::cli {

// Exit codes (documented in the README and in `focustune --help`).
enum ExitCode : int {
  kExitOk = 0,
  kExitFailed = 1,        // the job ran and its result is negative (e.g. a self-check failed)
  kExitUsage = 2,         // bad command line
  kExitInput = 3,         // unreadable or malformed input files, invalid arguments
  kExitNoDevice = 4,      // no usable Vulkan device, or a missing device feature
  kExitDevice = 5,        // GPU out of memory, device lost, other Vulkan failures
  kExitInternal = 6,      // a bug: please report it
  kExitInterrupted = 130, // SIGINT/SIGTERM: the job stopped early and wrote nothing
};

int exit_code_for(ErrorCode code);

struct GlobalOptions {
  std::string device;      // --device
  bool validation = false; // --validation
  bool profile = false;    // --profile
  bool quiet = false;      // --quiet
  bool verbose = false;    // --verbose
  std::string shared;      // --shared: the data and weights folder
  std::string memory_limit;  // --memory-limit: GPU memory focustune may use ("2G"); empty = no limit
  std::string device_profile;  // --device-profile: NAME or FILE.json (gpu/device_profile.h)
};

struct FeaturesOptions {
  std::string image, out;
  backbone::BackboneOptions backbone;  // empty weights: the backbone's default (backbone::weights_help)
  uint32_t height = 480;
  bool normalize = false;
};

gpu::ContextOptions context_options(const GlobalOptions& g);

// Runs `body`, turning an Error (or any exception) into "focustune: <message>" on stderr and
// the matching exit code.
int run_guarded(const std::function<int()>& body);

// Prints the per-kernel GPU time table when --profile was given.
void print_profile(gpu::Context& ctx, const GlobalOptions& g);

// `help` with " (default V)" for the option's current value: defaults are printed from the
// variables the options bind, never written in help texts.
template <class T>
std::string with_default(const std::string& help, const T& value) {
  std::ostringstream s;
  s << value;
  return help + " (default " + s.str() + ")";
}

// --precision, bound to `value` (nn/precision.h: fp32, fp16 or auto).
CLI::Option* add_precision_option(CLI::App* cmd, nn::Precision& value);

// --weights for --backbone: as given, else XFeat's file under the shared folder; the ACE encoder
// has no default (Error(InvalidArgument) asking for ACE's ace_encoder_pretrained.pt).
std::string backbone_weights(const GlobalOptions& g, const std::string& backbone, const std::string& weights);

int cmd_devices(const GlobalOptions& g, bool list_profiles);
int cmd_features(const GlobalOptions& g, const FeaturesOptions& o);
int cmd_info(const GlobalOptions& g, const std::string& map_path);
// Subcommands that register their own options.
void add_eval_command(CLI::App& app, const GlobalOptions& g, int& code);
void add_localize_command(CLI::App& app, const GlobalOptions& g, int& code);
void add_import_command(CLI::App& app, const GlobalOptions& g, int& code);
void add_embed_command(CLI::App& app, const GlobalOptions& g, int& code);
void add_prepare_command(CLI::App& app, const GlobalOptions& g, int& code);
void add_map_command(CLI::App& app, const GlobalOptions& g, int& code);
void add_plan_command(CLI::App& app, const GlobalOptions& g, int& code);
void add_merge_command(CLI::App& app, const GlobalOptions& g, int& code);
int cmd_selfcheck(const GlobalOptions& g);


}  // namespace focustune::cli
