#pragma once
// The backbone's weights inside the map (section BKBN), so that a phone ships one file: the
// map's heads and the features they were trained on travel together, and loading needs no
// weights file and no ONNX or PyTorch reader.
//
//   BKBN = u32 storage (0 fp32, 1 fp16) | f64 instance-norm epsilon | u32 layer count | layers...
//   layer = str name | u32 stride | u32 pad | u32 relu | u32 out, in, kernel_h, kernel_w |
//           weight values (out x in x kh x kw) | bias values (out), each fp32 or fp16
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "storage/binary_writer.h"
#include "weights/conv_weights.h"
#include "map/byte_reader.h"

namespace focustune::map {

// How `map` and `import-ace` store the backbone: Auto is fp16 when the map's features were
// stored in fp16 (the device path already rounds them) and fp32 otherwise; Off leaves the
// weights out, and the map needs the weights file to localize, as maps before this section did.
enum class BackboneEmbedding { Auto, Fp16, Fp32, Off };
const std::vector<std::pair<std::string, BackboneEmbedding>>& backbone_embedding_words();
const char* backbone_embedding_help();

struct EmbeddedBackbone {
  std::shared_ptr<const weights::BackboneWeights> weights;
  bool fp16 = true;  // stored rounded to fp16 (half the bytes); widened to fp32 when read
};

// Error(InvalidArgument) for weights that do not fit the format (a non-4-D kernel, a non-finite
// value): a map is never written that could not be read back.
std::string encode_backbone_section(const EmbeddedBackbone& b);
// Error(Format) naming the file and the byte for a section that is truncated or implausible.
EmbeddedBackbone decode_backbone_section(ByteReader& r);

}  // namespace focustune::map
