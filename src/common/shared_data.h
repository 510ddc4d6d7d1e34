#pragma once
// Where the data and weights that do not live in the repository are found (the XFeat weights,
// datasets): a flag, else $FOCUSTUNE_SHARED, else the `shared` folder beside the source tree,
// else ../shared relative to the working directory.
#include <string>

namespace focustune {

std::string shared_root(const std::string& flag = "");

// `relative` under shared_root(flag); Error(Io) naming every place looked at when it is not there.
std::string find_shared_file(const std::string& relative, const std::string& flag = "");

}  // namespace focustune
