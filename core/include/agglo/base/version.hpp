#pragma once
// Which Agglo this is: the project's version (CMakeLists.txt, CHANGELOG.md) and the commit the
// build was made from, for `--version` and for every run's run.json.
#include <string>
#include <string_view>

namespace agglo {

// The release, e.g. "0.2.0".
std::string_view version();
// `git describe --always --dirty` of the source tree at build time ("unknown" outside git).
std::string_view commit();
// "0.2.0 (commit 1a2b3c4d5e6f)": what `--version` prints after the app's name.
std::string version_text();

}  // namespace agglo
