// The focustune command. Each subcommand lives in its own cmd_*.cpp.
#include <CLI/CLI.hpp>

#include <map>

#include "backbone/backbone.h"
#include "cli/common.h"
#include "common/version.h"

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
  app.add_option("--shared", g.shared, "Folder with the shared weights and data (default: $FOCUSTUNE_SHARED, else ../shared)");

  int code = kExitOk;
  app.add_subcommand("devices", "List Vulkan devices, their limits, and the one focustune would use")
      ->callback([&] { code = run_guarded([&] { return cmd_devices(g); }); });
  app.add_subcommand("selfcheck", "Run every GPU kernel once against its CPU reference")
      ->callback([&] { code = run_guarded([&] { return cmd_selfcheck(g); }); });

  FeaturesOptions fo;
  CLI::App* features = app.add_subcommand("features", "Write one image's descriptor map as a .npy (C x H x W, float32)");
  features->add_option("image", fo.image, "Image file (anything OpenCV decodes)")->required();
  features->add_option("-o,--out", fo.out, "Output .npy file")->required();
  features->add_option("--backbone", fo.backbone, "xfeat (default), xfeat-multiscale or ace")
      ->check(CLI::IsMember(focustune::backbone::backbone_names()));
  features->add_option("--weights", fo.weights, "Weights file (xfeat: .onnx, default <shared>/weights/xfeat/xfeat.onnx; ace: .pt)");
  features->add_option("--height", fo.height, "Resize to this many rows first (default 480)")->check(CLI::Range(8u, 8192u));
  features->add_flag("--normalize", fo.normalize, "L2-normalise each descriptor (as XFeat does for matching)");
  features->add_option("--precision", fo.precision, "Activation storage: fp32 (default), fp16 or auto")
      ->check(CLI::IsMember({"fp32", "fp16", "auto"}));
  features->callback([&] { code = run_guarded([&] { return cmd_features(g, fo); }); });

  std::string info_map;
  CLI::App* info = app.add_subcommand("info", "Print what a map file holds (backbone, head, clusters, mapping stats)");
  info->add_option("map", info_map, "Map file")->required();
  info->callback([&] { code = run_guarded([&] { return cmd_info(g, info_map); }); });

  add_eval_command(app, g, code);
  add_localize_command(app, g, code);
  add_import_command(app, g, code);
  add_prepare_command(app, g, code);

  MapCommandOptions mc;
  CLI::App* map_cmd = app.add_subcommand("map", "Map a scene: buffer fill, head training, map file");
  map_cmd->add_option("scene", mc.map.scene, "Mapping split in the ACE layout (SCENE/train: rgb/, poses/, calibration/)")->required();
  map_cmd->add_option("map", mc.map.out, "Output map file")->required();
  map_cmd->add_option("--sfm", mc.map.sfm, "COLMAP model folder of the scene (needed for --sampling focus)");
  map_cmd->add_option("--sampling", mc.map.sampling, "focus (default: cells near SfM points) or uniform (plain ACE)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, focustune::mapping::SamplingMode>{
          {"focus", focustune::mapping::SamplingMode::Focus}, {"uniform", focustune::mapping::SamplingMode::Uniform}}));
  map_cmd->add_option("--seeds", mc.map.seeds, "observed (default: the points each image observes) or all-visible")
      ->transform(CLI::CheckedTransformer(std::map<std::string, focustune::mapping::SeedMode>{
          {"observed", focustune::mapping::SeedMode::Observed},
          {"all-visible", focustune::mapping::SeedMode::AllVisible}}));
  map_cmd->add_option("--radius", mc.map.radius, "Focus radius in pixels of the mapping images (default 5)")
      ->check(CLI::PositiveNumber);
  map_cmd->add_option("--buffer", mc.map.buffer, "Training buffer instances per head (default 8000000)")->check(CLI::PositiveNumber);
  map_cmd->add_flag("--fit-buffer", mc.map.fit_buffer,
                    "When --buffer does not fit in GPU memory, use as many instances as fit (default: stop and say how many fit)");
  map_cmd->add_option("--clusters", mc.map.clusters,
                      "Heads, one per cluster of mapping cameras (hierarchical k-means); default 1")
      ->check(CLI::Range(1u, 1024u));
  map_cmd->add_option("--samples-per-image", mc.map.samples_per_image, "Cells sampled per visit (default 1024)")
      ->check(CLI::PositiveNumber);
  map_cmd->add_option("--epochs", mc.map.epochs, "Passes over the buffer (default 16)")->check(CLI::PositiveNumber);
  map_cmd->add_option("--batch", mc.map.batch, "Instances per iteration (default 5120)")->check(CLI::Range(1u, 65536u));
  map_cmd->add_option("--max-lr", mc.map.max_lr, "Peak learning rate of the one-cycle schedule (default 0.005, as ACE)")
      ->check(CLI::PositiveNumber);
  map_cmd->add_option("--seed", mc.map.seed, "Seed of every random choice (default 2089)");
  map_cmd->add_option("--backbone", mc.map.backbone,
                      "xfeat (default), xfeat-multiscale (XFeat's three scales concatenated, 192-d) or ace")
      ->check(CLI::IsMember(focustune::backbone::backbone_names()));
  map_cmd->add_option("--weights", mc.map.weights, "Backbone weights (xfeat default: <shared>/weights/xfeat/xfeat.onnx)");
  map_cmd->add_option("--head-width", mc.map.head_width, "Channels of the head's hidden layers (default 512, as ACE)")
      ->check(CLI::Range(8u, 4096u));
  map_cmd->add_option("--height", mc.map.height, "Rows of the mapping images (default 480)")->check(CLI::Range(8u, 8192u));
  map_cmd->add_option("--precision", mc.precision, "Backbone activation storage: auto (default), fp32 or fp16")
      ->check(CLI::IsMember({"fp32", "fp16", "auto"}));
  map_cmd->add_option("--json", mc.json, "Also write the mapping stats to this JSON file");
  CLI::Option* map_checkpoint = map_cmd->add_option(
      "--checkpoint", mc.map.checkpoint,
      "Keep the training's progress in this file (every --checkpoint-every seconds and on Ctrl-C/SIGTERM); "
      "when it exists, go on from it: the same command resumes an interrupted run and writes the same map. "
      "Removed once the map is written");
  map_cmd->add_option("--checkpoint-every", mc.map.checkpoint_seconds,
                      "With --checkpoint: seconds of training between checkpoints (default 300; 0: every iteration)")
      ->check(CLI::NonNegativeNumber)
      ->needs(map_checkpoint);
  CLI::Option* map_debug_dir = map_cmd->add_option("--debug-dir", mc.map.debug_dir,
                      "Write pictures here: focus masks and sampled cells of the first 8 visits (masks/*.png), "
                      "the training curve (training.svg, training.tsv), the learnt point cloud (points.ply)");
  map_cmd->add_option("--debug-visits", mc.map.debug_visits, "With --debug-dir: mask pictures of this many visits (default 8)");
  map_cmd->add_flag("--debug-buffer", mc.map.debug_buffer,
                    "With --debug-dir: also each head's training buffer as NumPy arrays (buffer0_features.npy, "
                    "_pixels, _visits, _visit_table; 4 x (C + 3) bytes per instance)")
      ->needs(map_debug_dir);
  map_cmd->callback([&] { code = run_guarded([&] { return cmd_map(g, mc.map, mc.precision, mc.json); }); });


  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }
  return code;
}
