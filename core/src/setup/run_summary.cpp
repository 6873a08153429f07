#include "agglo/setup/run_summary.hpp"

#include <string_view>

namespace agglo {

nlohmann::json RunSummary::to_json() const {
  nlohmann::json j = {{"peak_found", peak_found},
                      {"mean_radius_convention", mean_radius_convention}};
  for (const auto& [name, field] : kNumbers)
    j[name] = this->*field;
  for (const auto& [name, field] : kCounts)
    j[name] = this->*field;
  if (threads > 0) j["threads"] = threads;
  for (const auto& [name, value] : liquid.items())
    if (name != "liquid_volume") j["liquid_" + name] = value;
  return j;
}

RunSummary RunSummary::from_json(const nlohmann::json& j) {
  RunSummary s;
  if (!j.is_object()) return s;
  const auto found = j.find("peak_found");
  s.peak_found = found != j.end() && found->is_boolean() && found->get<bool>();
  const auto convention = j.find("mean_radius_convention");
  if (convention != j.end() && convention->is_string())
    s.mean_radius_convention = convention->get<std::string>();
  for (const auto& [name, field] : kNumbers) {
    const auto v = j.find(name);
    if (v != j.end() && v->is_number()) s.*field = v->get<double>();
  }
  for (const auto& [name, field] : kCounts) {
    const auto v = j.find(name);
    if (v != j.end() && v->is_number_unsigned()) s.*field = v->get<std::uint64_t>();
  }
  const auto threads = j.find("threads");
  if (threads != j.end() && threads->is_number_integer()) s.threads = threads->get<int>();
  constexpr std::string_view prefix = "liquid_";
  for (const auto& [name, value] : j.items())
    if (name.starts_with(prefix) && name != "liquid_volume" && name != "liquid_audit_max_rel_error")
      s.liquid[name.substr(prefix.size())] = value;
  return s;
}

}  // namespace agglo
