#include "map/map_file.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

#include "common/error.h"
#include "common/parse_number.h"
#include "storage/atomic_file.h"
#include "storage/binary_writer.h"
#include "map/byte_reader.h"
#include "map/embedded_backbone.h"
#include "common/half.h"

namespace focustune::map {

namespace {

constexpr char kMagic[8] = {'F', 'T', 'M', 'A', 'P', 0, 0, 0};
constexpr uint32_t kMeta = 0x4154454d, kHead = 0x44414548, kCluster = 0x54534c43;  // "META" "HEAD" "CLST"
constexpr uint32_t kBackbone = 0x4e424b42, kViews = 0x57454956;                   // "BKBN" "VIEW"

void section(storage::ByteWriter& w, uint32_t tag, const std::string& payload) {
  w.u32(tag);
  w.u64(payload.size());
  w.raw(payload.data(), payload.size());
}

std::string encode_views(const std::vector<ClusterViews>& views) {
  storage::ByteWriter w;
  w.u32(uint32_t(views.size()));
  for (const ClusterViews& v : views) {
    if (v.dims == 0 || v.descriptors.size() % v.dims != 0)
      fail(ErrorCode::InvalidArgument, "map: a cluster's view descriptors do not fill whole rows");
    w.u32(uint32_t(v.frames()));
    w.u32(v.dims);
    for (float x : v.descriptors) {
      if (!std::isfinite(x)) fail(ErrorCode::InvalidArgument, "map: a view descriptor is not finite");
      const uint16_t h = float_to_half(x);
      w.raw(&h, 2);
    }
  }
  return std::move(w.bytes());
}

std::vector<ClusterViews> decode_views(ByteReader& r) {
  std::vector<ClusterViews> views(r.count(8, "clusters' views"));
  for (ClusterViews& v : views) {
    const uint32_t frames = r.u32();
    v.dims = r.u32();
    if (v.dims == 0 || v.dims > 65536) r.bad("implausible view descriptor size " + std::to_string(v.dims));
    const char* p = r.take(size_t(frames) * v.dims * 2, "view descriptors");
    v.descriptors.resize(size_t(frames) * v.dims);
    for (size_t i = 0; i < v.descriptors.size(); ++i) {
      uint16_t h;
      std::memcpy(&h, p + 2 * i, 2);
      v.descriptors[i] = half_to_float(h);
    }
  }
  if (!r.done()) r.bad("trailing bytes in the views section");
  return views;
}

bool same_spec(const head::HeadSpec& a, const head::HeadSpec& b) {
  return a.in_channels == b.in_channels && a.tail_inputs == b.tail_inputs && a.width == b.width && a.blocks == b.blocks &&
         a.homogeneous == b.homogeneous && a.max_scale == b.max_scale && a.min_scale == b.min_scale &&
         a.beta() == b.beta();
}

}  // namespace

std::string encode_map(const Map& m) {
  if (m.clusters.empty()) fail(ErrorCode::InvalidArgument, "map: no heads to write");
  if (!m.views.empty() && m.views.size() != m.clusters.size())
    fail(ErrorCode::InvalidArgument, "map: views of " + std::to_string(m.views.size()) + " clusters for " +
                                         std::to_string(m.clusters.size()) + " heads");
  const head::HeadSpec& spec = m.clusters[0].spec;
  for (const auto& c : m.clusters)
    if (!same_spec(c.spec, spec)) fail(ErrorCode::InvalidArgument, "map: the clusters' heads differ in configuration");

  storage::ByteWriter meta;
  std::map<std::string, std::string> kv = m.metadata;
  kv["backbone"] = m.backbone;
  kv["backbone_hash"] = std::to_string(m.backbone_hash);
  kv["image_height"] = std::to_string(m.image_height);
  kv["gray_mode"] = m.gray_mode;
  meta.u32(uint32_t(kv.size()));
  for (const auto& [k, v] : kv) {
    meta.str(k);
    meta.str(v);
  }
  storage::ByteWriter hs;
  hs.u32(spec.in_channels);
  hs.u32(spec.width);
  hs.u32(spec.blocks);
  hs.u32(spec.homogeneous ? 1 : 0);
  hs.f64(spec.max_scale);
  hs.f64(spec.min_scale);
  hs.f64(spec.beta());
  if (spec.has_tail()) hs.u32(spec.tail_inputs);

  storage::ByteWriter w;
  w.raw(kMagic, 8);
  // The oldest version that holds what this map does: a reader of version 1 reads a map without
  // a tuned tail, and refuses one with it (naming the version) instead of misreading its layers.
  w.u32(spec.has_tail() ? kMapVersion : 1);
  w.u32(uint32_t(2 + m.clusters.size() + (m.embedded_backbone ? 1 : 0) + (m.views.empty() ? 0 : 1)));
  section(w, kMeta, meta.bytes());
  section(w, kHead, hs.bytes());
  const std::vector<head::Layer> shapes = head::head_layer_shapes(spec);
  for (const auto& c : m.clusters) {
    if (const head::Layer* bad = head::first_non_finite_layer(c))
      fail(ErrorCode::InvalidArgument, "map: layer " + bad->name + " holds a non-finite weight");
    storage::ByteWriter cw;
    for (int k = 0; k < 3; ++k) cw.f64(c.mean[k]);
    cw.u32(uint32_t(c.layers.size()));
    for (size_t i = 0; i < c.layers.size(); ++i) {
      const head::Layer& l = c.layers[i];
      if (i >= shapes.size() || l.name != shapes[i].name || l.weight.size() != size_t(l.in) * l.out ||
          l.bias.size() != l.out || l.in != shapes[i].in || l.out != shapes[i].out)
        fail(ErrorCode::InvalidArgument, "map: layer " + l.name + " does not match the head configuration");
      cw.str(l.name);
      for (const std::vector<float>* v : {&l.weight, &l.bias})
        for (float x : *v) {
          const uint16_t h = float_to_half(x);
          cw.raw(&h, 2);
        }
    }
    section(w, kCluster, cw.bytes());
  }
  if (m.embedded_backbone) section(w, kBackbone, encode_backbone_section(*m.embedded_backbone));
  if (!m.views.empty()) section(w, kViews, encode_views(m.views));
  w.checksum();
  return std::move(w.bytes());
}

void write_map(const std::string& path, const Map& map) { storage::write_file_atomically(path, encode_map(map)); }

Map decode_map(const std::string& b, const std::string& name) {
  if (b.size() < 8 + 4 + 4 + 8 || std::memcmp(b.data(), kMagic, 8) != 0)
    fail(ErrorCode::Format, name + ": not a focustune map (no FTMAP header)");
  const size_t body = b.size() - 8;
  uint64_t stored;
  std::memcpy(&stored, b.data() + body, 8);
  ByteReader r(b, 8, body, name);
  const uint32_t version = r.u32();
  if (version > kMapVersion)
    fail(ErrorCode::Format, name + ": map version " + std::to_string(version) + " is newer than this focustune (" +
                                std::to_string(kMapVersion) + "); upgrade focustune");
  if (version == 0) r.bad("map version 0 is invalid");
  if (storage::fnv1a64(b.data(), body) != stored)
    fail(ErrorCode::Format, name + ": checksum mismatch: the file is damaged or truncated");
  const uint32_t sections = r.u32();
  Map m;
  bool have_meta = false, have_head = false;
  head::HeadSpec spec;
  for (uint32_t s = 0; s < sections; ++s) {
    const uint32_t tag = r.u32();
    const uint64_t len = r.u64();
    const size_t start = r.pos();
    r.take(len, "a section");
    ByteReader sr(b, start, start + len, name);
    if (tag == kMeta) {
      const uint32_t n = sr.u32();
      for (uint32_t i = 0; i < n; ++i) {
        std::string k = sr.str();
        m.metadata[k] = sr.str();
      }
      have_meta = true;
    } else if (tag == kHead) {
      spec.in_channels = sr.u32();
      spec.width = sr.u32();
      spec.blocks = sr.u32();
      spec.homogeneous = sr.u32() != 0;
      spec.max_scale = sr.f64();
      spec.min_scale = sr.f64();
      spec.beta_override = sr.f64();
      if (!sr.done()) spec.tail_inputs = sr.u32();  // version 2: a tuned backbone tail
      if (spec.has_tail() && (version < 2 || spec.tail_inputs > 65536 * 9)) sr.bad("implausible backbone tail");
      if (spec.in_channels == 0 || spec.width == 0 || spec.in_channels > 65536 || spec.width > 65536 ||
          spec.blocks > 64 || !(spec.max_scale > 0) || !(spec.min_scale > 0) || !(spec.beta_override > 0))
        sr.bad("implausible head configuration");
      have_head = true;
    } else if (tag == kCluster) {
      if (!have_head) sr.bad("a cluster before the head configuration");
      head::HeadParams h;
      h.spec = spec;
      for (int k = 0; k < 3; ++k) h.mean[k] = sr.f64();
      h.layers = head::head_layer_shapes(spec);
      if (sr.u32() != h.layers.size()) sr.bad("the cluster's layer count does not match the head configuration");
      for (head::Layer& l : h.layers) {
        if (sr.str() != l.name) sr.bad("expected layer " + l.name);
        for (std::vector<float>* v : {&l.weight, &l.bias}) {
          // The section must hold the values before they are allocated: a damaged head
          // configuration may ask for billions.
          const size_t n = v == &l.weight ? size_t(l.in) * l.out : l.out;
          const char* p = sr.take(n * 2, ("the weights of layer " + l.name).c_str());
          v->resize(n);
          for (size_t i = 0; i < v->size(); ++i) {
            uint16_t hv;
            std::memcpy(&hv, p + 2 * i, 2);
            (*v)[i] = half_to_float(hv);
          }
        }
      }
      if (!sr.done()) sr.bad("trailing bytes in a cluster section");
      m.clusters.push_back(std::move(h));
    } else if (tag == kBackbone) {
      if (m.embedded_backbone) sr.bad("a second embedded backbone");
      m.embedded_backbone = decode_backbone_section(sr);
    } else if (tag == kViews) {
      if (!m.views.empty()) sr.bad("a second views section");
      m.views = decode_views(sr);
    }  // unknown sections are skipped
  }
  if (!r.done()) r.bad("trailing bytes after the last section");
  if (!have_meta || !have_head || m.clusters.empty()) fail(ErrorCode::Format, name + ": incomplete map (missing sections)");
  if (!m.views.empty() && m.views.size() != m.clusters.size())
    fail(ErrorCode::Format, name + ": views of " + std::to_string(m.views.size()) + " clusters for " +
                                std::to_string(m.clusters.size()) + " heads");
  auto take = [&](const char* key) {
    auto it = m.metadata.find(key);
    if (it == m.metadata.end()) fail(ErrorCode::Format, name + ": map metadata lacks '" + key + "'");
    std::string v = it->second;
    m.metadata.erase(it);
    return v;
  };
  m.backbone = take("backbone");
  m.gray_mode = take("gray_mode");
  auto unsigned_value = [&](const char* key, uint64_t max) {
    const std::string v = take(key);
    const Parsed<uint64_t> x = parse_unsigned(v);
    if (!x || x.value > max)
      fail(ErrorCode::Format, name + ": map metadata '" + key + "' is '" + v + "', expected an integer in 0.." +
                                  std::to_string(max));
    return x.value;
  };
  m.backbone_hash = unsigned_value("backbone_hash", UINT64_MAX);
  m.image_height = uint32_t(unsigned_value("image_height", 8192));
  if (m.image_height < 8) fail(ErrorCode::Format, name + ": map metadata 'image_height' is below 8 rows");
  return m;
}

Map read_map(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(ErrorCode::Io, path + ": cannot open: " + std::strerror(errno));
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) fail(ErrorCode::Io, path + ": read error");
  return decode_map(bytes, path);
}

}  // namespace focustune::map
