#include "eval/segments.h"

#include <cctype>
#include <cstddef>
#include <optional>

#include "common/error.h"

namespace focustune::eval {

namespace {

std::string folder_of(const std::string& name) {
  const size_t slash = name.find_last_of('/');
  return slash == std::string::npos ? "" : name.substr(0, slash);
}

// The last run of digits in the file name ("frame-000123.color.jpg" -> 123).
std::optional<unsigned long long> frame_number(const std::string& name) {
  const size_t start = name.find_last_of('/') == std::string::npos ? 0 : name.find_last_of('/') + 1;
  size_t end = std::string::npos, begin = std::string::npos;
  for (size_t i = name.size(); i-- > start;) {
    if (std::isdigit(static_cast<unsigned char>(name[i]))) {
      if (end == std::string::npos) end = i + 1;
      begin = i;
    } else if (end != std::string::npos) {
      break;
    }
  }
  if (end == std::string::npos || end - begin > 18) return std::nullopt;
  return std::stoull(name.substr(begin, end - begin));
}

bool starts_segment(const std::vector<std::string>& names, size_t i, size_t segment_frames) {
  if (i == 0) return true;
  if (segment_frames > 0) return i % segment_frames == 0;
  if (folder_of(names[i]) != folder_of(names[i - 1])) return true;
  const auto a = frame_number(names[i - 1]), b = frame_number(names[i]);
  return a.has_value() != b.has_value() || (a && *b != *a + 1);
}

}  // namespace

std::vector<SegmentRange> segment_ranges(const std::vector<std::string>& names, size_t segment_frames) {
  std::vector<SegmentRange> out;
  for (size_t i = 0; i < names.size(); ++i) {
    if (starts_segment(names, i, segment_frames)) out.push_back({i, i});
    out.back().end = i + 1;
  }
  return out;
}

std::vector<SegmentAccuracy> segment_accuracy(const std::vector<std::string>& names,
                                              const std::vector<PoseError>& errors, size_t segment_frames) {
  if (names.size() != errors.size())
    fail(ErrorCode::Internal, "segment_accuracy: " + std::to_string(names.size()) + " names for " +
                                  std::to_string(errors.size()) + " errors");
  std::vector<SegmentAccuracy> out;
  for (const SegmentRange& r : segment_ranges(names, segment_frames)) {
    const std::vector<PoseError> part(errors.begin() + static_cast<std::ptrdiff_t>(r.begin),
                                      errors.begin() + static_cast<std::ptrdiff_t>(r.end));
    out.push_back({names[r.begin], names[r.end - 1], summarize(part)});
  }
  return out;
}

const SegmentAccuracy* worst_segment(const std::vector<SegmentAccuracy>& segments) {
  const SegmentAccuracy* worst = nullptr;
  for (const SegmentAccuracy& s : segments)
    if (!worst || s.accuracy.pct_10cm_5deg < worst->accuracy.pct_10cm_5deg ||
        (s.accuracy.pct_10cm_5deg == worst->accuracy.pct_10cm_5deg &&
         s.accuracy.pct_5cm_5deg < worst->accuracy.pct_5cm_5deg))
      worst = &s;
  return worst;
}

}  // namespace focustune::eval
