#pragma once
// One descriptor for a whole image, for choosing which clusters' heads to run on a query
// (docs/clusters.md#selection): over the image's cells, the mean and the standard deviation of
// the unit-length local descriptors, 2C values scaled to unit length, so that two images compare
// by a dot product. On redkitchen's validation folds (16 clusters, 240 rows) it ranks the cluster
// of the nearest mapping camera first for 88-100% of the queries, where the mean alone does for
// 65-83%. A pass over the features on the host: they are downloaded once (C x cells values).
#include <cstdint>
#include <vector>

#include "gpu/context.h"
#include "gpu/stream.h"
#include "nn/dtype.h"

namespace focustune::backbone {

// `features`: C x cells, channel-major (the backbone's layout). `valid` (empty, or one byte per
// cell): the cells to use (a mapping visit's warp leaves cells outside the image). All-zero
// descriptors are left out; with no cell left the result is all zeros.
std::vector<float> global_descriptor(const std::vector<float>& features, uint32_t channels, uint32_t cells,
                                     const std::vector<uint8_t>& valid = {});

// The same from features on the GPU (after their stream was submitted), stored as `type`.
std::vector<float> download_global_descriptor(gpu::Context& ctx, const gpu::Buffer& features, nn::DType type,
                                              uint32_t channels, uint32_t cells,
                                              const std::vector<uint8_t>& valid = {});

}  // namespace focustune::backbone
