#include "nn/precision.h"

#include "common/error.h"
#include "common/word_list.h"

namespace focustune::nn {

const std::vector<std::pair<std::string, Precision>>& precision_words() {
  static const std::vector<std::pair<std::string, Precision>> words = {
      {"fp32", Precision::Fp32}, {"fp16", Precision::Fp16}, {"auto", Precision::Auto}};
  return words;
}

const char* precision_help() {
  static const std::string help = [] {
    std::vector<std::string> words;
    for (const auto& [w, p] : precision_words()) words.push_back(w);
    return "Backbone activation storage: " + or_list(words) + " (auto: fp16 where the device has 16-bit storage)";
  }();
  return help.c_str();
}

DType storage_type(Precision precision, const gpu::Context& ctx) {
  switch (precision) {
    case Precision::Fp32: return DType::F32;
    case Precision::Auto: return ctx.info().storage_16bit ? DType::F16 : DType::F32;
    case Precision::Fp16:
      if (!ctx.info().storage_16bit)
        fail(ErrorCode::Unsupported, "--precision fp16: " + ctx.info().name + " has no 16-bit storage buffers");
      return DType::F16;
  }
  fail(ErrorCode::Internal, "nn::storage_type: unknown precision");
}

}  // namespace focustune::nn
