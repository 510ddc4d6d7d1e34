#include "reference_backbones.h"

#include <cmath>
#include <map>
#include <stdexcept>

#include "backbone/ace_encoder.h"
#include "common/numeric.h"
#include "cpu_reference/conv2d.h"
#include "cpu_reference/copy_window.h"
#include "cpu_reference/elementwise.h"
#include "cpu_reference/normalize_reduce.h"
#include "cpu_reference/pool_resize.h"
#include "weights/architecture.h"

namespace focustune::test {

namespace {

struct Map {
  std::vector<float> v;
  uint32_t c, h, w;
};

Map conv(const weights::ConvLayer& l, const Map& x) {
  cpu_reference::Conv2dShape s;
  s.in_channels = x.c;
  s.height = x.h;
  s.width = x.w;
  s.out_channels = uint32_t(l.out_channels());
  s.kernel_h = s.kernel_w = uint32_t(l.kernel());
  s.stride_h = s.stride_w = uint32_t(l.stride);
  s.pad_h = s.pad_w = uint32_t(l.pad);
  if (uint32_t(l.in_channels()) != x.c) throw std::runtime_error("reference: channel mismatch at " + l.name);
  return {cpu_reference::conv2d(s, x.v, l.weight.data, l.bias.data, l.relu), s.out_channels, s.out_height(), s.out_width()};
}

Map add(const Map& a, const Map& b) { return {cpu_reference::add(a.v, b.v, false), a.c, a.h, a.w}; }

const weights::ConvLayer& find(const std::vector<weights::ConvLayer>& layers, const std::string& name) {
  for (const auto& l : layers)
    if (l.name == name) return l;
  throw std::runtime_error("reference: no layer " + name);
}

weights::ConvLayer random_layer(const std::string& name, int cin, int cout, int k, int stride, bool relu, uint32_t seed) {
  weights::ConvLayer l;
  l.name = name;
  l.weight.name = name + ".weight";
  l.weight.shape = {cout, cin, k, k};
  const float bound = std::sqrt(6.0f / float(cin * k * k));  // He-uniform keeps ReLU stacks at unit scale
  l.weight.data = random_vector(size_t(cout) * cin * k * k, seed, -bound, bound);
  l.bias.name = name + ".bias";
  l.bias.shape = {cout};
  l.bias.data = random_vector(size_t(cout), seed + 1, -0.1f, 0.1f);
  l.stride = stride;
  l.pad = k / 2;
  l.relu = relu;
  return l;
}

}  // namespace

std::vector<float> reference_xfeat(const weights::XFeatWeights& wts, const std::vector<float>& gray, uint32_t h,
                                   uint32_t w, bool multiscale) {
  const auto& L = wts.layers;
  const auto norm = cpu_reference::instance_norm(gray, 1, h * w, wts.instance_norm_epsilon);
  const uint32_t hp = (h + 31) / 32 * 32, wp = (w + 31) / 32 * 32;
  const Map x{cpu_reference::copy_window(norm, 1, h, w, hp, wp, 0, 0), 1, hp, wp};
  Map b1 = conv(find(L, "block1.3"), conv(find(L, "block1.2"), conv(find(L, "block1.1"), conv(find(L, "block1.0"), x))));
  const Map pooled{cpu_reference::avg_pool2d(x.v, 1, hp, wp, 4, 4), 1, hp / 4, wp / 4};
  Map x2 = add(b1, conv(find(L, "skip1"), pooled));
  x2 = conv(find(L, "block2.1"), conv(find(L, "block2.0"), x2));
  const Map x3 = conv(find(L, "block3.2"), conv(find(L, "block3.1"), conv(find(L, "block3.0"), x2)));
  const Map x4 = conv(find(L, "block4.2"), conv(find(L, "block4.1"), conv(find(L, "block4.0"), x3)));
  const Map x5 = conv(find(L, "block5.3"),
                      conv(find(L, "block5.2"), conv(find(L, "block5.1"), conv(find(L, "block5.0"), x4))));
  const Map up4{cpu_reference::resize_bilinear(x4.v, 64, x4.h, x4.w, x3.h, x3.w), 64, x3.h, x3.w};
  const Map up5{cpu_reference::resize_bilinear(x5.v, 64, x5.h, x5.w, x3.h, x3.w), 64, x3.h, x3.w};
  if (multiscale) {
    std::vector<float> out;
    for (const Map* m : {&x3, &up4, &up5}) {
      const auto crop = cpu_reference::copy_window(m->v, 64, m->h, m->w, (h + 7) / 8, (w + 7) / 8, 0, 0);
      out.insert(out.end(), crop.begin(), crop.end());
    }
    return out;
  }
  Map f = add(add(x3, up4), up5);
  f = conv(find(L, "fusion.2"), conv(find(L, "fusion.1"), conv(find(L, "fusion.0"), f)));
  return cpu_reference::copy_window(f.v, 64, f.h, f.w, (h + 7) / 8, (w + 7) / 8, 0, 0);
}

std::vector<float> reference_ace_encoder(const std::vector<weights::ConvLayer>& L, const std::vector<float>& gray,
                                         uint32_t h, uint32_t w) {
  Map r{gray, 1, h, w};
  for (const char* n : {"conv1", "conv2", "conv3", "conv4"}) r = conv(find(L, n), r);
  r = add(r, conv(find(L, "res1_conv3"), conv(find(L, "res1_conv2"), conv(find(L, "res1_conv1"), r))));
  const Map y = conv(find(L, "res2_conv3"), conv(find(L, "res2_conv2"), conv(find(L, "res2_conv1"), r)));
  return add(conv(find(L, "res2_skip"), r), y).v;
}

weights::XFeatWeights random_xfeat_weights(uint32_t seed) {
  weights::XFeatWeights w;
  for (const auto& s : weights::xfeat_layer_specs())
    w.layers.push_back(random_layer(s.name, s.in_channels, s.out_channels, s.kernel, s.stride, s.relu, seed++ * 7919));
  return w;
}

std::vector<weights::ConvLayer> random_ace_encoder_weights(uint32_t seed) {
  std::vector<weights::ConvLayer> out;
  for (const auto& s : weights::ace_encoder_layer_specs())
    out.push_back(random_layer(s.name, s.in_channels, s.out_channels, s.kernel, s.stride, s.relu, seed++ * 104729));
  return out;
}

}  // namespace focustune::test
