#pragma once
// The training checkpoint of `focustune map --checkpoint FILE`: what a long mapping run needs to
// go on after an interruption (Ctrl-C, SIGTERM, a killed job) exactly where it stopped, so the
// resumed run writes the same map, bit for bit, as one that never stopped.
//
// It does not hold the training buffer (hundreds of MB to GBs): the fill is deterministic given
// the settings, so a resumed run fills the buffer again and checks its content hash against the
// saved one (another device or driver could fill it differently). It holds the settings that
// determine the map, one hash per cluster's buffer, the training seconds spent so far and, per
// head trained or in training, every iteration's loss and valid share and the trainer's state
// (fp32 weights, Adam's moments).
//
//   "FTCKPT\0\0" | u32 version | u32 n, n x (str key, str value) | u32 clusters, u64 hash each |
//   f64 train seconds | u32 heads, per head: f64[] loss, f64[] valid, f32[] params, m, v |
//   u64 FNV-1a checksum of all before        (str: u32 length + bytes; x[]: u64 count + values)
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "train/training_state.h"

namespace focustune::mapping {

constexpr uint32_t kCheckpointVersion = 1;

struct MapCheckpoint {
  std::map<std::string, std::string> settings;  // everything that determines the map
  std::vector<uint64_t> buffer_hashes;          // TrainingBuffer::content_hash(), per cluster
  double train_seconds = 0;                     // spent training before this checkpoint
  // Heads in cluster order: all but the last are fully trained; the last may be partway.
  std::vector<train::TrainingProgress> heads;
};

std::string encode_checkpoint(const MapCheckpoint& checkpoint);
// Error(Format) naming `name` (see read_checkpoint).
MapCheckpoint decode_checkpoint(std::string bytes, const std::string& name);
void write_checkpoint(const std::string& path, const MapCheckpoint& checkpoint);  // atomically
// Error(Io) when unreadable; Error(Format) naming the file: not a checkpoint, a newer version, a
// damaged or truncated file, arrays of inconsistent sizes.
MapCheckpoint read_checkpoint(const std::string& path);

// Error(InvalidArgument) naming the checkpoint and the first setting whose value differs (or
// that only one side has): resuming under other settings would write a map neither run asked for.
void check_same_settings(const std::string& path, const std::map<std::string, std::string>& saved,
                         const std::map<std::string, std::string>& now);

}  // namespace focustune::mapping
