#pragma once
// Test-side generator of torch.save-compatible .pt files (zip archive + a hand-built pickle), so
// tests can make ACE-encoder- or head-shaped state_dicts without PyTorch. The test
// TorchStateDict.PyTorchReadsTheWritersFiles confirms that real torch.load reads what this writes.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace focustune::test {

enum class PtType { F32, F16, F64, I64 };

struct PtTensor {
  std::string name;
  std::vector<int64_t> shape;
  std::vector<float> values;  // C order; the tensor's contents unless `storage` is given
  PtType type = PtType::F32;

  // Optional layout: when `storage` is non-empty it is written as is and the tensor is the view
  // (storage_offset, strides) into it, as torch.save writes a slice or a transpose.
  std::vector<float> storage;
  std::vector<int64_t> strides;
  int64_t storage_offset = 0;
  std::string storage_key;  // tensors with the same non-empty key share one storage
};

// Contiguous C-order strides of `shape`.
std::vector<int64_t> contiguous_strides(const std::vector<int64_t>& shape);

// The data.pkl torch.save (protocol 2) writes for an OrderedDict of `tensors`; storages are
// keyed "0", "1", ... in order of first use.
std::string state_dict_pickle(const std::vector<PtTensor>& tensors);
// The storage records by key, in the element types the tensors name (little-endian).
std::map<std::string, std::string> state_dict_storages(const std::vector<PtTensor>& tensors);

// A zip laid out as torch.save does: <prefix>/data.pkl first, <prefix>/data/<key>,
// <prefix>/version ("3") and <prefix>/byteorder ("little"), all stored uncompressed.
void write_pt_archive(const std::string& path, const std::string& prefix, const std::string& pickle,
                      const std::map<std::string, std::string>& storages, bool with_version = true);

void write_torch_pt(const std::string& path, const std::vector<PtTensor>& tensors,
                    const std::string& prefix = "archive");

}  // namespace focustune::test
