#include "synthetic_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

#include <Eigen/Geometry>

#include "common/error.h"
#include "common/random.h"

namespace focustune::test {

namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
constexpr double kTexelsPerMetre = 100;  // 1 cm texels: about a pixel at 1.5 m in these images

// Streams of the scene seed, so textures, blobs and SfM points never share draws.
constexpr uint64_t kNoiseStream = 1, kBlobStream = 2, kColourStream = 3;

double lattice(uint64_t seed, uint64_t face, uint64_t octave, int64_t x, int64_t y, uint64_t channel) {
  CounterRng r(seed, kNoiseStream, face * 64 + octave * 4 + channel, (uint64_t(x) << 32) ^ uint64_t(y));
  return r.uniform();
}

// Value noise with smoothstep interpolation: smooth at the period's scale, no periodicity.
double value_noise(uint64_t seed, uint64_t face, uint64_t octave, uint64_t channel, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = int64_t(fx), iy = int64_t(fy);
  double ax = x - fx, ay = y - fy;
  ax = ax * ax * (3 - 2 * ax);
  ay = ay * ay * (3 - 2 * ay);
  const double v00 = lattice(seed, face, octave, ix, iy, channel), v10 = lattice(seed, face, octave, ix + 1, iy, channel);
  const double v01 = lattice(seed, face, octave, ix, iy + 1, channel);
  const double v11 = lattice(seed, face, octave, ix + 1, iy + 1, channel);
  return (v00 * (1 - ax) + v10 * ax) * (1 - ay) + (v01 * (1 - ax) + v11 * ax) * ay;
}

// A face's texture: multi-octave value noise under a few hundred random discs and rotated
// rectangles of random colour and size (3-24 cm). Their overlaps give corners and blobs at many
// scales, all different, which is what a keypoint descriptor needs to tell places apart.
void paint_texture(SyntheticRoom::Face& f, uint64_t seed, uint64_t face) {
  f.tex_w = uint32_t(std::ceil(f.u.norm() * kTexelsPerMetre));
  f.tex_h = uint32_t(std::ceil(f.v.norm() * kTexelsPerMetre));
  f.texels.assign(size_t(f.tex_w) * f.tex_h * 3, 0.0f);
  CounterRng cr(seed, kColourStream, face);
  Eigen::Vector3d base(0.25 + 0.5 * cr.uniform(), 0.25 + 0.5 * cr.uniform(), 0.25 + 0.5 * cr.uniform());
  const double periods[] = {64, 24, 9, 3.5};
  const double amplitudes[] = {0.35, 0.25, 0.15, 0.08};
  for (uint32_t y = 0; y < f.tex_h; ++y)
    for (uint32_t x = 0; x < f.tex_w; ++x) {
      double lum = 0;
      for (int o = 0; o < 4; ++o)
        lum += amplitudes[o] * (value_noise(seed, face, o, 0, x / periods[o], y / periods[o]) - 0.5);
      float* t = &f.texels[(size_t(y) * f.tex_w + x) * 3];
      for (int c = 0; c < 3; ++c) {
        const double chroma = 0.15 * (value_noise(seed, face, 1, c + 1, x / 40.0, y / 40.0) - 0.5);
        t[c] = float(std::clamp(base[c] + lum + chroma, 0.0, 1.0));
      }
    }

  const double area = f.u.norm() * f.v.norm();
  const uint32_t blobs = uint32_t(area * 30);
  CounterRng br(seed, kBlobStream, face);
  for (uint32_t b = 0; b < blobs; ++b) {
    const double cx = br.uniform() * f.tex_w, cy = br.uniform() * f.tex_h;
    const double r = 3.0 * std::pow(8.0, br.uniform());  // texels, log-uniform in [3, 24]
    const bool disc = br.uniform() < 0.5;
    const double aspect = 0.4 + 0.6 * br.uniform();
    const double angle = br.uniform() * kPi;
    const double ca = std::cos(angle), sa = std::sin(angle);
    const double value = br.uniform();
    Eigen::Vector3d colour;
    for (int c = 0; c < 3; ++c) colour[c] = std::clamp(value + 0.4 * (br.uniform() - 0.5), 0.0, 1.0);
    const int x0 = std::max(0, int(cx - r - 2)), x1 = std::min(int(f.tex_w) - 1, int(cx + r + 2));
    const int y0 = std::max(0, int(cy - r - 2)), y1 = std::min(int(f.tex_h) - 1, int(cy + r + 2));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
        const double px = ca * dx + sa * dy, py = (-sa * dx + ca * dy) / aspect;
        // Signed distance to the edge in texels, inside negative; a one-texel ramp anti-aliases.
        const double d = disc ? std::sqrt(px * px + py * py) - r : std::max(std::abs(px), std::abs(py)) - r;
        const double cover = std::clamp(0.5 - d, 0.0, 1.0);
        if (cover <= 0) continue;
        float* t = &f.texels[(size_t(y) * f.tex_w + x) * 3];
        for (int c = 0; c < 3; ++c) t[c] = float(t[c] * (1 - cover) + colour[c] * cover);
      }
  }
}

