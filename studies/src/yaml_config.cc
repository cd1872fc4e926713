#include "yaml_config.h"

#include <fstream>

namespace mobman {

YamlConfig::YamlConfig(std::string kind, std::string path)
    : kind_(std::move(kind)), path_(std::move(path)) {
  std::ifstream in(path_);
  if (!in) throw InputError(prefix() + ": cannot be opened");
  try {
    root_ = YAML::LoadFile(path_);
  } catch (const YAML::Exception& e) {
    throw InputError(prefix() + ", line " + std::to_string(e.mark.line + 1) +
                     ": not valid YAML: " + e.msg);
  }
}

void YamlConfig::CheckKeys(const YAML::Node& n, const std::string& where,
                           const std::set<std::string>& keys) const {
  if (!n.IsMap()) throw InputError(prefix() + ": " + where + " must be a mapping");
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (!keys.count(k)) {
      std::string list;
      for (const auto& s : keys) list += (list.empty() ? "" : ", ") + s;
      throw InputError(prefix() + ", line " + std::to_string(kv.first.Mark().line + 1) +
                       ": unknown key '" + (where.empty() ? k : where + "." + k) +
                       "'; expected one of " + list);
    }
  }
}

}  // namespace mobman
