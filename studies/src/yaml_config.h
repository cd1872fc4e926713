// Reading a study's YAML configuration with messages that name the file,
// the line and the key (unknown keys are errors: a typo never silently
// keeps a default).
#ifndef MOBMAN_STUDIES_YAML_CONFIG_H_
#define MOBMAN_STUDIES_YAML_CONFIG_H_

#include <yaml-cpp/yaml.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "mobman/model/robot_description.h"

namespace mobman {

/// A YAML configuration file with the unknown-key check and messages that name the file and key.
class YamlConfig {
 public:
  /// Loads path; kind names the file in messages ("uub configuration").
  /// Throws InputError if it cannot be opened, is not valid YAML, gives a
  /// key twice or is empty ("{}" is the file that asks for the defaults).
  YamlConfig(std::string kind, std::string path);
  const YAML::Node& root() const { return root_; }  ///< the parsed file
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

// A configuration schema is one function template that names every section
// and field of an options struct, in the file's order:
//   template <class V, class C> void VisitX(V& v, C& c) {
//     v.section("run", [&] { v.field("duration", c.duration); ... });
//   }
// and each use of the schema is a visitor: SchemaReader reads a YAML file
// into the struct (with the unknown-key check), SchemaJson echoes it
// (config.json), SchemaKeys lists its keys (tests).

/// Reads the sections of `node` into the struct: each section's keys are
/// checked against the schema first (an unknown key is an InputError naming
/// where it is), then every field present is read.
class SchemaReader {
 public:
  /// `where` names `node` in messages ("" for the file's root).
  SchemaReader(const YamlConfig& file, const YAML::Node& node, std::string where)
      : file_(file), node_(node), where_(std::move(where)) {}
  /// Runs the schema twice: the section names for the check, then the read.
  template <class Visit>
  void run(Visit&& visit) {
    std::set<std::string> sections;
    mode_ = kSections;
    names_ = &sections;
    visit(*this);
    file_.CheckKeys(node_, where_, sections);
    mode_ = kRead;
    visit(*this);
  }
  /// A section of the schema.
  template <class Body>
  void section(const char* name, Body&& body) {
    if (mode_ == kSections) {
      names_->insert(name);
      return;
    }
    const YAML::Node n = node_[name];
    if (!n) return;
    const std::string where = where_.empty() ? std::string(name) : where_ + "." + name;
    std::set<std::string> keys;
    mode_ = kFields;
    names_ = &keys;
    body();
    file_.CheckKeys(n, where, keys);
    mode_ = kRead;
    current_ = n;
    current_where_ = where;
    body();
  }
  /// A field of the current section.
  template <class T>
  void field(const char* key, T& out) {
    if (mode_ == kFields) {
      names_->insert(key);
    } else if (mode_ == kRead) {
      file_.Read(current_, key, &out, current_where_);
    }
  }

 private:
  enum Mode { kSections, kFields, kRead };
  const YamlConfig& file_;
  YAML::Node node_;
  std::string where_;
  Mode mode_ = kRead;
  std::set<std::string>* names_ = nullptr;
  YAML::Node current_;
  std::string current_where_;
};

/// The struct as JSON, one object per section, the keys in the schema's order.
class SchemaJson {
 public:
  /// A section of the schema.
  template <class Body>
  void section(const char* name, Body&& body) {
    current_ = nlohmann::ordered_json::object();
    body();
    out_[name] = current_;
  }
  /// A field of the current section.
  template <class T>
  void field(const char* key, const T& value) {
    current_[key] = value;
  }
  /// What was visited.
  const nlohmann::ordered_json& json() const { return out_; }

 private:
  nlohmann::ordered_json out_ = nlohmann::ordered_json::object();
  nlohmann::ordered_json current_;
};

/// Every key of the schema as "section.key", in its order.
class SchemaKeys {
 public:
  /// A section of the schema.
  template <class Body>
  void section(const char* name, Body&& body) {
    section_ = name;
    body();
  }
  /// A field of the current section.
  template <class T>
  void field(const char* key, const T&) {
    keys_.push_back(section_ + "." + key);
  }
  /// What was visited.
  const std::vector<std::string>& keys() const { return keys_; }

 private:
  std::string section_;
  std::vector<std::string> keys_;
};

}  // namespace mobman

#endif  // MOBMAN_STUDIES_YAML_CONFIG_H_
