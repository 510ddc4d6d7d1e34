#pragma once
// Every setting of `focustune map`, described once (common/settings.h): the command's options and
// their help, the checks, the checkpoint's settings, the map's metadata and `map --json` are all
// made from this table, so none of them can name, default or check a setting differently.
#include <map>
#include <string>
#include <vector>

#include "common/json_writer.h"
#include "common/settings.h"
#include "mapping/map_options.h"

namespace focustune::mapping {

using MapSetting = settings::Setting<MapOptions>;

// In the order `focustune map --help` lists them.
const std::vector<MapSetting>& map_settings();

// Error(InvalidArgument) naming the flag of the first setting out of its range, then of settings
// that contradict each other (scale_max below scale_min). Which files are named is the tools'
// check (jobs/map_job.h).
void check_map_options(const MapOptions& options);

// The settings `where` keeps (one Record) that apply to this run, by name: exact values for
// checkpoints and plans, six significant digits for the map's metadata, JSON values for the stats.
std::map<std::string, std::string> recorded_settings(const MapOptions& options, settings::Record where);

// One setting's value as recorded in map metadata (six significant digits), for messages.
// Error(Internal) for a name the table does not have.
std::string setting_text(const MapOptions& options, const std::string& name);

// The setting of that name (map_settings() spells them with '_': "samples_per_image"), or null:
// how the C API and the Python module set options by name.
const MapSetting* find_map_setting(const std::string& name);

// The stats JSON's settings, in table order.
void add_settings_json(const MapOptions& options, JsonObject& json);

}  // namespace focustune::mapping
