// `focustune merge PLAN PART... MAP`: the part maps of a plan (one head each, from `map --plan
// PLAN --cluster I`) joined into the map `map --clusters N` makes in one process.
#include <CLI/CLI.hpp>

#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli/common.h"
#include "jobs/plan_job.h"

namespace focustune::cli {

namespace {

int cmd_merge(const GlobalOptions& g, const std::string& plan, const std::vector<std::string>& files) {
  if (files.size() < 2) fail(ErrorCode::InvalidArgument, "merge: give the part maps and then the map to write");
  const std::vector<std::string> parts(files.begin(), files.end() - 1);
  const std::string& out = files.back();
  const mapping::MergeStats st = jobs::merge_part_files(plan, parts, out);
  if (st.devices.size() > 1) {
    // Still one valid map, but not the file one process on one device would have written.
    std::fprintf(stderr, "focustune merge: note: the parts ran on %zu devices or drivers:", st.devices.size());
    for (const std::string& d : st.devices) std::fprintf(stderr, " [%s]", d.c_str());
    std::fprintf(stderr, "\n");
  }
  if (!g.quiet)
    std::printf("merged %zu parts of %s -> %s (%" PRIuMAX " bytes)\n", parts.size(), plan.c_str(), out.c_str(),
                static_cast<uintmax_t>(std::filesystem::file_size(out)));
  return kExitOk;
}

}  // namespace

void add_merge_command(CLI::App& app, const GlobalOptions& g, int& code) {
  auto plan = std::make_shared<std::string>();
  auto files = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand("merge", "Join the part maps of a plan (map --plan) into one map");
  cmd->add_option("plan", *plan, "The plan the parts were mapped from (focustune plan)")->required();
  cmd->add_option("files", *files, "The part maps, one per cluster, then the map file to write")->required();
  cmd->callback([&g, &code, plan, files] { code = run_guarded([&] { return cmd_merge(g, *plan, *files); }); });
}

}  // namespace focustune::cli
