#include "agglo/base/version.hpp"

namespace agglo {

std::string_view version() {
  return AGGLO_VERSION;
}

std::string version_text() {
  return std::string(version()) + " (commit " + std::string(commit()) + ")";
}

}  // namespace agglo
