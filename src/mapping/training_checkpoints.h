#pragma once
// The checkpoint file while the heads train (map --checkpoint): written when one is due and when
// the run is stopped, holding the heads trained so far and the one in training, with this run's
// settings and buffer hashes, so that a later run goes on exactly where this one stopped.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "common/stopwatch.h"
#include "mapping/checkpoint.h"
#include "mapping/map_options.h"

namespace focustune::mapping {

class TrainingCheckpoints {
 public:
  // Off when options.file is empty. `resumed`: the checkpoint this run goes on from, or null.
  TrainingCheckpoints(const CheckpointOptions& options, const MapCheckpoint* resumed,
                      std::map<std::string, std::string> settings, std::vector<uint64_t> buffer_hashes);

  bool enabled() const { return !file_.empty(); }
  const std::string& file() const { return file_; }
  const MapCheckpoint* resumed() const { return resumed_; }
  // The saved progress of head `cluster`, or null to start it afresh.
  const train::TrainingProgress* resumed_head(uint32_t cluster) const;
  double seconds_before() const { return seconds_before_; }  // training seconds of the earlier runs

  bool due() const;  // `every_seconds` of training since the last one
  void write(const train::TrainingProgress& current);  // the finished heads plus `current`
  void head_finished(train::TrainingProgress head);
  // Once the map is written (a file left behind would make the same command skip its training),
  // or when its weights are useless (they overflowed).
  void remove() const;

 private:
  std::string file_;
  double every_seconds_ = 0;
  const MapCheckpoint* resumed_ = nullptr;  // outlives this (map_scene holds it)
  std::map<std::string, std::string> settings_;
  std::vector<uint64_t> buffer_hashes_;
  std::vector<train::TrainingProgress> finished_;
  double seconds_before_ = 0;
  SteadyClock::time_point started_ = SteadyClock::now(), last_ = started_;
};

}  // namespace focustune::mapping
