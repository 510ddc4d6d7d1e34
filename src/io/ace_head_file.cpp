#include "io/ace_head_file.h"

#include "common/error.h"
#include "io/torch_state_dict.h"

namespace focustune::io {

namespace {
float scalar(const io::StateDict& d, const std::string& name) {
  const storage::TensorFile& t = d.at(name);
  if (t.data.size() != 1) fail(ErrorCode::Format, d.path + ": '" + name + "' should hold one value, holds " + t.shape_str());
  return t.data[0];
}
}  // namespace

head::HeadParams load_ace_head(const std::string& path) {
  const io::StateDict d = io::read_torch_state_dict(path);
  const storage::TensorFile* first = d.find("res3_conv1.weight");
  const storage::TensorFile* last = d.find("fc3.weight");
  if (!first || !last || first->shape.size() != 4 || last->shape.size() != 4)
    fail(ErrorCode::Format, path + ": not an ACE head (no 4-d res3_conv1.weight and fc3.weight)");
  head::HeadSpec spec;
  spec.in_channels = uint32_t(first->shape[1]);
  spec.width = uint32_t(first->shape[0]);
  spec.homogeneous = last->shape[0] == 4;
  spec.blocks = 0;
  while (d.find(std::to_string(spec.blocks) + "c0.weight")) ++spec.blocks;
  const bool has_buffers = d.find("max_inv_scale") && d.find("min_inv_scale") && d.find("h_beta");
  if (spec.homogeneous && !has_buffers)
    fail(ErrorCode::Format, path + ": a homogeneous ACE head needs max_inv_scale, min_inv_scale and h_beta");

  std::vector<io::ExpectedTensor> expected;
  std::vector<head::Layer> layers = head::head_layer_shapes(spec);
  for (const head::Layer& l : layers) {
    expected.push_back({l.name + ".weight", {l.out, l.in, 1, 1}});
    expected.push_back({l.name + ".bias", {l.out}});
  }
  expected.push_back({"mean", {1, 3, 1, 1}});
  for (const char* b : {"max_scale", "min_scale", "max_inv_scale", "min_inv_scale", "h_beta"})
    if (d.find(b)) expected.push_back({b, {1}});
  io::require_state_dict(d, expected, "an ACE head");

  if (spec.homogeneous) {
    // The clamps use the stored inverses, exactly as ACE's forward does.
    spec.max_scale = 1.0 / scalar(d, "max_inv_scale");
    spec.min_scale = 1.0 / scalar(d, "min_inv_scale");
    spec.beta_override = scalar(d, "h_beta");
    if (!(spec.beta_override > 0) || !(spec.max_scale > 0) || !(spec.min_scale > 0))
      fail(ErrorCode::Format, path + ": non-positive h_beta or scale buffers");
  }
  head::HeadParams p;
  p.spec = spec;
  for (head::Layer& l : layers) {
    l.weight = d.at(l.name + ".weight").data;
    l.bias = d.at(l.name + ".bias").data;
  }
  p.layers = std::move(layers);
  const storage::TensorFile& mean = d.at("mean");
  p.mean = Eigen::Vector3d(mean.data[0], mean.data[1], mean.data[2]);
  return p;
}

}  // namespace focustune::io
