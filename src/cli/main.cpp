// The focustune command. Each subcommand lives in its own cmd_*.cpp.
#include <CLI/CLI.hpp>

#include <map>

#include "backbone/backbone.h"
#include "weights/architecture.h"
#include "cli/common.h"
#include "common/version.h"
#include "common/word_list.h"
#include "image/augment.h"

using namespace focustune::cli;

int main(int argc, char** argv) {
  CLI::App app{"focustune: visual relocalization (FocusTune on ACE) on any Vulkan GPU"};
  app.set_version_flag("--version", std::string("focustune ") + focustune::version_string());
  app.require_subcommand(1);
  app.fallthrough();  // global options may also follow the subcommand: `focustune selfcheck -q`
  app.footer(
      "Exit codes: 0 ok, 1 the job ran and failed (e.g. a self-check), 2 bad command line,\n"
      "3 bad input (files, arguments), 4 no usable Vulkan device or feature, 5 GPU error\n"
      "(out of memory, device lost), 6 internal error, 130 interrupted (SIGINT/SIGTERM).\n"
      "Environment: FOCUSTUNE_DEVICE (device index or name), FOCUSTUNE_VALIDATION=1|sync,\n"
      "FOCUSTUNE_PROFILE=1, FOCUSTUNE_SHARED (data and weights folder, like --shared),\n"
      "FOCUSTUNE_MEMORY_LIMIT (like --memory-limit); for testing fallbacks and failure paths:\n"
      "FOCUSTUNE_DISABLE_FEATURES=storage16,float16,subgroups,texels (treat as absent),\n"
      "FOCUSTUNE_INJECT_DEVICE_LOST=N (the N-th GPU submit fails as a lost device).");

  GlobalOptions g;
  app.add_option("--device", g.device, "Vulkan device by index or name substring (default: best by type)");
  app.add_flag("--validation", g.validation, "Enable the Khronos validation layer");
  app.add_flag("--profile", g.profile, "Print per-kernel GPU times at the end");
  app.add_flag("-q,--quiet", g.quiet, "Print only results and errors");
  app.add_flag("-v,--verbose", g.verbose, "Print more detail");
  app.add_option("--memory-limit", g.memory_limit,
                 "GPU memory focustune may use, e.g. 512M or 2G (default: the device's; also $FOCUSTUNE_MEMORY_LIMIT)");
  app.add_option("--device-profile", g.device_profile,
                 "Present the device as a profile says (stricter limits and features; a GPU type): a shipped "
                 "profile's name (`focustune devices --profiles`) or a profile JSON file; also $FOCUSTUNE_DEVICE_PROFILE");
  app.add_option("--shared", g.shared, "Folder with the shared weights and data (default: $FOCUSTUNE_SHARED, else ../shared)");

  int code = kExitOk;
  bool list_profiles = false;
  CLI::App* devices = app.add_subcommand(
      "devices", "List Vulkan devices, their limits (all of them with -v or a device profile), and the one focustune would use");
  devices->add_flag("--profiles", list_profiles, "List the shipped device profiles and their sources instead");
  devices->callback([&] { code = run_guarded([&] { return cmd_devices(g, list_profiles); }); });
  app.add_subcommand("selfcheck", "Run every GPU kernel once against its CPU reference")
      ->callback([&] { code = run_guarded([&] { return cmd_selfcheck(g); }); });

  FeaturesOptions fo;
  CLI::App* features = app.add_subcommand("features", "Write one image's descriptor map as a .npy (C x H x W, float32)");
  features->add_option("image", fo.image, "Image file (anything OpenCV decodes)")->required();
  features->add_option("-o,--out", fo.out, "Output .npy file")->required();
  features->add_option("--backbone", fo.backbone.name,
                       with_default(focustune::or_list(focustune::weights::backbone_names()), fo.backbone.name))
      ->check(CLI::IsMember(focustune::weights::backbone_names()));
  features->add_option("--weights", fo.backbone.weights, focustune::backbone::weights_help());
  features->add_option("--height", fo.height, with_default("Resize to this many rows first", fo.height))
      ->check(CLI::Range(focustune::image::kMinHeight, focustune::image::kMaxHeight));
  features->add_flag("--normalize", fo.normalize, "L2-normalise each descriptor (as XFeat does for matching)");
  add_precision_option(features, fo.backbone.precision);
  features->callback([&] { code = run_guarded([&] { return cmd_features(g, fo); }); });

  std::string info_map;
  CLI::App* info = app.add_subcommand("info", "Print what a map file holds (backbone, head, clusters, mapping stats)");
  info->add_option("map", info_map, "Map file")->required();
  info->callback([&] { code = run_guarded([&] { return cmd_info(g, info_map); }); });

  add_eval_command(app, g, code);
  add_localize_command(app, g, code);
  add_import_command(app, g, code);
  add_embed_command(app, g, code);
  add_prepare_command(app, g, code);

  add_map_command(app, g, code);
  add_plan_command(app, g, code);
  add_merge_command(app, g, code);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }
  return code;
}