SyntheticRoom::Face face(const Eigen::Vector3d& origin, const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  SyntheticRoom::Face f;
  f.origin = origin;
  f.u = u;
  f.v = v;
  f.normal = u.cross(v);
  f.u_dual = u / u.squaredNorm();
  f.v_dual = v / v.squaredNorm();
  return f;
}

// The five visible faces of a box standing on the floor (y = y_floor), x in [x0, x1], z in
// [z0, z1], top at y_top.
void add_box(std::vector<SyntheticRoom::Face>& out, double x0, double x1, double z0, double z1, double y_top,
             double y_floor) {
  using V = Eigen::Vector3d;
  const double h = y_floor - y_top;
  out.push_back(face(V(x0, y_top, z0), V(x1 - x0, 0, 0), V(0, 0, z1 - z0)));  // top
  out.push_back(face(V(x0, y_top, z0), V(x1 - x0, 0, 0), V(0, h, 0)));        // z = z0
  out.push_back(face(V(x0, y_top, z1), V(x1 - x0, 0, 0), V(0, h, 0)));        // z = z1
  out.push_back(face(V(x0, y_top, z0), V(0, 0, z1 - z0), V(0, h, 0)));        // x = x0
  out.push_back(face(V(x1, y_top, z0), V(0, 0, z1 - z0), V(0, h, 0)));        // x = x1
}

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  f.close();
  if (!f) fail(ErrorCode::Io, "synthetic scene: cannot write '" + path.string() + "'");
}

std::string frame_stem(size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "frame-%06zu", i);
  return buf;
}

uint32_t crc32(const std::string& bytes, size_t from) {
  uint32_t c = 0xffffffffu;
  for (size_t i = from; i < bytes.size(); ++i) {
    c ^= uint8_t(bytes[i]);
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

void put_be32(std::string& s, uint32_t v) {
  for (int k = 3; k >= 0; --k) s += char((v >> (8 * k)) & 0xff);
}

void png_chunk(std::string& out, const char* type, const std::string& data) {
  put_be32(out, uint32_t(data.size()));
  const size_t start = out.size();
  out += type;
  out += data;
  put_be32(out, crc32(out, start));
}

}  // namespace

SyntheticRoom::SyntheticRoom(uint64_t seed) {
  using V = Eigen::Vector3d;
  // The room: x, z in [-2, 2], y in [-1.5, 1.5] (y down: floor at +1.5).
  faces_.push_back(face(V(-2, 1.5, -2), V(4, 0, 0), V(0, 0, 4)));    // floor
  faces_.push_back(face(V(-2, -1.5, -2), V(4, 0, 0), V(0, 0, 4)));   // ceiling
  faces_.push_back(face(V(-2, -1.5, 2), V(4, 0, 0), V(0, 3, 0)));    // z = +2
  faces_.push_back(face(V(-2, -1.5, -2), V(4, 0, 0), V(0, 3, 0)));   // z = -2
  faces_.push_back(face(V(2, -1.5, -2), V(0, 0, 4), V(0, 3, 0)));    // x = +2
  faces_.push_back(face(V(-2, -1.5, -2), V(0, 0, 4), V(0, 3, 0)));   // x = -2
  // A low box and a tall one, away from the camera ring, for occlusions and depth steps.
  add_box(faces_, 1.0, 1.7, -1.7, -0.9, 0.7, 1.5);
  add_box(faces_, -1.6, -1.1, 0.9, 1.5, 0.2, 1.5);
  for (size_t i = 0; i < faces_.size(); ++i) paint_texture(faces_[i], seed, i);
}

double SyntheticRoom::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector3f* rgb) const {
  double best = std::numeric_limits<double>::infinity();
  const Face* hit = nullptr;
  double ha = 0, hb = 0;
  for (const Face& f : faces_) {
    const double denom = d.dot(f.normal);
    if (std::abs(denom) < 1e-12) continue;
    const double t = (f.origin - o).dot(f.normal) / denom;
    if (!(t > 1e-9) || t >= best) continue;
    const Eigen::Vector3d w = o + t * d - f.origin;
    const double a = w.dot(f.u_dual), b = w.dot(f.v_dual);
    if (a < 0 || a > 1 || b < 0 || b > 1) continue;
    best = t;
    hit = &f;
    ha = a;
    hb = b;
  }
  if (rgb && hit) {
    // Bilinear lookup, texel centres at +0.5, clamped at the edges.
    const double x = std::clamp(ha * hit->tex_w - 0.5, 0.0, hit->tex_w - 1.0);
    const double y = std::clamp(hb * hit->tex_h - 0.5, 0.0, hit->tex_h - 1.0);
    const uint32_t x0 = uint32_t(x), y0 = uint32_t(y);
    const uint32_t x1 = std::min(x0 + 1, hit->tex_w - 1), y1 = std::min(y0 + 1, hit->tex_h - 1);
    const float ax = float(x - x0), ay = float(y - y0);
    auto at = [&](uint32_t xx, uint32_t yy) {
      const float* t = &hit->texels[(size_t(yy) * hit->tex_w + xx) * 3];
      return Eigen::Vector3f(t[0], t[1], t[2]);
    };
    *rgb = (at(x0, y0) * (1 - ax) + at(x1, y0) * ax) * (1 - ay) + (at(x0, y1) * (1 - ax) + at(x1, y1) * ax) * ay;
  }
  return best;
}

