#include "yaml_config.h"

#include <fstream>

#include "mobman/model/input_limits.h"

namespace mobman {

YamlConfig::YamlConfig(std::string kind, std::string path)
    : kind_(std::move(kind)), path_(std::move(path)) {
  const std::string text = ReadInputFile(path_, kind_);
  root_ = LoadYaml(text, prefix());
  // An empty file is a mistake more often than a wish for the defaults
  // (a truncated copy, the wrong file): the defaults are asked for by
  // leaving out the option, or by "{}".
  if (!root_ || root_.IsNull()) {
    throw InputError(prefix() +
                     ": is empty; leave out the option to run the defaults, or write {} in it");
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

std::vector<double> YamlConfig::Numbers(const YAML::Node& n, const std::string& where,
                                        size_t min_size, size_t max_size) const {
  std::vector<double> v;
  if (n.IsSequence()) {
    try {
      v = n.as<std::vector<double>>();
    } catch (const YAML::Exception&) {
      v.clear();
    }
  }
  if (v.size() < min_size || v.size() > max_size) {
    throw InputError(prefix() + ", line " + std::to_string(n.Mark().line + 1) + ": " + where +
                     " must be a list of " +
                     (min_size == max_size
                          ? std::to_string(min_size)
                          : std::to_string(min_size) + " to " + std::to_string(max_size)) +
                     " numbers");
  }
  return v;
}

}  // namespace mobman
