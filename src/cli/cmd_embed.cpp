// `focustune embed MAP`: puts the backbone's weights into a map made without them (before maps
// carried them, or with --embed-backbone off), so that the map is the one file to ship. The
// weights must be those the map was made with (their hash is in the map); no GPU is needed.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "backbone/backbone.h"
#include "cli/common.h"
#include "io/backbone_weights_file.h"
#include "map/map_file.h"

namespace focustune::cli {

namespace {

struct EmbedOptions {
  std::string map, out, weights;
  bool fp32 = false;
};

int cmd_embed(const GlobalOptions& g, const EmbedOptions& o) {
  map::Map m = map::read_map(o.map);
  backbone::BackboneOptions bo;
  bo.name = m.backbone;
  bo.weights = backbone_weights(g, m.backbone, o.weights);
  std::shared_ptr<const weights::BackboneWeights> w = io::load_backbone_weights(bo.name, bo.weights);
  if (backbone::weights_hash(*w) != m.backbone_hash)
    fail(ErrorCode::InvalidArgument, bo.weights + " are not the " + m.backbone + " weights " + o.map +
                                         " was made with (weights hash differs); give those with --weights");
  m.embedded_backbone = map::EmbeddedBackbone{w, !o.fp32};
  const std::string out = o.out.empty() ? o.map : o.out;
  map::write_map(out, m);  // atomically: the input map survives any failure
  if (!g.quiet)
    std::printf("embedded %s (%s) into %s (%ju bytes)\n", bo.weights.c_str(), o.fp32 ? "fp32" : "fp16", out.c_str(),
                static_cast<uintmax_t>(std::filesystem::file_size(out)));
  return kExitOk;
}

}  // namespace

void add_embed_command(CLI::App& app, const GlobalOptions& g, int& code) {
  auto o = std::make_shared<EmbedOptions>();
  CLI::App* cmd = app.add_subcommand("embed", "Put the backbone's weights into a map, so it needs no other file");
  cmd->add_option("map", o->map, "Map file (rewritten in place unless --out)")->required();
  cmd->add_option("-o,--out", o->out, "Write the map here instead");
  cmd->add_option("--weights", o->weights, backbone::weights_help());
  cmd->add_flag("--fp32", o->fp32, "Keep the weights exact (fp32) instead of rounding them to fp16 (half the bytes)");
  cmd->callback([&g, &code, o] { code = run_guarded([&] { return cmd_embed(g, *o); }); });
}

}  // namespace focustune::cli
