// One schema per options struct (yaml_config.h): for every study's
// configuration and the scenario file, the tests below are written once
// against the schema, with no list of fields: the shipped file is the
// defaults and names the schema's keys in its order, every key of the schema
// reaches its own field (and no other), and an unknown key is refused.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "accuracy.h"
#include "excite.h"
#include "idloop.h"
#include "scenario.h"
#include "support/test_support.h"
#include "uub.h"
#include "yaml_config.h"

namespace mobman {
namespace {

using ::testing::HasSubstr;
using Json = nlohmann::ordered_json;

// One options struct: its schema's echo and keys, and its file reader.
struct Schema {
  std::string name;
  std::function<Json(const std::string& path)> load_json;  // file -> echo of what was read
  Json defaults;                                           // echo of the default struct
  std::vector<std::string> keys;                           // SchemaKeys
  std::string preamble;  // what every file of this kind must hold besides (scenario: world, query)
};

template <class Config, class Visit, class Load>
Schema Make(const std::string& name, Visit visit, Load load, std::string preamble = "") {
  const Config defaults;
  auto echo = [visit](const Config& c) {
    SchemaJson j;
    visit(j, c);
    return j.json();
  };
  SchemaKeys keys;
  visit(keys, defaults);
  return {name, [=](const std::string& path) { return echo(load(path)); }, echo(defaults),
          keys.keys(), std::move(preamble)};
}

// The four study configurations and the scenario file: every options struct
// that a user writes in YAML.
std::vector<Schema> Schemas() {
  const char* world_and_query =
      "world: {bounds: [0, 0, 4, 4]}\nquery: {start: [1, 1, 0], goal: [3, 3, 0]}\n";
  return {
      Make<ExciteConfig>(
          "excite", [](auto& v, auto& c) { VisitExciteConfig(v, c); }, LoadExciteConfig),
      Make<UubConfig>(
          "uub", [](auto& v, auto& c) { VisitUubConfig(v, c); }, LoadUubConfig),
      Make<AccuracyConfig>(
          "accuracy", [](auto& v, auto& c) { VisitAccuracyConfig(v, c); }, LoadAccuracyConfig),
      Make<IdloopConfig>(
          "idloop", [](auto& v, auto& c) { VisitIdloopConfig(v, c); }, LoadIdloopConfig),
      Make<Scenario>(
          "scenario", [](auto& v, auto& s) { VisitScenario(v, s); }, ReadScenario, world_and_query),
  };
}

// The leaves of a JSON object as "a.b.key" -> value, in order.
void Leaves(const Json& j, const std::string& prefix,
            std::vector<std::pair<std::string, Json>>* out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it->is_object()) {
      Leaves(*it, prefix + it.key() + ".", out);
    } else {
      out->emplace_back(prefix + it.key(), *it);
    }
  }
}

// The keys of a YAML file as the schema names them ("a.b.key"), in order.
void FileKeys(const YAML::Node& n, const std::string& prefix, std::vector<std::string>* out) {
  for (const auto& kv : n) {
    const std::string key = prefix + kv.first.as<std::string>();
    if (kv.second.IsMap()) {
      FileKeys(kv.second, key + ".", out);
    } else {
      out->push_back(key);
    }
  }
}

// A value of the same kind as v that differs from it (what a user might
// write instead of the default); the readers take any value of the right
// type (ranges are Validate's, not the reader's).
Json Other(const Json& v) {
  if (v.is_boolean()) return !v.get<bool>();
  if (v.is_number_integer() || v.is_number_unsigned()) return v.get<long>() + 1;
  if (v.is_number_float()) {
    const double x = v.get<double>();
    if (!std::isfinite(x)) return 1.0;
    return 2.0 * x + 1.0 != x ? 2.0 * x + 1.0 : x + 1.0;  // -1 is 2x + 1's fixed point
  }
  if (v.is_string())
    return v.get<std::string>() == "estimated" ? Json(1.5)
                                               : Json(v.get<std::string>() + "_changed");
  if (v.is_array()) {
    if (v.empty()) return Json::array({0.5, 0.5, 0.5});  // the lists with length bounds accept 3
    Json w = v;
    w[0] = Other(v[0]);
    return w;
  }
  return nullptr;  // null: an external key (data the schema does not read)
}

