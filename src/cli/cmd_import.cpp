// `focustune import-ace HEAD.pt MAP`: a head trained by ACE's own PyTorch code as a focustune map,
// so that `localize`, `eval`, `info` and the C API take it like one of ours. The map records the
// weights' hash of the backbone given, ACE's gray conversion (luma) and its 480-row images.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "backbone/backbone.h"
#include "weights/architecture.h"
#include "cli/common.h"
#include "cli/setting_options.h"
#include "io/backbone_weights_file.h"
#include "io/ace_head_file.h"
#include "jobs/head_sources.h"
#include "image/gray_conversion.h"
#include "localize/localizer.h"
#include "map/map_file.h"

namespace focustune::cli {

namespace {

struct ImportOptions {
  std::string head, out;
  backbone::BackboneOptions backbone;  // weights: the default for the backbone when empty
  map::BackboneEmbedding embed = map::BackboneEmbedding::Auto;
};

int cmd_import_ace(const GlobalOptions& g, const ImportOptions& o) {
  map::Map m;
  m.clusters.push_back(io::load_ace_head(o.head));
  backbone::BackboneOptions bo = o.backbone;
  bo.weights = backbone_weights(g, bo.name, bo.weights);
  bo.in_memory = io::load_backbone_weights(bo.name, bo.weights);
  gpu::Context ctx(context_options(g));
  const auto net = backbone::create_backbone(ctx, bo);
  if (net->channels() != m.clusters[0].spec.in_channels)
    fail(ErrorCode::InvalidArgument, o.head + " takes " + std::to_string(m.clusters[0].spec.in_channels) +
                                         "-d input but backbone " + bo.name + " gives " +
                                         std::to_string(net->channels()));
  m.backbone = net->name();
  m.backbone_hash = net->weights_hash();
  m.image_height = jobs::kAceHeadHeight;
  m.gray_mode = image::gray_mode_name(image::GrayMode::Luma);
  m.metadata["imported_from"] = std::filesystem::path(o.head).filename().string();
  // ACE's head saw its backbone's features in fp32 here (BackboneOptions' default), so Auto keeps
  // the weights exact.
  if (o.embed != map::BackboneEmbedding::Off)
    m.embedded_backbone = map::EmbeddedBackbone{bo.in_memory, o.embed == map::BackboneEmbedding::Fp16};
  map::write_map(o.out, m);
  if (!g.quiet)
    std::printf("imported %s (%s backbone) -> %s (%ju bytes)\n", o.head.c_str(), m.backbone.c_str(), o.out.c_str(),
                static_cast<uintmax_t>(std::filesystem::file_size(o.out)));
  return kExitOk;
}

}  // namespace

void add_import_command(CLI::App& app, const GlobalOptions& g, int& code) {
  auto o = std::make_shared<ImportOptions>();
  CLI::App* cmd = app.add_subcommand("import-ace", "Turn a head trained by ACE's PyTorch code (head.pt) into a map");
  cmd->add_option("head", o->head, "ACE's head file (head.pt)")->required();
  cmd->add_option("map", o->out, "Output map file")->required();
  cmd->add_option("--backbone", o->backbone.name, with_default("The backbone the head was trained on", o->backbone.name))
      ->check(CLI::IsMember(weights::backbone_names()));
  cmd->add_option("--weights", o->backbone.weights, backbone::weights_help());
  add_choice_option(cmd, "--embed-backbone", o->embed, map::backbone_embedding_words(),
                    map::backbone_embedding_help());
  cmd->callback([&g, &code, o] { code = run_guarded([&] { return cmd_import_ace(g, *o); }); });
}

}  // namespace focustune::cli