std::vector<uint8_t> SyntheticRoom::render(const geometry::Pose& camera_to_world, const geometry::Intrinsics& K,
                                           uint32_t width, uint32_t height, uint32_t supersample) const {
  const Eigen::Matrix3d R = camera_to_world.topLeftCorner<3, 3>();
  const Eigen::Vector3d C = camera_to_world.topRightCorner<3, 1>();
  const uint32_t ss = std::max(1u, supersample);
  std::vector<uint8_t> out(size_t(width) * height * 3);
  auto rows = [&](uint32_t first, uint32_t step) {
    for (uint32_t y = first; y < height; y += step)
      for (uint32_t x = 0; x < width; ++x) {
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        for (uint32_t sy = 0; sy < ss; ++sy)
          for (uint32_t sx = 0; sx < ss; ++sx) {
            // Continuous pixel coordinates (geometry/camera.h): pixel x covers [x, x + 1).
            const double px = x + (sx + 0.5) / ss, py = y + (sy + 0.5) / ss;
            const Eigen::Vector3d d = (R * Eigen::Vector3d((px - K.cx) / K.fx, (py - K.cy) / K.fy, 1)).normalized();
            Eigen::Vector3f c = Eigen::Vector3f::Zero();
            cast(C, d, &c);
            sum += c;
          }
        sum /= float(ss * ss);
        for (int c = 0; c < 3; ++c)
          out[(size_t(y) * width + x) * 3 + c] = uint8_t(std::lround(std::clamp(sum[c], 0.0f, 1.0f) * 255));
      }
  };
  // Rows interleaved over the cores; each pixel is computed the same way whatever the count.
  const uint32_t threads = std::clamp(std::thread::hardware_concurrency(), 1u, 8u);
  std::vector<std::thread> pool;
  for (uint32_t k = 1; k < threads; ++k) pool.emplace_back(rows, k, threads);
  rows(0, threads);
  for (std::thread& t : pool) t.join();
  return out;
}

std::vector<Eigen::Vector3d> SyntheticRoom::sample_points(uint32_t count, uint64_t seed) const {
  std::vector<double> cumulative;
  double total = 0;
  for (const Face& f : faces_) cumulative.push_back(total += f.u.cross(f.v).norm());
  CounterRng r(seed, 0x706f696e7473ull);  // "points"
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(count);
  for (uint32_t i = 0; i < count; ++i) {
    const double pick = r.uniform() * total;
    const size_t k = std::min<size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin(),
                                      faces_.size() - 1);
    const Face& f = faces_[k];
    const double a = r.uniform(), b = r.uniform();
    pts.push_back(f.origin + a * f.u + b * f.v);
  }
  return pts;
}