// YAML text that sets the dotted key to value.
std::string Setting(const std::string& dotted, const Json& value) {
  std::string text, indent;
  size_t from = 0;
  for (size_t dot; (dot = dotted.find('.', from)) != std::string::npos; from = dot + 1) {
    text += indent + dotted.substr(from, dot - from) + ":\n";
    indent += "  ";
  }
  return text + indent + dotted.substr(from) + ": " + value.dump() + "\n";
}

TEST(ConfigSchema, ReadingAFileWithoutOptionsGivesTheDefaults) {
  for (const Schema& s : Schemas()) {
    SCOPED_TRACE(s.name);
    testing::TempDir dir;
    testing::WriteText(dir.file("min.yaml"), s.preamble.empty() ? "{}\n" : s.preamble);
    EXPECT_EQ(s.load_json(dir.file("min.yaml")), s.defaults);
    EXPECT_FALSE(s.keys.empty());
  }
}

// The shipped files are the built-in defaults. excite, uub and accuracy name
// every key of the schema in its order; idloop's names the keys it changes
// from the excite and identify defaults and the tracking keys, in the
// schema's order. The scenarios are data, not defaults (no shipped file).
TEST(ConfigSchema, TheShippedFilesAreTheDefaultsInTheSchemasOrder) {
  const std::map<std::string, bool> shipped = {
      {"excite", true}, {"uub", true}, {"accuracy", true}, {"idloop", false}};
  for (const Schema& s : Schemas()) {
    if (!shipped.count(s.name)) continue;
    SCOPED_TRACE(s.name);
    const std::string path = testing::DataDir() + "/configs/" + s.name + ".yaml";
    EXPECT_EQ(s.load_json(path), s.defaults);
    std::vector<std::string> in_file;
    FileKeys(YAML::LoadFile(path), "", &in_file);
    if (shipped.at(s.name)) {
      EXPECT_EQ(in_file, s.keys);
    } else {
      // A subsequence: each key of the file is in the schema, after the previous one.
      auto next = s.keys.begin();
      for (const std::string& k : in_file) {
        next = std::find(next, s.keys.end(), k);
        ASSERT_NE(next, s.keys.end()) << k << " is not in the schema, or out of its order";
      }
      EXPECT_GE(in_file.size(), 10u);  // not vacuous: idloop.yaml sets 21 keys
    }
  }
}

// Each key, set to another value, changes its own field and no other: a
// schema line that wires a key to the wrong field, or two keys to one
// field, fails here. Also every key of the schema is echoed.
TEST(ConfigSchema, EveryKeyReachesItsOwnField) {
  for (const Schema& s : Schemas()) {
    SCOPED_TRACE(s.name);
    std::vector<std::pair<std::string, Json>> leaves;
    Leaves(s.defaults, "", &leaves);
    std::vector<std::string> echoed;
    for (const auto& [k, v] : leaves) echoed.push_back(k);
    EXPECT_EQ(echoed, s.keys);
    int varied = 0;
    for (const auto& [key, value] : leaves) {
      // The doorway is a rectangle (4 numbers); other empty lists accept 3.
      const Json other =
          key == "paper_checks.doorway" ? Json::array({0.5, 0.5, 1.5, 1.5}) : Other(value);
      if (other.is_null()) continue;  // an external key: the scenario's data
      SCOPED_TRACE(key);
      testing::TempDir dir;
      testing::WriteText(dir.file("one.yaml"), s.preamble + Setting(key, other));
      std::vector<std::pair<std::string, Json>> read;
      Leaves(s.load_json(dir.file("one.yaml")), "", &read);
      ASSERT_EQ(read.size(), leaves.size());
      std::vector<std::string> changed;
      for (size_t i = 0; i < read.size(); ++i)
        if (read[i].second != leaves[i].second) changed.push_back(read[i].first);
      EXPECT_EQ(changed, std::vector<std::string>{key});
      ++varied;
    }
    EXPECT_GE(varied, 10) << "every struct has at least 10 options";
  }
}

