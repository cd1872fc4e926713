// Reading a study's YAML configuration with messages that name the file,
// the line and the key (unknown keys are errors: a typo never silently
// keeps a default).
#ifndef MOBMAN_STUDIES_YAML_CONFIG_H_
#define MOBMAN_STUDIES_YAML_CONFIG_H_

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "mobman/model/errors.h"
#include "mobman/model/format.h"

namespace mobman {

/// A YAML configuration file with the unknown-key check and messages that name the file and key.
class YamlConfig {
 public:
  /// Loads path; kind names the file in messages ("uub configuration").
  /// Throws InputError if it cannot be opened, is not valid YAML, gives a
  /// key twice or is empty ("{}" is the file that asks for the defaults).
  YamlConfig(std::string kind, std::string path);
  /// A file's content already parsed by LoadYaml (its text checked there),
  /// e.g. a sweep point's configuration built in memory: `path` names it in
  /// messages, its lines are those of the nodes it was built from.
  YamlConfig(std::string kind, std::string path, YAML::Node root);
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
    const YAML::Node v = n[key];  // one lookup: a mapping's keys are searched in turn
    if (!v) return;
    try {
      if constexpr (std::is_same_v<T, double>) {
        if (!AsDouble(v, out)) throw YAML::BadConversion(v.Mark());
      } else {
        *out = v.as<T>();
      }
    } catch (const YAML::Exception&) {
      throw InputError(prefix() + ", line " + std::to_string(v.Mark().line + 1) + ": " +
                       (where.empty() ? std::string(key) : where + "." + key) +
                       " has the wrong type or is not a number");
    }
  }

  /// n as a number, as yaml-cpp's as<double> reads it (false where that
  /// throws); a plain decimal number is read without its string stream
  /// (the stream's construction was a quarter of a sweep's checks).
  static bool AsDouble(const YAML::Node& n, double* out);
  /// The list of min_size to max_size numbers n must be; throws naming
  /// where (a dotted key) and the line otherwise.
  std::vector<double> Numbers(const YAML::Node& n, const std::string& where, size_t min_size,
                              size_t max_size) const;
  /// "<kind> '<path>'", how messages name the file.
  std::string prefix() const { return kind_ + " '" + path_ + "'"; }
  const std::string& path() const { return path_; }  ///< the file, as given

 private:
  void CheckNotEmpty() const;
  std::string kind_, path_;
  YAML::Node root_;
};

// A configuration schema is one function template that names every field
// and section of an options struct, in the file's order:
//   template <class V, class C> void VisitX(V& v, C& c) {
//     v.field("trials", c.trials);                 // a key of the file's root
//     v.section("run", [&] { v.field("duration", c.duration); ... });
//   }
// Sections nest (a section's body may open sections). Some keys need more
// than a value: v.range(key, lo, hi) is a key whose value is the list
// [lo, hi]; v.list(key, values, min, max) a list of min to max numbers
// (a std::vector<double> or an Eigen::VectorXd); a std::optional<double>
// field is absent, null or the word "estimate" for "no value" (echoed as
// "estimated"); v.external(key) is a key the caller reads and echoes itself
// (data such as a world's obstacles): the schema owns its name, so the
// unknown-key check knows it, and the echo keeps its place (null until the
// caller fills it).
// Each use of the schema is a visitor: SchemaReader reads a YAML file into
// the struct (with the unknown-key check), SchemaJson echoes it
// (config.json), SchemaKeys lists its keys (the defaults tests).

