#pragma once
// What `focustune --version` and ft_version() report: "0.1.0 (REVISION)", the revision being
// `git describe` of the source tree at the last build (cmake/GitRevision.cmake).
namespace focustune {

const char* version_string();

}  // namespace focustune
