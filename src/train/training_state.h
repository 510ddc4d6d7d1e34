#pragma once
// Where a head's training stands after some iterations, as plain host data: enough to go on
// bit-identically later (mapping/checkpoint.h keeps it in a file). The epoch shuffles, the
// learning rate, the dyntanh width and Adam's bias corrections all follow from the seed and the
// iteration count, so the weights and Adam's moments are the only other state.
#include <cstdint>
#include <vector>

namespace focustune::train {

// The fp32 master weights and both Adam moments, in HeadTrainer's flat parameter layout.
struct HeadTrainerState {
  std::vector<float> params, m, v;
};

// The batch loss and valid share of every iteration run so far, in order.
struct TrainingHistory {
  std::vector<double> loss, valid;
  uint64_t iterations() const { return loss.size(); }
};

struct TrainingProgress {
  TrainingHistory history;
  HeadTrainerState state;
};

}  // namespace focustune::train
