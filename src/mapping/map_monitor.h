#pragma once
// How the caller follows and stops a mapping run (MapOptions' callbacks), as every step uses it,
// and the message an interrupted run ends with.
#include <functional>
#include <string>

#include "mapping/map_options.h"

namespace focustune::mapping {

class MapMonitor {
 public:
  explicit MapMonitor(const MapOptions& o) : progress_(o.progress), stop_(o.stop_requested), out_(o.out) {}

  bool stop_requested() const { return stop_ && stop_(); }
  void report(const MapProgress& p) const {
    if (progress_) progress_(p);
  }
  const std::string& out() const { return out_; }  // the map file the run writes
  // Error(Interrupted): "map: <what>; MAP was not written<after>".
  [[noreturn]] void interrupted(const std::string& what, const std::string& after = "") const;

 private:
  std::function<void(const MapProgress&)> progress_;
  std::function<bool()> stop_;
  std::string out_;
};

}  // namespace focustune::mapping
