#pragma once
// Heads in ACE's own file format: a torch.save'd state_dict (fp16 as ACE writes it) with the
// layer names of head_spec.h and the buffers mean, max_scale, min_scale, max_inv_scale,
// min_inv_scale and h_beta. focustune reads them so that a head trained by ACE's PyTorch code
// can be evaluated here (and compared with a head we train).
#include <string>

#include "head/head_spec.h"

namespace focustune::io {

// The architecture is inferred from the tensors (input channels from res3_conv1, the number of
// residual blocks from "<b>c0.weight", homogeneous from fc3's outputs) and then checked: missing,
// extra or mis-shaped tensors are an Error(Format) naming them and the file.
head::HeadParams load_ace_head(const std::string& path);

}  // namespace focustune::io
