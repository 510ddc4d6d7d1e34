// `focustune plan SCENE/train PLAN --clusters N [map settings]`: the scene's clusters and the
// settings every part shares, for mapping each cluster in its own job (`map --plan PLAN
// --cluster I`, tools/slurm/) and joining the parts (`focustune merge`). No GPU is needed.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/common.h"
#include "cli/setting_options.h"
#include "jobs/plan_job.h"
#include "mapping/map_settings.h"

namespace focustune::cli {

namespace {

struct PlanCommandOptions {
  mapping::MapOptions map;
  std::string plan;
};

// The map settings a plan takes: what it fixes for its parts, and the inputs to read.
const std::vector<mapping::MapSetting>& plan_settings() {
  static const std::vector<mapping::MapSetting> table = [] {
    std::vector<mapping::MapSetting> t;
    for (const mapping::MapSetting& s : mapping::map_settings())
      if (s.name == "scene" || s.name == "sfm" || s.name == "weights" || (s.records & settings::kPlan)) t.push_back(s);
    return t;
  }();
  return table;
}

int cmd_plan(const GlobalOptions& g, const PlanCommandOptions& command) {
  mapping::MapOptions o = command.map;
  o.backbone.weights = backbone_weights(g, o.backbone.name, o.backbone.weights);
  const mapping::MapPlan plan = jobs::plan_scene(o, command.plan);
  if (!g.quiet) {
    for (size_t c = 0; c < plan.clustering.means.size(); ++c) {
      const Eigen::Vector3d& m = plan.clustering.means[c];
      std::printf("cluster %zu: %u frames, mean camera centre (%.3f, %.3f, %.3f)\n", c, plan.clustering.sizes[c], m[0],
                  m[1], m[2]);
    }
    std::printf("planned %zu frames in %zu clusters -> %s (plan %s); map cluster I with\n"
                "  focustune map %s PART_I.map --plan %s --cluster I\n",
                plan.frames.size(), plan.clustering.means.size(), command.plan.c_str(), plan.id.c_str(),
                o.input.scene.c_str(), command.plan.c_str());
  }
  return kExitOk;
}

}  // namespace

void add_plan_command(CLI::App& app, const GlobalOptions& g, int& code) {
  auto o = std::make_shared<PlanCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plan", "Split a scene's mapping frames into clusters for one mapping job each (map --plan), then merge");
  // The scene first, the plan second: the positionals in the order the table gives them.
  add_setting_options(cmd, plan_settings(), o->map);
  cmd->add_option("plan", o->plan, "Plan file to write")->required();
  cmd->callback([&g, &code, o] { code = run_guarded([&] { return cmd_plan(g, *o); }); });
}

}  // namespace focustune::cli
