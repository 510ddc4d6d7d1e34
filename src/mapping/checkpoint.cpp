#include "mapping/checkpoint.h"

#include <cmath>
#include <cstring>

#include "common/error.h"
#include "storage/atomic_file.h"
#include "storage/binary_writer.h"
#include "storage/text_lines.h"

namespace focustune::mapping {

namespace {

constexpr char kMagic[8] = {'F', 'T', 'C', 'K', 'P', 'T', 0, 0};

template <class T>
std::vector<T> read_array(storage::BinaryReader& r, const char* what) {
  const uint64_t n = r.read<uint64_t>(what);
  // Checked before allocating: a damaged count could ask for terabytes.
  if (n > r.remaining() / sizeof(T))
    r.fail(std::string(what) + " holds " + std::to_string(n) + " values, more than the file's remaining " +
           std::to_string(r.remaining()) + " bytes");
  std::vector<T> v(n);
  if (n) r.read_bytes(v.data(), n * sizeof(T), what);
  return v;
}

std::string read_string(storage::BinaryReader& r, const char* what) {
  const uint32_t n = r.read<uint32_t>(what);
  if (n > r.remaining()) r.fail(std::string(what) + " runs past the end");
  std::string s(n, '\0');
  r.read_bytes(s.data(), n, what);
  return s;
}

}  // namespace

std::string encode_checkpoint(const MapCheckpoint& c) {
  storage::ByteWriter w;
  w.raw(kMagic, 8);
  w.u32(kCheckpointVersion);
  w.u32(uint32_t(c.settings.size()));
  for (const auto& [k, v] : c.settings) {
    w.str(k);
    w.str(v);
  }
  w.u32(uint32_t(c.buffer_hashes.size()));
  for (uint64_t h : c.buffer_hashes) w.u64(h);
  w.f64(c.train_seconds);
  w.u32(uint32_t(c.heads.size()));
  for (const train::TrainingProgress& h : c.heads) {
    w.array(h.history.loss);
    w.array(h.history.valid);
    w.array(h.state.params);
    w.array(h.state.m);
    w.array(h.state.v);
  }
  w.checksum();
  return std::move(w.bytes());
}

void write_checkpoint(const std::string& path, const MapCheckpoint& c) {
  storage::write_file_atomically(path, encode_checkpoint(c));
}

MapCheckpoint read_checkpoint(const std::string& path) { return decode_checkpoint(storage::read_whole_file(path), path); }

MapCheckpoint decode_checkpoint(std::string data, const std::string& path) {
  if (data.size() < 8 + 4 + 8 || std::memcmp(data.data(), kMagic, 8) != 0)
    fail(ErrorCode::Format, path + ": not a focustune training checkpoint (no FTCKPT header)");
  const size_t body = data.size() - 8;
  uint64_t stored;
  std::memcpy(&stored, data.data() + body, 8);
  const uint64_t actual = storage::fnv1a64(data.data(), body);
  uint32_t version;
  std::memcpy(&version, data.data() + 8, 4);
  if (version > kCheckpointVersion)
    fail(ErrorCode::Format, path + ": checkpoint version " + std::to_string(version) +
                                " is newer than this focustune's (" + std::to_string(kCheckpointVersion) + ")");
  if (actual != stored) fail(ErrorCode::Format, path + ": checksum mismatch: the checkpoint is damaged or truncated");
  data.resize(body);
  storage::BinaryReader r(path, std::move(data));
  char magic[8];
  r.read_bytes(magic, 8, "the header");
  if (r.read<uint32_t>("the version") == 0) r.fail("checkpoint version 0 is invalid");
  MapCheckpoint c;
  const uint32_t n = r.read<uint32_t>("the settings count");
  for (uint32_t i = 0; i < n; ++i) {
    std::string k = read_string(r, "a setting's name");
    std::string v = read_string(r, "a setting's value");
    // The writer writes them sorted (a std::map): anything else is a damaged or forged file.
    if (!c.settings.empty() && !(c.settings.rbegin()->first < k))
      r.fail("setting '" + k + "' is repeated or out of order");
    c.settings.emplace_hint(c.settings.end(), std::move(k), std::move(v));
  }
  const uint32_t clusters = r.read<uint32_t>("the cluster count");
  if (clusters > r.remaining() / 8) r.fail("more buffer hashes than the file holds");
  for (uint32_t i = 0; i < clusters; ++i) c.buffer_hashes.push_back(r.read<uint64_t>("a buffer hash"));
  c.train_seconds = r.read<double>("the training seconds");
  if (!(c.train_seconds >= 0) || !std::isfinite(c.train_seconds)) r.fail("the training seconds are not a duration");
  const uint32_t heads = r.read<uint32_t>("the head count");
  if (heads > clusters) r.fail(std::to_string(heads) + " heads for " + std::to_string(clusters) + " clusters");
  for (uint32_t i = 0; i < heads; ++i) {
    train::TrainingProgress h;
    h.history.loss = read_array<double>(r, "a head's losses");
    h.history.valid = read_array<double>(r, "a head's valid shares");
    h.state.params = read_array<float>(r, "a head's weights");
    h.state.m = read_array<float>(r, "a head's first Adam moments");
    h.state.v = read_array<float>(r, "a head's second Adam moments");
    if (h.history.valid.size() != h.history.loss.size())
      r.fail("head " + std::to_string(i) + " has " + std::to_string(h.history.loss.size()) + " losses but " +
             std::to_string(h.history.valid.size()) + " valid shares");
    if (h.state.m.size() != h.state.params.size() || h.state.v.size() != h.state.params.size())
      r.fail("head " + std::to_string(i) + "'s Adam moments do not match its " +
             std::to_string(h.state.params.size()) + " weights");
    c.heads.push_back(std::move(h));
  }
  if (r.remaining() != 0) r.fail("trailing bytes after the last head");
  return c;
}

void check_same_settings(const std::string& path, const std::map<std::string, std::string>& saved,
                         const std::map<std::string, std::string>& now) {
  const auto differs = [&](const std::string& key, const std::string& was, const std::string& is) {
    const std::string same = key == "focustune" ? "resume with the build that wrote it" : "run with the same settings to resume";
    fail(ErrorCode::InvalidArgument, "map: " + path + " was written by a run with " + key + " = " + was +
                                         ", this run has " + is + ": " + same +
                                         ", or delete the checkpoint to start over");
  };
  for (const auto& [k, v] : now) {
    auto it = saved.find(k);
    if (it == saved.end())
      differs(k, "(not set)", v);
    else if (it->second != v)
      differs(k, it->second, v);
  }
  for (const auto& [k, v] : saved)
    if (!now.count(k)) differs(k, v, "(not set)");
}

}  // namespace focustune::mapping
