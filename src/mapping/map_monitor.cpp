#include "mapping/map_monitor.h"

#include "common/error.h"

namespace focustune::mapping {

void MapMonitor::interrupted(const std::string& what, const std::string& after) const {
  fail(ErrorCode::Interrupted, "map: " + what + "; " + out_ + " was not written" + after);
}

}  // namespace focustune::mapping
