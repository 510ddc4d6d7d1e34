#pragma once
// The map: what `focustune map` writes and `localize` / `eval` read. A versioned little-endian
// binary file:
//
//   "FTMAP\0\0\0" | u32 version | u32 section count | sections... | u64 FNV-1a checksum of all before
//   section = u32 tag | u64 byte length | payload
//
// Sections: META (key/value strings: backbone, its weights hash, image height, gray conversion,
// mapping settings and stats), HEAD (the head configuration), CLST (one per cluster: its mean and
// every layer's weights and biases in fp16), BKBN (optional: the backbone's weights,
// map/embedded_backbone.h), VIEW (optional: per cluster, its mapping frames' global descriptors,
// u32 clusters, per cluster u32 frames, u32 dims, frames x dims fp16). Readers skip unknown sections, so later versions can
// add some without breaking old readers; a changed meaning of an existing section bumps the version.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "head/head_spec.h"
#include "map/embedded_backbone.h"

namespace focustune::map {

// The newest version this reader knows. 2 adds a tuned backbone tail to the head (map
// --tune-backbone); maps without one are still written as version 1.
constexpr uint32_t kMapVersion = 2;

// One cluster's mapping views: the global descriptors (backbone/global_descriptor.h) of its
// frames, which a query is compared with to choose the heads to run (localize/cluster_selection.h).
struct ClusterViews {
  uint32_t dims = 0;
  std::vector<float> descriptors;  // frames x dims, row-major (fp16 in the file)
  size_t frames() const { return dims ? descriptors.size() / dims : 0; }
};

struct Map {
  std::string backbone;           // "xfeat", "xfeat-multiscale" or "ace"
  uint64_t backbone_hash = 0;     // Backbone::weights_hash() of the weights it was mapped with
  uint32_t image_height = 480;
  std::string gray_mode = "mean"; // "mean" or "luma": how images were turned gray for the backbone
  std::vector<head::HeadParams> clusters;  // one head per cluster, all with the same spec
  std::map<std::string, std::string> metadata;  // mapping settings and stats, for `focustune info`
  // The backbone's weights, when the map carries them; backbone_hash stays the hash of the
  // weights as mapped with (the embedded copy may be rounded to fp16).
  std::optional<EmbeddedBackbone> embedded_backbone;
  // Empty (maps made before 2026-12-21: every query runs every head), or one per cluster.
  std::vector<ClusterViews> views;
};

// Writes atomically (storage/atomic_file.h); weights are rounded to fp16. Error(InvalidArgument) for an
// empty map or clusters with different specs; Error(Io) naming the path.
void write_map(const std::string& path, const Map& map);
std::string encode_map(const Map& map);

// Error(Io) when unreadable; Error(Format) naming the file and what is wrong: not a map, a newer
// version, a checksum mismatch (a damaged file), truncation, a section that contradicts itself.
Map read_map(const std::string& path);
Map decode_map(const std::string& bytes, const std::string& name);

}  // namespace focustune::map
