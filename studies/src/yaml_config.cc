#include "yaml_config.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>

#include "mobman/model/input_limits.h"

namespace mobman {

YamlConfig::YamlConfig(std::string kind, std::string path)
    : kind_(std::move(kind)), path_(std::move(path)) {
  const std::string text = ReadInputFile(path_, kind_);
  root_ = LoadYaml(text, prefix());
  CheckNotEmpty();
}

YamlConfig::YamlConfig(std::string kind, std::string path, YAML::Node root)
    : kind_(std::move(kind)), path_(std::move(path)), root_(std::move(root)) {
  CheckNotEmpty();
}

bool YamlConfig::AsDouble(const YAML::Node& n, double* out) {
  if (!n.IsScalar()) return false;
  // A finite number from_chars reads whole is one the stream reads to the
  // same double (both round correctly); anything else (a sign '+', .inf,
  // hexadecimal, out of range, trailing text) is left to yaml-cpp itself.
  const std::string& s = n.Scalar();
  double x = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (ec == std::errc() && end == s.data() + s.size() && std::isfinite(x) &&
      (x == 0.0 || std::abs(x) >= std::numeric_limits<double>::min())) {
    *out = x;
    return true;
  }
  try {
    *out = n.as<double>();
    return true;
  } catch (const YAML::Exception&) {
    return false;
  }
}

void YamlConfig::CheckNotEmpty() const {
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
    for (const YAML::Node& e : n) {
      double x = 0.0;
      if (!AsDouble(e, &x)) {
        v.clear();
        break;
      }
      v.push_back(x);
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