/// Reads `node` into the struct: the keys of every mapping are checked
/// against the schema first (an unknown key is an InputError naming where it
/// is), then every field present is read.
class SchemaReader {
 public:
  /// `where` names `node` in messages ("" for the file's root).
  SchemaReader(const YamlConfig& file, const YAML::Node& node, std::string where)
      : file_(file), where_(std::move(where)) {
    current_.reset(node);
  }
  /// Reads the mapping the reader was made with: visit(reader) runs the schema.
  template <class Visit>
  void run(Visit&& visit) {
    Scope([&] { visit(*this); });
  }
  /// A section of the schema: a mapping under `name`.
  template <class Body>
  void section(const char* name, Body&& body) {
    if (names_) {
      names_->insert(name);
      return;
    }
    const YAML::Node n = current_[name];
    if (!n) return;
    // reset, not assignment: assigning a yaml-cpp node that refers into a
    // tree rebinds that part of the tree.
    YAML::Node parent;
    parent.reset(current_);
    const std::string parent_where = where_;
    current_.reset(n);
    where_ = where_.empty() ? std::string(name) : where_ + "." + name;
    Scope(body);
    current_.reset(parent);
    where_ = parent_where;
  }
  /// A field of the current section (or of the root).
  template <class T>
  void field(const char* key, T& out) {
    if (names_) {
      names_->insert(key);
    } else {
      file_.Read(current_, key, &out, where_);
    }
  }
  /// A field that may be left to the study ("estimate", null or absent).
  void field(const char* key, std::optional<double>& out) {
    if (names_) {
      names_->insert(key);
      return;
    }
    const YAML::Node n = current_[key];
    if (!n || n.IsNull()) return;
    if (n.IsScalar() && n.as<std::string>() == "estimate") {
      out.reset();
      return;
    }
    double v = 0.0;
    file_.Read(current_, key, &v, where_);
    out = v;
  }
  /// A key whose value is the list [lo, hi].
  void range(const char* key, double& lo, double& hi) {
    if (names_) {
      names_->insert(key);
      return;
    }
    std::vector<double> v = {lo, hi};
    file_.Read(current_, key, &v, where_);
    if (v.size() != 2)
      throw InputError(file_.prefix() + ", line " + std::to_string(current_[key].Mark().line + 1) +
                       ": " + (where_.empty() ? std::string(key) : where_ + "." + key) +
                       " must be [min, max]");
    lo = v[0];
    hi = v[1];
  }
  /// A key whose value is a list of min_size to max_size numbers.
  void list(const char* key, std::vector<double>& out, size_t min_size, size_t max_size) {
    if (names_) {
      names_->insert(key);
      return;
    }
    const YAML::Node n = current_[key];
    if (!n) return;
    const std::vector<double> v = file_.Numbers(
        n, where_.empty() ? std::string(key) : where_ + "." + key, min_size, max_size);
    out = v;
  }
  /// The same into an Eigen vector.
  void list(const char* key, Eigen::VectorXd& out, size_t min_size, size_t max_size) {
    std::vector<double> v(out.data(), out.data() + out.size());
    list(key, v, min_size, max_size);
    if (!names_) out = Eigen::Map<const Eigen::VectorXd>(v.data(), Eigen::Index(v.size()));
  }
  /// A key the caller reads itself.
  void external(const char* key) {
    if (names_) names_->insert(key);
  }

 private:
  // Checks the current mapping's keys, then reads it.
  template <class Body>
  void Scope(Body&& body) {
    std::set<std::string> keys;
    names_ = &keys;
    body();
    names_ = nullptr;
    file_.CheckKeys(current_, where_, keys);
    body();
  }
  const YamlConfig& file_;
  YAML::Node current_;
  std::string where_;
  std::set<std::string>* names_ = nullptr;  ///< non-null while collecting keys
};

/// The struct as JSON, one object per section, the keys in the schema's order.
class SchemaJson {
 public:
  /// A section of the schema.
  template <class Body>
  void section(const char* name, Body&& body) {
    nlohmann::ordered_json parent = std::move(current_);
    current_ = nlohmann::ordered_json::object();
    body();
    parent[name] = std::move(current_);
    current_ = std::move(parent);
  }
  /// A field of the current section (or of the root).
  template <class T>
  void field(const char* key, const T& value) {
    current_[key] = value;
  }
  /// A field that may be left to the study.
  void field(const char* key, const std::optional<double>& value) {
    current_[key] = value ? nlohmann::ordered_json(*value) : nlohmann::ordered_json("estimated");
  }
  /// A key whose value is the list [lo, hi].
  void range(const char* key, double lo, double hi) { current_[key] = {lo, hi}; }
  /// A list of numbers.
  void list(const char* key, const std::vector<double>& v, size_t, size_t) { current_[key] = v; }
  /// A list of numbers held in an Eigen vector.
  void list(const char* key, const Eigen::VectorXd& v, size_t, size_t) {
    current_[key] = std::vector<double>(v.data(), v.data() + v.size());
  }
  /// A key the caller echoes itself: null keeps its place.
  void external(const char* key) { current_[key] = nullptr; }
  /// What was visited.
  const nlohmann::ordered_json& json() const { return current_; }

 private:
  nlohmann::ordered_json current_ = nlohmann::ordered_json::object();
};

/// Every key of the schema as "section.key" ("a.b.key" in nested
/// sections, "key" at the root), in its order.
class SchemaKeys {
 public:
  /// A section of the schema.
  template <class Body>
  void section(const char* name, Body&& body) {
    const std::string parent = prefix_;
    prefix_ += std::string(name) + ".";
    body();
    prefix_ = parent;
  }
  /// A field of the current section (or of the root).
  template <class T>
  void field(const char* key, const T&) {
    keys_.push_back(prefix_ + key);
  }
  /// A key whose value is the list [lo, hi].
  void range(const char* key, double, double) { keys_.push_back(prefix_ + key); }
  /// A list of numbers.
  template <class T>
  void list(const char* key, const T&, size_t, size_t) {
    keys_.push_back(prefix_ + key);
  }
  /// A key the caller reads itself.
  void external(const char* key) { keys_.push_back(prefix_ + key); }
  /// What was visited.
  const std::vector<std::string>& keys() const { return keys_; }

 private:
  std::string prefix_;
  std::vector<std::string> keys_;
};

}  // namespace mobman

#endif  // MOBMAN_STUDIES_YAML_CONFIG_H_
