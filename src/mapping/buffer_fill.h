#pragma once
// Mapping's fill step, as ACE's: the frames in a new seeded order each pass, one augmented visit
// per frame (warp, backbone, focus mask, cell sampling) into the training buffer of the frame's
// cluster, until every buffer is full or the passes run out. A cluster's buffer sees the same
// visits whichever other clusters the run fills, so a part run fills what a whole run does.
#include <cstdint>
#include <vector>

#include "backbone/backbone.h"
#include "gpu/context.h"
#include "mapping/focus_mask.h"
#include "mapping/map_inputs.h"
#include "mapping/map_monitor.h"
#include "mapping/map_observer.h"
#include "mapping/map_options.h"
#include "mapping/training_buffer.h"

namespace focustune::mapping {

// What the fill reads besides its options.
struct FillSources {
  const MapInputs& inputs;
  backbone::Backbone& net;
  const FocusSeeds* seeds = nullptr;  // focus sampling only
  // Per cluster: the buffer its frames feed, or -1 for a cluster another run maps (a plan's part).
  std::vector<int32_t> buffer_of_cluster;
};

struct FillStats {
  uint64_t visits = 0, passes = 0;
  uint64_t cells = 0, allowed_cells = 0;  // over all visits
  // The median wall seconds of one visit, image decode to committed samples (with pictures left
  // out): what a visit costs once the pipelines exist, unlike the fill's seconds / visits.
  double median_visit_seconds = 0;
  // Per frame: the global descriptor (backbone/global_descriptor.h) of its first-pass visit, the
  // map's views of its cluster; empty for a frame of a cluster not mapped here, or whose buffer
  // was full before the frame's turn.
  std::vector<std::vector<float>> views;
};

// The visits the observer (may be null) wants are pictured for it. Error(Interrupted) when the
// monitor says stop; the image source's errors for a frame that fails.
FillStats fill_buffers(gpu::Context& ctx, const FillSources& sources, const FillOptions& fill,
                       const SamplingOptions& sampling, uint64_t seed, MapObserver* observer,
                       const MapMonitor& monitor, TrainingBuffers& buffers);

}  // namespace focustune::mapping