geometry::Pose synthetic_pose(double t) {
  // A third of the ring: the views overlap well and the head has a few walls to learn, not the
  // whole room, which a tiny budget could not.
  const double th = -0.25 * kPi + (2 * kPi / 3) * t;
  const double w = 2 * kPi * t;  // the wobbles' phase
  const double radius = 0.55 + 0.15 * std::sin(2 * w);
  const Eigen::Vector3d centre(radius * std::cos(th), 0.15 * std::sin(1.5 * w), radius * std::sin(th));
  // Inwards, across the room: the ring's centre (the head's mean, as the mean camera centre) is
  // in front of every camera, so the initial predictions are valid ones, as in real scenes.
  const double yaw = th + kPi + 0.3 * std::sin(w);
  const double pitch = 0.3 * std::sin(2 * w + 1);  // > 0 looks down (y is down)
  const double roll = 0.12 * std::sin(3 * w);
  const Eigen::Vector3d z(std::cos(pitch) * std::cos(yaw), std::sin(pitch), std::cos(pitch) * std::sin(yaw));
  const Eigen::Vector3d down(0, 1, 0);
  const Eigen::Vector3d x0 = down.cross(z).normalized();
  const Eigen::Vector3d y0 = z.cross(x0);
  // Roll turns the image axes about the optical axis.
  const Eigen::Vector3d x = std::cos(roll) * x0 + std::sin(roll) * y0;
  const Eigen::Vector3d y = z.cross(x);
  geometry::Pose p = geometry::Pose::Identity();
  p.block<3, 1>(0, 0) = x;
  p.block<3, 1>(0, 1) = y;
  p.block<3, 1>(0, 2) = z;
  p.topRightCorner<3, 1>() = centre;
  return p;
}

