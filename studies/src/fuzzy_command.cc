// `mobman fuzzy eval`: evaluates a rule base (FLL, control/fuzzy.h) at the
// given inputs and prints every output and the activation of each rule.
#include <cmath>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "mobman/control/fuzzy.h"
#include "mobman/model/errors.h"
#include "mobman/model/format.h"

namespace mobman {

namespace {

struct FuzzyEvalArgs {
  std::string rules;
  std::vector<std::string> set;
  bool json = false;
};

void RunFuzzyEval(const FuzzyEvalArgs& a) {
  const FuzzyEngine e = FuzzyEngine::Load(a.rules);
  std::vector<double> x(e.inputs().size(), std::nan(""));
  std::vector<bool> given(x.size(), false);
  for (const std::string& s : a.set) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos) throw InputError("--set '" + s + "': expected NAME=VALUE");
    const std::string name = s.substr(0, eq);
    const int i = e.input(name);
    if (i < 0) {
      std::string list;
      for (const FuzzyVariable& v : e.inputs()) list += (list.empty() ? "" : ", ") + v.name;
      throw InputError("--set '" + s + "': rules '" + a.rules + "' have no input '" + name +
                       "' (inputs: " + list + ")");
    }
    const std::vector<double> v = ParseNumberList("--set " + name, s.substr(eq + 1));
    if (v.size() != 1) throw InputError("--set '" + s + "': expected one number");
    x[i] = v[0];
    given[i] = true;
  }
  for (size_t i = 0; i < x.size(); ++i) {
    if (!given[i]) throw InputError("--set: input '" + e.inputs()[i].name + "' is not given");
  }
  const FuzzyResult r = e.Evaluate(x);
  if (a.json) {
    nlohmann::ordered_json j = {{"engine", e.name()}, {"rules_file", a.rules}};
    for (size_t i = 0; i < x.size(); ++i) j["inputs"][e.inputs()[i].name] = x[i];
    for (size_t o = 0; o < r.outputs.size(); ++o) {
      j["outputs"][e.outputs()[o].name] = std::isnan(r.outputs[o])
                                              ? nlohmann::ordered_json(nullptr)
                                              : nlohmann::ordered_json(r.outputs[o]);
    }
    j["rules"] = nlohmann::ordered_json::array();
    for (size_t k = 0; k < e.rules().size(); ++k) {
      j["rules"].push_back({{"line", e.rules()[k].line},
                            {"rule", e.rules()[k].text},
                            {"activation", r.activation[k]}});
    }
    std::cout << j.dump(2) << std::endl;
    return;
  }
  std::cout << "engine " << e.name() << " (" << a.rules << ")\n";
  for (size_t o = 0; o < r.outputs.size(); ++o)
    std::cout << e.outputs()[o].name << " = " << FormatNumber(r.outputs[o], 10) << "\n";
  std::cout << "rule activations:\n";
  for (size_t k = 0; k < e.rules().size(); ++k) {
    std::cout << "  " << FormatNumber(r.activation[k], 6) << "  line " << e.rules()[k].line << ": "
              << e.rules()[k].text << "\n";
  }
  std::cout << std::flush;
}

}  // namespace

void RegisterFuzzy(CLI::App& app) {
  CLI::App* fuzzy = app.add_subcommand("fuzzy", "Fuzzy rule bases (FLL files, control/fuzzy.h).");
  fuzzy->require_subcommand(1);
  auto a = std::make_shared<FuzzyEvalArgs>();
  CLI::App* eval = fuzzy->add_subcommand(
      "eval", "Evaluate a rule base at the given inputs: every output and each rule's activation.");
  eval->add_option("--rules", a->rules, "rule base (FLL)")->required();
  eval->add_option("--set", a->set, "NAME=VALUE for every input")->take_all();
  eval->add_flag("--json", a->json, "print JSON");
  eval->callback([a] { RunFuzzyEval(*a); });
}

}  // namespace mobman
