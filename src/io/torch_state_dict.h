#pragma once
// Reading PyTorch state_dicts saved by torch.save (the zip format of PyTorch >= 1.6): the ACE
// encoder and heads come this way. Only the pickle subset torch uses for a dict of tensors is
// understood; anything else (other globals, other opcodes) is refused, never executed.
#include <string>
#include <vector>

#include "storage/tensor_file.h"

namespace focustune::io {

struct StateDict {
  std::string path;                // for messages
  std::vector<storage::TensorFile> tensors;  // in the order the dict was saved

  const storage::TensorFile* find(const std::string& name) const;
  const storage::TensorFile& at(const std::string& name) const;  // Error(Format) naming the file and the tensor
};

// Error(Io) when the file cannot be read; Error(Format) naming the file (and the pickle opcode or
// global) when it is not a torch.save'd dict of float32 / float16 / bfloat16 / float64 / int64 /
// int32 tensors. Strided views and storage offsets are gathered into C order.
StateDict read_torch_state_dict(const std::string& path);

struct ExpectedTensor {
  std::string name;
  std::vector<int64_t> shape;
};

// "" when `dict` holds exactly the `expected` names with those shapes; otherwise one line naming
// the missing, the unexpected and the mis-shaped tensors.
std::string state_dict_mismatch(const StateDict& dict, const std::vector<ExpectedTensor>& expected);
// The same as an Error(Format): "<path>: not <what>: missing conv1.bias; ...".
void require_state_dict(const StateDict& dict, const std::vector<ExpectedTensor>& expected, const std::string& what);

}  // namespace focustune::io
