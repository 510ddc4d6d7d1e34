#include "mapping/training_checkpoints.h"

#include <filesystem>
#include <system_error>
#include <utility>

namespace focustune::mapping {

TrainingCheckpoints::TrainingCheckpoints(const CheckpointOptions& o, const MapCheckpoint* resumed,
                                         std::map<std::string, std::string> settings,
                                         std::vector<uint64_t> buffer_hashes)
    : file_(o.file),
      every_seconds_(o.every_seconds),
      resumed_(resumed),
      settings_(std::move(settings)),
      buffer_hashes_(std::move(buffer_hashes)),
      seconds_before_(resumed ? resumed->train_seconds : 0) {}

const train::TrainingProgress* TrainingCheckpoints::resumed_head(uint32_t c) const {
  return resumed_ && c < resumed_->heads.size() ? &resumed_->heads[c] : nullptr;
}

bool TrainingCheckpoints::due() const { return seconds_since(last_) >= every_seconds_; }

void TrainingCheckpoints::write(const train::TrainingProgress& current) {
  MapCheckpoint ck;
  ck.settings = settings_;
  ck.buffer_hashes = buffer_hashes_;
  ck.train_seconds = seconds_before_ + seconds_since(started_);
  ck.heads = finished_;
  ck.heads.push_back(current);
  write_checkpoint(file_, ck);
  last_ = SteadyClock::now();
}

void TrainingCheckpoints::head_finished(train::TrainingProgress head) {
  if (enabled()) finished_.push_back(std::move(head));
}

void TrainingCheckpoints::remove() const {
  if (!enabled()) return;
  std::error_code ignored;
  std::filesystem::remove(file_, ignored);
}

}  // namespace focustune::mapping
