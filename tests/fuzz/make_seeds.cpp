// Writes the fuzz targets' seed corpora into <out>/<target>/: small valid files of every format,
// cut from the shared data where it is there (the 7-Scenes COLMAP model, the NVM samples, XFeat's
// .onnx, the reference head.pt) and made by the writers otherwise. Seeds stay far below the
// fuzzers' -max_len so mutations explore the structure rather than bulk data.
//   fuzz_make_seeds OUT_DIR [SHARED_DIR]
#include <onnx/onnx_pb.h>
#include <zip.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "fuzz_input.h"
#include "head/head_spec.h"
#include "io/pose_file.h"
#include "storage/text_lines.h"
#include "map/map_file.h"
#include "mapping/checkpoint.h"
#include "torch_pt_writer.h"

namespace fs = std::filesystem;
using namespace focustune;

namespace {

fs::path g_out;

void put(const std::string& target, const std::string& name, const std::string& bytes) {
  fs::create_directories(g_out / target);
  std::ofstream f(g_out / target / name, std::ios::binary);
  f.write(bytes.data(), std::streamsize(bytes.size()));
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// ---- map ----

void map_seeds() {
  for (uint32_t blocks : {0u, 1u}) {
    head::HeadSpec spec;
    spec.in_channels = 8;
    spec.width = blocks ? 16 : 8;
    spec.blocks = blocks;
    spec.homogeneous = blocks == 1;
    map::Map m;
    m.backbone = "xfeat";
    m.backbone_hash = 0x1234;
    m.metadata["scene"] = "seed";
    m.clusters = {head::init_head(spec, 1), head::init_head(spec, 2)};
    m.clusters[1].mean = Eigen::Vector3d(1, 2, 3);
    put("fuzz_map", "blocks" + std::to_string(blocks) + ".map", map::encode_map(m));
  }
}

// ---- training checkpoint ----

void checkpoint_seeds() {
  mapping::MapCheckpoint c;
  c.settings = {{"batch", "256"}, {"epochs", "2"}, {"sampling", "focus"}};
  c.buffer_hashes = {0x0123456789abcdefull, 7};
  c.train_seconds = 12.5;
  for (int h = 0; h < 2; ++h) {
    train::TrainingProgress p;
    p.history.loss = {19.0, 11.5, 4.25};
    p.history.valid = {0.0, 0.25, 0.5};
    p.state.params = {0.5f, -1.0f, 2.0f, 0.25f};
    p.state.m = {0.01f, 0.02f, 0.0f, -0.01f};
    p.state.v = {1e-6f, 2e-6f, 0.0f, 1e-7f};
    c.heads.push_back(p);
  }
  put("fuzz_checkpoint", "two-heads.ckpt", mapping::encode_checkpoint(c));
  c.heads.resize(1);
  c.heads[0].history = {};
  put("fuzz_checkpoint", "one-head-no-iterations.ckpt", mapping::encode_checkpoint(c));
}

// ---- COLMAP: a consistent subset of the shared model, as text and as binary ----

struct Obs {
  double x, y;
  int64_t id;
};
struct Img {
  uint32_t id;
  double q[4], t[3];
  uint32_t camera;
  std::string name;
  std::vector<Obs> obs;
};
struct Pt {
  uint64_t id;
  double xyz[3];
  int rgb[3];
  double error;
  std::vector<std::pair<uint32_t, uint32_t>> track;
};

int colmap_model_id(const std::string& name) {
  static const std::map<std::string, int> ids = {{"SIMPLE_PINHOLE", 0}, {"PINHOLE", 1}, {"SIMPLE_RADIAL", 2},
                                                 {"RADIAL", 3},         {"OPENCV", 4}};
  auto it = ids.find(name);
  return it == ids.end() ? -1 : it->second;
}

template <typename T>
void bin(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}

void colmap_seed(const fs::path& sfm, size_t n_images, size_t n_points2d, const std::string& tag) {
  // cameras.txt is tiny: kept whole.
  std::string cam_txt = slurp(sfm / "cameras.txt"), cam_bin;
  {
    std::istringstream in(cam_txt);
    std::string line;
    std::vector<std::string> cams;
    while (std::getline(in, line))
      if (!line.empty() && line[0] != '#') cams.push_back(line);
    bin<uint64_t>(cam_bin, cams.size());
    for (const std::string& c : cams) {
      std::istringstream f(c);
      int32_t id;
      std::string model;
      uint64_t w, h;
      f >> id >> model >> w >> h;
      bin<int32_t>(cam_bin, id);
      bin<int32_t>(cam_bin, colmap_model_id(model));
      bin(cam_bin, w);
      bin(cam_bin, h);
      double p;
      while (f >> p) bin(cam_bin, p);
    }
  }
  std::vector<Img> images;
  {
    std::ifstream in(sfm / "images.txt");
    std::string line;
    while (images.size() < n_images && std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      Img im;
      std::istringstream f(line);
      f >> im.id >> im.q[0] >> im.q[1] >> im.q[2] >> im.q[3] >> im.t[0] >> im.t[1] >> im.t[2] >> im.camera;
      std::getline(f >> std::ws, im.name);
      std::getline(in, line);
      std::istringstream p(line);
      Obs o;
      while (im.obs.size() < n_points2d && p >> o.x >> o.y >> o.id) im.obs.push_back(o);
      images.push_back(im);
    }
  }
  std::map<uint32_t, size_t> kept;  // image id -> its 2D point count
  std::set<int64_t> wanted;
  for (const Img& im : images) {
    kept[im.id] = im.obs.size();
    for (const Obs& o : im.obs)
      if (o.id >= 0) wanted.insert(o.id);
  }
  std::vector<Pt> points;
  {
    std::ifstream in(sfm / "points3D.txt");
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream f(line);
      Pt pt;
      f >> pt.id;
      if (!wanted.count(int64_t(pt.id))) continue;
      f >> pt.xyz[0] >> pt.xyz[1] >> pt.xyz[2] >> pt.rgb[0] >> pt.rgb[1] >> pt.rgb[2] >> pt.error;
      uint32_t a, b;
      while (f >> a >> b)
        if (kept.count(a) && b < kept[a]) pt.track.emplace_back(a, b);
      points.push_back(pt);
    }
  }
  std::set<int64_t> have;
  for (const Pt& p : points) have.insert(int64_t(p.id));

  std::ostringstream it, pt;
  it.precision(17);
  pt.precision(17);
  std::string img_bin, pt_bin;
  it << "# Image list with two lines of data per image:\n";
  bin<uint64_t>(img_bin, images.size());
  for (Img& im : images) {
    it << im.id;
    for (double v : im.q) it << ' ' << v;
    for (double v : im.t) it << ' ' << v;
    it << ' ' << im.camera << ' ' << im.name << '\n';
    bin(img_bin, im.id);
    for (double v : im.q) bin(img_bin, v);
    for (double v : im.t) bin(img_bin, v);
    bin(img_bin, im.camera);
    img_bin += im.name;
    img_bin.push_back('\0');
    bin<uint64_t>(img_bin, im.obs.size());
    for (size_t k = 0; k < im.obs.size(); ++k) {
      Obs& o = im.obs[k];
      if (!have.count(o.id)) o.id = -1;
      it << (k ? " " : "") << o.x << ' ' << o.y << ' ' << o.id;
      bin(img_bin, o.x);
      bin(img_bin, o.y);
      bin(img_bin, o.id);
    }
    it << '\n';
  }
  pt << "# 3D point list with one line of data per point:\n";
  bin<uint64_t>(pt_bin, points.size());
  for (const Pt& p : points) {
    pt << p.id << ' ' << p.xyz[0] << ' ' << p.xyz[1] << ' ' << p.xyz[2] << ' ' << p.rgb[0] << ' ' << p.rgb[1] << ' '
       << p.rgb[2] << ' ' << p.error;
    for (auto [a, b] : p.track) pt << ' ' << a << ' ' << b;
    pt << '\n';
    bin(pt_bin, p.id);
    for (double v : p.xyz) bin(pt_bin, v);
    for (int c : p.rgb) bin<uint8_t>(pt_bin, uint8_t(c));
    bin(pt_bin, p.error);
    bin<uint64_t>(pt_bin, p.track.size());
    for (auto [a, b] : p.track) {
      bin(pt_bin, a);
      bin(pt_bin, b);
    }
  }
  put("fuzz_colmap_text", tag + ".txt3", fuzz::join_parts({cam_txt, it.str(), pt.str()}));
  put("fuzz_colmap_binary", tag + ".bin3", fuzz::join_parts({cam_bin, img_bin, pt_bin}));
}

// ---- ONNX: XFeat whole, and XFeat with every initialiser cut to a few values ----

void onnx_seeds(const fs::path& onnx_path) {
  const std::string bytes = slurp(onnx_path);
  if (bytes.empty()) return;
  put("fuzz_onnx", "xfeat.onnx", bytes);
  onnx::ModelProto m;
  if (!m.ParseFromString(bytes)) return;
  for (onnx::TensorProto& t : *m.mutable_graph()->mutable_initializer()) {
    if (t.data_type() != onnx::TensorProto::FLOAT || t.raw_data().size() <= 16) continue;
    t.clear_dims();
    t.add_dims(4);
    t.set_raw_data(t.raw_data().substr(0, 16));
  }
  put("fuzz_onnx", "xfeat_small_weights.onnx", m.SerializeAsString());
  m.mutable_graph()->clear_initializer();
  put("fuzz_onnx", "xfeat_no_weights.onnx", m.SerializeAsString());
}

// ---- .pt ----

std::string zip_record(const fs::path& archive, const std::string& suffix) {
  int err = 0;
  zip_t* z = zip_open(archive.c_str(), ZIP_RDONLY, &err);
  if (!z) return {};
  std::string out;
  for (zip_int64_t i = 0; i < zip_get_num_entries(z, 0); ++i) {
    const std::string name = zip_get_name(z, zip_uint64_t(i), 0);
    if (name.size() < suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    zip_stat_t st;
    zip_stat_index(z, zip_uint64_t(i), 0, &st);
    zip_file_t* f = zip_fopen_index(z, zip_uint64_t(i), 0);
    out.resize(st.size);
    zip_fread(f, out.data(), st.size);
    zip_fclose(f);
  }
  zip_discard(z);
  return out;
}

void torch_seeds(const fs::path& shared) {
  using test::PtTensor;
  using test::PtType;
  std::vector<std::vector<PtTensor>> dicts;
  dicts.push_back({{"w", {2, 2}, {1, 2, 3, 4}}, {"b", {2}, {5, 6}, PtType::F16}});
  dicts.push_back({{"d", {3}, {1, 2, 3}, PtType::F64}, {"i", {2}, {7, 8}, PtType::I64}, {"s", {}, {9}}});
  {
    PtTensor t{"view", {2, 2}, {}};
    t.storage = {0, 1, 2, 3, 4, 5, 6, 7};
    t.strides = {1, 3};
    t.storage_offset = 1;
    t.storage_key = "k";
    PtTensor u = t;
    u.name = "same";
    u.strides = {2, 1};
    dicts.push_back({t, u});
  }
  for (size_t k = 0; k < dicts.size(); ++k) {
    const std::string path = fuzz::scratch_dir() + "/seed.pt";
    test::write_torch_pt(path, dicts[k]);
    put("fuzz_torch", "raw" + std::to_string(k) + ".pt", std::string(1, '\0') + slurp(path));
    put("fuzz_torch", "pickle" + std::to_string(k) + ".pkl", std::string(1, '\1') + test::state_dict_pickle(dicts[k]));
  }
  const std::string head_pickle = zip_record(shared / "reference/ace-xfeat-uniform/head.pt", "/data.pkl");
  if (!head_pickle.empty()) put("fuzz_torch", "ace_head.pkl", std::string(1, '\1') + head_pickle);
}

// ---- poses ----

void pose_seeds(const fs::path& shared) {
  std::ifstream in(shared / "reference/ace-xfeat-uniform/poses_test.txt");
  std::string line, head;
  for (int k = 0; k < 20 && std::getline(in, line); ++k) head += line + "\n";
  if (!head.empty()) put("fuzz_pose", "ace_poses.txt", head);
  io::PoseRecord r;
  r.name = "seq-01/frame-000000.color.png";
  r.camera_to_world.topRightCorner<3, 1>() = Eigen::Vector3d(0.5, -1, 2);
  r.rotation_error_deg = 1.5;
  r.translation_error_m = 0.02;
  r.inliers = 1234;
  put("fuzz_pose", "written.txt", "# comment\n" + io::format_pose_record(r) + "\n\n" + io::format_pose_record(r) + "\r\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: fuzz_make_seeds OUT_DIR [SHARED_DIR]\n";
    return 2;
  }
  g_out = argv[1];
  const fs::path shared = argc > 2 ? argv[2] : "";
  try {
    map_seeds();
    checkpoint_seeds();
    pose_seeds(shared);
    torch_seeds(shared);
    const fs::path sfm = shared / "data/7scenes_redkitchen/sfm";
    if (fs::exists(sfm / "images.txt")) {
      colmap_seed(sfm, 1, 30, "redkitchen1");
      colmap_seed(sfm, 3, 60, "redkitchen3");
    }
    for (const char* name : {"aachen_cvpr2018_db.nvm", "aachen_two_parts.nvm"})
      if (fs::exists(shared / "formats/nvm" / name)) put("fuzz_nvm", name, slurp(shared / "formats/nvm" / name));
    onnx_seeds(shared / "weights/xfeat/xfeat.onnx");
  } catch (const std::exception& e) {
    std::cerr << "fuzz_make_seeds: " << e.what() << "\n";
    return 1;
  }
  fs::remove_all(fuzz::scratch_dir());
  return 0;
}
