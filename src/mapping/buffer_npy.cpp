#include "mapping/buffer_npy.h"

#include <vector>

#include "common/error.h"
#include "storage/npy.h"

namespace focustune::mapping {

void write_buffer_npy(const TrainingBuffer& buffer, const std::string& prefix) {
  const BufferContents b = buffer.download();
  const int64_t n = int64_t(buffer.size());
  const std::vector<VisitRecord>& table = buffer.visits();
  if (table.size() >= (size_t(1) << 24))
    fail(ErrorCode::InvalidArgument, prefix + "_visits.npy: " + std::to_string(table.size()) +
                                         " visits do not fit float32 indices exactly");
  storage::write_npy(prefix + "_features.npy", {n, int64_t(buffer.channels())}, b.features);
  storage::write_npy(prefix + "_pixels.npy", {n, 2}, b.pixels);
  storage::write_npy(prefix + "_visits.npy", {n}, std::vector<float>(b.visits.begin(), b.visits.end()));
  std::vector<float> rows;
  rows.reserve(table.size() * 16);
  for (const VisitRecord& r : table) {
    rows.insert(rows.end(), r.camera_from_world, r.camera_from_world + 12);
    rows.insert(rows.end(), r.K, r.K + 4);
  }
  storage::write_npy(prefix + "_visit_table.npy", {int64_t(table.size()), 16}, rows);
}

}  // namespace focustune::mapping
