// Reading a study's YAML configuration with messages that name the file,
// the line and the key (unknown keys are errors: a typo never silently
// keeps a default).
#ifndef MOBMAN_STUDIES_YAML_CONFIG_H_
#define MOBMAN_STUDIES_YAML_CONFIG_H_

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>

#include "mobman/model/robot_description.h"

namespace mobman {

/// A YAML configuration file with the unknown-key check and messages that name the file and key.
class YamlConfig {
 public:
  /// Loads path; kind names the file in messages ("uub configuration").
  /// Throws InputError if it cannot be opened, is not valid YAML, gives a
  /// key twice or is empty ("{}" is the file that asks for the defaults).
  YamlConfig(std::string kind, std::string path);
  const YAML::Node& root() const { return root_; }
  /// Throws unless n is a mapping whose keys are all in keys.
  void CheckKeys(const YAML::Node& n, const std::string& where,
                 const std::set<std::string>& keys) const;
  /// Runs read(), turning a yaml-cpp exception (a value of another kind
  /// where a name, a list or a map was expected) into InputError naming the
  /// file and the line: what a reader throws is InputError only.
  template <typename F>
  static auto Guarded(const std::string& what, F&& read) -> decltype(read()) {
    try {
      return read();
    } catch (const YAML::Exception& e) {
      throw InputError(
          what + (e.mark.is_null() ? std::string() : ", line " + std::to_string(e.mark.line + 1)) +
          ": " + e.msg);
    }
  }
  /// Reads n[key] into out if present; throws naming where.key and its line.
  template <typename T>
  void Read(const YAML::Node& n, const char* key, T* out, const std::string& where) const {
    if (!n[key]) return;
    try {
      *out = n[key].as<T>();
    } catch (const YAML::Exception&) {
      throw InputError(prefix() + ", line " + std::to_string(n[key].Mark().line + 1) + ": " +
                       (where.empty() ? std::string(key) : where + "." + key) +
                       " has the wrong type or is not a number");
    }
  }

 private:
  std::string prefix() const { return kind_ + " '" + path_ + "'"; }
  std::string kind_, path_;
  YAML::Node root_;
};

}  // namespace mobman

#endif  // MOBMAN_STUDIES_YAML_CONFIG_H_
