#include "yaml_config.h"

#include <fstream>

#include "mobman/model/input_limits.h"

namespace mobman {

YamlConfig::YamlConfig(std::string kind, std::string path)
    : kind_(std::move(kind)), path_(std::move(path)) {
  const std::string text = ReadInputFile(path_, kind_);
  try {
    root_ = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(prefix() + ", line " + std::to_string(e.mark.line + 1) +
                     ": not valid YAML: " + e.msg);
  }
}

void YamlConfig::CheckKeys(const YAML::Node& n, const std::string& where,
                           const std::set<std::string>& keys) const {
  if (!n.IsMap()) throw InputError(prefix() + ": " + where + " must be a mapping");
  for (const auto& kv : n) {
    if (!kv.first.IsScalar()) {
      throw InputError(prefix() + ", line " + std::to_string(kv.first.Mark().line + 1) + ": " +
                       (where.empty() ? std::string("a key") : "a key of " + where) +
                       " is not a name");
    }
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