std::string encode_png_rgb(const std::vector<uint8_t>& rgb, uint32_t width, uint32_t height) {
  std::string raw;
  raw.reserve(size_t(height) * (size_t(width) * 3 + 1));
  for (uint32_t y = 0; y < height; ++y) {
    raw += char(0);  // filter: none
    raw.append(reinterpret_cast<const char*>(&rgb[size_t(y) * width * 3]), size_t(width) * 3);
  }
  // zlib stream of stored (uncompressed) deflate blocks.
  std::string z = "\x78\x01";
  for (size_t at = 0; at < raw.size() || at == 0;) {
    const size_t n = std::min<size_t>(65535, raw.size() - at);
    const bool last = at + n == raw.size();
    z += char(last ? 1 : 0);
    z += char(n & 0xff);
    z += char(n >> 8);
    z += char(~n & 0xff);
    z += char((~n >> 8) & 0xff);
    z.append(raw, at, n);
    at += n;
    if (last) break;
  }
  uint32_t a = 1, b = 0;
  for (unsigned char c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  put_be32(z, (b << 16) | a);

  std::string ihdr;
  put_be32(ihdr, width);
  put_be32(ihdr, height);
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8-bit RGB, deflate, no filter, no interlace
  std::string png = "\x89PNG\r\n\x1a\n";
  png_chunk(png, "IHDR", ihdr);
  png_chunk(png, "IDAT", z);
  png_chunk(png, "IEND", "");
  return png;
}

SyntheticScene write_synthetic_scene(const std::string& root, const SyntheticSceneOptions& o) {
  const SyntheticRoom room(o.seed);
  SyntheticScene scene;
  scene.root = root;
  scene.K = o.K;
  scene.width = o.width;
  scene.height = o.height;
  for (uint32_t i = 0; i < o.mapping_frames; ++i) scene.train_poses.push_back(synthetic_pose(double(i) / o.mapping_frames));
  // Held-out views halfway between two mapping views, spread over the whole ring.
  for (uint32_t j = 0; j < o.test_frames; ++j) {
    const uint32_t k = uint32_t(uint64_t(j) * o.mapping_frames / std::max(1u, o.test_frames));
    scene.test_poses.push_back(synthetic_pose((k + 0.5) / o.mapping_frames));
  }

  const geometry::Intrinsics& K = o.K;
  const std::string calibration = number(K.fx) + " 0 " + number(K.cx) + "\n0 " + number(K.fy) + " " +
                                  number(K.cy) + "\n0 0 1\n";
  auto write_split = [&](const std::string& dir, const std::vector<geometry::Pose>& poses) {
    for (const char* sub : {"rgb", "poses", "calibration"}) fs::create_directories(fs::path(dir) / sub);
    for (size_t i = 0; i < poses.size(); ++i) {
      const std::string stem = frame_stem(i);
      const std::vector<uint8_t> rgb = room.render(poses[i], K, o.width, o.height, o.supersample);
      write_text(fs::path(dir) / "rgb" / (stem + ".color.png"), encode_png_rgb(rgb, o.width, o.height));
      std::string pose;
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) pose += number(poses[i](r, c)) + (c == 3 ? "\n" : " ");
      write_text(fs::path(dir) / "poses" / (stem + ".pose.txt"), pose);
      write_text(fs::path(dir) / "calibration" / (stem + ".calibration.txt"), calibration);
    }
  };
  write_split(scene.train(), scene.train_poses);
  write_split(scene.test(), scene.test_poses);

  // The COLMAP model: one PINHOLE camera, the mapping images with their world-to-camera poses,
  // and the points each image sees (in front, inside the frame, not hidden by nearer geometry).
  const std::vector<Eigen::Vector3d> points = room.sample_points(o.points, o.seed);
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> tracks(points.size());  // (image id, 2D index)
  std::string images = "# IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME\n# POINTS2D[] as (X, Y, POINT3D_ID)\n";
  for (size_t i = 0; i < scene.train_poses.size(); ++i) {
    const geometry::Pose& p = scene.train_poses[i];
    const Eigen::Matrix3d r_wc = p.topLeftCorner<3, 3>().transpose();
    const Eigen::Vector3d c = p.topRightCorner<3, 1>();
    const Eigen::Vector3d t = -r_wc * c;
    const Eigen::Quaterniond q(r_wc);
    const uint32_t image_id = uint32_t(i + 1);
    images += std::to_string(image_id) + " " + number(q.w()) + " " + number(q.x()) + " " + number(q.y()) + " " +
              number(q.z()) + " " + number(t.x()) + " " + number(t.y()) + " " + number(t.z()) + " 1 " +
              frame_stem(i) + ".color.png\n";
    std::string obs;
    uint32_t index = 0;
    for (size_t k = 0; k < points.size(); ++k) {
      const Eigen::Vector3d xc = r_wc * points[k] + t;
      if (xc.z() < 0.05) continue;
      const double u = K.fx * xc.x() / xc.z() + K.cx, v = K.fy * xc.y() / xc.z() + K.cy;
      if (u < 0 || v < 0 || u >= o.width || v >= o.height) continue;
      const double dist = (points[k] - c).norm();
      if (room.cast(c, (points[k] - c) / dist) < dist * (1 - 1e-6) - 1e-6) continue;
      obs += (obs.empty() ? "" : " ") + number(u) + " " + number(v) + " " + std::to_string(k + 1);
      tracks[k].push_back({image_id, index++});
    }
    scene.observations += index;
    images += obs + "\n";
  }
  std::string pts = "# POINT3D_ID X Y Z R G B ERROR TRACK[] as (IMAGE_ID, POINT2D_IDX)\n";
  for (size_t k = 0; k < points.size(); ++k) {
    if (tracks[k].empty()) continue;  // COLMAP keeps no point without a track
    pts += std::to_string(k + 1) + " " + number(points[k].x()) + " " + number(points[k].y()) + " " +
           number(points[k].z()) + " 128 128 128 0.5";
    for (const auto& [im, idx] : tracks[k]) pts += " " + std::to_string(im) + " " + std::to_string(idx);
    pts += "\n";
  }
  fs::create_directories(scene.sfm());
  write_text(fs::path(scene.sfm()) / "cameras.txt",
             "# CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]\n1 PINHOLE " + std::to_string(o.width) + " " +
                 std::to_string(o.height) + " " + number(K.fx) + " " + number(K.fy) + " " + number(K.cx) + " " +
                 number(K.cy) + "\n");
  write_text(fs::path(scene.sfm()) / "images.txt", images);
  write_text(fs::path(scene.sfm()) / "points3D.txt", pts);
  return scene;
}

}  // namespace focustune::test