TEST(ConfigSchema, AnUnknownKeyIsRefusedWhereverItIs) {
  for (const Schema& s : Schemas()) {
    SCOPED_TRACE(s.name);
    // At the root, and inside the schema's last section (nested sections included).
    std::string section;
    for (const std::string& k : s.keys)
      if (k.find('.') != std::string::npos) section = k.substr(0, k.rfind('.'));
    ASSERT_FALSE(section.empty());
    for (const std::string& where : {std::string("tpyo"), section + ".tpyo"}) {
      testing::TempDir dir;
      testing::WriteText(dir.file("bad.yaml"), s.preamble + Setting(where, Json(1)));
      try {
        s.load_json(dir.file("bad.yaml"));
        ADD_FAILURE() << where << " was accepted";
      } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr("tpyo"));
        EXPECT_THAT(e.what(), HasSubstr(dir.file("bad.yaml")));
      }
    }
  }
}

// The reference documentation of the scenario file names every key of its
// schema (docs/planning.md lists mobman plan's keys, docs/navigation.md the
// rest): a new option cannot go undocumented.
TEST(ConfigSchema, TheScenarioDocumentationNamesEveryKey) {
  const std::string docs =
      testing::ReadText(std::string(MOBMAN_SOURCE_DIR) + "/docs/planning.md") +
      testing::ReadText(std::string(MOBMAN_SOURCE_DIR) + "/docs/navigation.md");
  SchemaKeys keys;
  const Scenario s;
  VisitScenario(keys, s);
  // Each key by its full name in backticks (planning.md's table of the
  // planning sections: `band.lookahead`), or, where navigation.md's tables
  // name a section's keys in a row together (`closed_loop.task_tolerance`,
  // `task_timeout`), by its name in backticks in a row that begins with
  // another key of its section. A bare word, as the check once was, is
  // found for common names (seed, rate) whether documented or not.
  auto documented = [&](const std::string& k) {
    if (docs.find("`" + k + "`") != std::string::npos) return true;
    const size_t dot = k.rfind('.');
    if (dot == std::string::npos) return false;
    const std::string section = k.substr(0, dot), leaf = k.substr(dot + 1);
    std::istringstream lines(docs);
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("| `" + section + ".", 0) == 0 &&
          line.find(", `" + leaf + "`") != std::string::npos) {
        return true;
      }
    }
    return false;
  };
  for (const std::string& k : keys.keys()) EXPECT_TRUE(documented(k)) << k;
}

// YamlConfig::AsDouble reads a number without yaml-cpp's string stream
// where it can; it must read every scalar as yaml-cpp's as<double> does
// (the same double, bit for bit, or the same refusal).
TEST(ConfigSchema, TheFastNumberReaderAgreesWithYamlCpp) {
  const std::vector<std::string> texts = {"0",
                                          "-0",
                                          "1",
                                          "+1",
                                          "1.",
                                          ".5",
                                          "-.5",
                                          "1e5",
                                          "1E-5",
                                          "0.1",
                                          "2.2250738585072014e-308",
                                          "4.9e-324",
                                          "1e-400",
                                          "1e309",
                                          "-1e309",
                                          "1.7976931348623157e308",
                                          "0x10",
                                          "1_000",
                                          ".inf",
                                          "-.inf",
                                          ".nan",
                                          "inf",
                                          "nan",
                                          "infinity",
                                          "1e",
                                          "e1",
                                          "1.5.2",
                                          "12abc",
                                          "",
                                          "\" 1\"",
                                          "\"1 \"",
                                          "\"3.25\"",
                                          "0.30000000000000004",
                                          "123456789012345678901234567890",
                                          "[1]",
                                          "{a: 1}",
                                          "~",
                                          "1 # comment"};
  for (const std::string& t : texts) {
    const YAML::Node n = YAML::Load("v: " + t)["v"];
    double fast = 0.0, reference = 0.0;
    bool reference_ok = true;
    try {
      reference = n.as<double>();
    } catch (const YAML::Exception&) {
      reference_ok = false;
    }
    EXPECT_EQ(YamlConfig::AsDouble(n, &fast), reference_ok) << t;
    if (reference_ok && !std::isnan(reference)) {
      EXPECT_EQ(std::signbit(fast), std::signbit(reference)) << t;
      EXPECT_EQ(fast, reference) << t;
    }
    if (reference_ok && std::isnan(reference)) {
      EXPECT_TRUE(std::isnan(fast)) << t;
    }
  }
}

}  // namespace
}  // namespace mobman
