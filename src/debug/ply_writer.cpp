#include "debug/ply_writer.h"

#include <cstring>

#include "storage/atomic_file.h"

namespace focustune::debug {
namespace {

void put_float(std::string& out, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  for (int i = 0; i < 4; ++i) out += char((bits >> (8 * i)) & 0xff);  // little-endian whatever the host
}

}  // namespace

std::string ply_bytes(const std::vector<ColouredPoint>& points) {
  std::string out =
      "ply\nformat binary_little_endian 1.0\ncomment focustune scene coordinates\nelement vertex " +
      std::to_string(points.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  out.reserve(out.size() + points.size() * 15);
  for (const ColouredPoint& p : points) {
    put_float(out, p.x);
    put_float(out, p.y);
    put_float(out, p.z);
    out += char(p.r);
    out += char(p.g);
    out += char(p.b);
  }
  return out;
}

void write_ply(const std::string& path, const std::vector<ColouredPoint>& points) {
  storage::write_file_atomically(path, ply_bytes(points));
}

}  // namespace focustune::debug
