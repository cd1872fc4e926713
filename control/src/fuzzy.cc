#include "mobman/control/fuzzy.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "mobman/model/errors.h"
#include "mobman/model/format.h"
#include "mobman/model/input_limits.h"

namespace mobman {

double Membership::operator()(double x) const {
  switch (shape) {
    case MembershipShape::kTriangle: {
      const double a = p[0], b = p[1], c = p[2];
      if (x == b) return 1.0;
      if (x <= a || x >= c) return 0.0;
      return x < b ? (x - a) / (b - a) : (c - x) / (c - b);
    }
    case MembershipShape::kTrapezoid: {
      const double a = p[0], b = p[1], c = p[2], d = p[3];
      if (x >= b && x <= c) return 1.0;
      if (x <= a || x >= d) return 0.0;
      return x < b ? (x - a) / (b - a) : (d - x) / (d - c);
    }
    case MembershipShape::kRamp: {
      const double s = p[0], e = p[1];
      if (s < e) return x <= s ? 0.0 : x >= e ? 1.0 : (x - s) / (e - s);
      return x >= s ? 0.0 : x <= e ? 1.0 : (s - x) / (s - e);
    }
  }
  return 0.0;
}

int FuzzyVariable::term(const std::string& n) const {
  for (size_t k = 0; k < terms.size(); ++k)
    if (terms[k].name == n) return static_cast<int>(k);
  return -1;
}

int FuzzyEngine::input(const std::string& n) const {
  for (size_t k = 0; k < inputs_.size(); ++k)
    if (inputs_[k].name == n) return static_cast<int>(k);
  return -1;
}

int FuzzyEngine::output(const std::string& n) const {
  for (size_t k = 0; k < outputs_.size(); ++k)
    if (outputs_[k].name == n) return static_cast<int>(k);
  return -1;
}

namespace {

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

std::vector<std::string> Words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> w;
  for (std::string x; in >> x;) w.push_back(x);
  return w;
}

std::string TermList(const FuzzyVariable& v) {
  std::string out;
  for (const FuzzyTerm& t : v.terms) out += (out.empty() ? "" : ", ") + t.name;
  return out.empty() ? "none" : out;
}

class Parser {
 public:
  explicit Parser(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(int line, const std::string& what) const {
    throw InputError("rules '" + source_ + "', line " + std::to_string(line) + ": " + what);
  }

  double Number(int line, const std::string& word, const std::string& what) const {
    if (word == "nan" || word == "NaN") return std::nan("");
    try {
      size_t used = 0;
      const double v = std::stod(word, &used);
      if (used == word.size() && std::isfinite(v)) return v;
    } catch (const std::exception&) {
    }
    Fail(line, what + " '" + word + "' is not a finite number");
  }

  void Expect(int line, const std::string& key, const std::string& value,
              const std::vector<std::string>& allowed) const {
    for (const std::string& a : allowed)
      if (value == a) return;
    std::string list;
    for (const std::string& a : allowed) list += (list.empty() ? "" : " or ") + a;
    Fail(line, key + ": '" + value + "' is not supported (expected " + list + ")");
  }

  FuzzyTerm Term(int line, const std::vector<std::string>& w, bool output) const {
    // w: [name, kind, params...]
    if (w.size() < 2) Fail(line, "term: expected a name and a kind");
    FuzzyTerm t;
    t.name = w[0];
    const std::string& kind = w[1];
    auto params = [&](size_t count) {
      if (w.size() != count + 2) {
        Fail(line, "term '" + t.name + "': " + kind + " takes " + std::to_string(count) +
                       " numbers, got " + std::to_string(w.size() - 2));
      }
      std::vector<double> p;
      for (size_t k = 0; k < count; ++k)
        p.push_back(Number(line, w[k + 2], "term '" + t.name + "'"));
      return p;
    };
    if (output) {
      if (kind != "Constant")
        Fail(line,
             "term '" + t.name + "': output terms are Constant (zero-order Sugeno), not " + kind);
      t.value = params(1)[0];
      return t;
    }
    if (kind == "Triangle") {
      const auto p = params(3);
      if (!(p[0] <= p[1] && p[1] <= p[2] && p[0] < p[2]))
        Fail(line, "term '" + t.name + "': Triangle needs a <= b <= c and a < c");
      t.mf.shape = MembershipShape::kTriangle;
      std::copy(p.begin(), p.end(), t.mf.p);
    } else if (kind == "Trapezoid") {
      const auto p = params(4);
      if (!(p[0] <= p[1] && p[1] <= p[2] && p[2] <= p[3] && p[0] < p[3]))
        Fail(line, "term '" + t.name + "': Trapezoid needs a <= b <= c <= d and a < d");
      t.mf.shape = MembershipShape::kTrapezoid;
      std::copy(p.begin(), p.end(), t.mf.p);
    } else if (kind == "Ramp") {
      const auto p = params(2);
      if (p[0] == p[1]) Fail(line, "term '" + t.name + "': Ramp needs start != end");
      t.mf.shape = MembershipShape::kRamp;
      std::copy(p.begin(), p.end(), t.mf.p);
    } else {
      Fail(line, "term '" + t.name + "': unknown kind '" + kind +
                     "' (expected Triangle, Trapezoid or Ramp)");
    }
    return t;
  }

  // "X is A" pairs joined by "and"; returns (variable, term) indices.
  std::vector<std::pair<int, int>> Clauses(int line, const std::vector<std::string>& w, size_t from,
                                           size_t to, const std::vector<FuzzyVariable>& vars,
                                           const char* kind) const {
    std::vector<std::pair<int, int>> out;
    size_t k = from;
    for (;;) {
      if (k + 3 > to || w[k + 1] != "is") {
        Fail(line, std::string("rule: expected '<") + kind + "> is <term>' at word " +
                       std::to_string(k + 1));
      }
      if (w[k + 2] == "not" || w[k + 2] == "very" || w[k + 2] == "somewhat")
        Fail(line, "rule: hedge '" + w[k + 2] + "' is not supported");
      int v = -1;
      for (size_t i = 0; i < vars.size(); ++i)
        if (vars[i].name == w[k]) v = static_cast<int>(i);
      if (v < 0) Fail(line, std::string("rule: unknown ") + kind + " variable '" + w[k] + "'");
      const int t = vars[v].term(w[k + 2]);
      if (t < 0) {
        Fail(line, "rule: unknown term '" + w[k + 2] + "' of variable '" + w[k] +
                       "' (terms: " + TermList(vars[v]) + ")");
      }
      out.emplace_back(v, t);
      k += 3;
      if (k == to) return out;
      if (w[k] == "or") Fail(line, "rule: 'or' is not supported (the subset joins by 'and')");
      if (w[k] != "and") Fail(line, "rule: expected 'and' or the end, got '" + w[k] + "'");
      ++k;
    }
  }

  FuzzyRule Rule(int line, const std::string& text, const std::vector<FuzzyVariable>& in,
                 const std::vector<FuzzyVariable>& out) const {
    const std::vector<std::string> w = Words(text);
    FuzzyRule r;
    r.text = text;
    r.line = line;
    if (w.empty() || w[0] != "if") Fail(line, "rule: must start with 'if'");
    const auto then = std::find(w.begin(), w.end(), "then");
    if (then == w.end()) Fail(line, "rule: no 'then'");
    size_t end = w.size();
    const auto with = std::find(w.begin(), w.end(), "with");
    if (with != w.end()) {
      if (with + 2 != w.end()) Fail(line, "rule: 'with' must be followed by one weight at the end");
      r.weight = Number(line, *(with + 1), "rule weight");
      if (!(r.weight >= 0 && r.weight <= 1)) Fail(line, "rule weight must be in [0, 1]");
      end = static_cast<size_t>(with - w.begin());
    }
    const size_t t = static_cast<size_t>(then - w.begin());
    r.antecedent = Clauses(line, w, 1, t, in, "input");
    r.consequent = Clauses(line, w, t + 1, end, out, "output");
    return r;
  }

  std::string source_;
};

}  // namespace

FuzzyEngine FuzzyEngine::Parse(const std::string& text, const std::string& source) {
  const Parser p(source);
  FuzzyEngine e;
  e.source_ = source;
  enum class Section { kNone, kInput, kOutput, kRules } section = Section::kNone;
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  std::vector<std::pair<int, std::string>> rule_lines;  // parsed after all variables
  while (std::getline(in, raw)) {
    ++line;
    const size_t hash = raw.find('#');
    const std::string s = Trim(hash == std::string::npos ? raw : raw.substr(0, hash));
    if (s.empty()) continue;
    const size_t colon = s.find(':');
    if (colon == std::string::npos) p.Fail(line, "expected 'key: value', got '" + s + "'");
    const std::string key = Trim(s.substr(0, colon)), value = Trim(s.substr(colon + 1));
    const std::vector<std::string> w = Words(value);
    auto variable = [&]() -> FuzzyVariable& {
      return section == Section::kInput ? e.inputs_.back() : e.outputs_.back();
    };
    if (key == "Engine") {
      e.name_ = value;
    } else if (key == "InputVariable" || key == "OutputVariable") {
      if (w.size() != 1) p.Fail(line, key + ": expected one name");
      if (e.input(value) >= 0 || e.output(value) >= 0)
        p.Fail(line, "variable '" + value + "' is defined twice");
      FuzzyVariable v;
      v.name = value;
      v.default_value = std::nan("");
      (key == "InputVariable" ? e.inputs_ : e.outputs_).push_back(v);
      section = key == "InputVariable" ? Section::kInput : Section::kOutput;
    } else if (key == "RuleBlock") {
      section = Section::kRules;
    } else if (key == "enabled") {
      p.Expect(line, key, value, {"true"});
    } else if (section == Section::kInput || section == Section::kOutput) {
      FuzzyVariable& v = variable();
      if (key == "range") {
        if (w.size() != 2) p.Fail(line, "range of '" + v.name + "': expected MIN MAX");
        v.min = p.Number(line, w[0], "range minimum");
        v.max = p.Number(line, w[1], "range maximum");
        if (!(v.min < v.max)) p.Fail(line, "range of '" + v.name + "': min must be below max");
      } else if (key == "term") {
        FuzzyTerm t = p.Term(line, w, section == Section::kOutput);
        if (v.term(t.name) >= 0)
          p.Fail(line, "term '" + t.name + "' of '" + v.name + "' is defined twice");
        v.terms.push_back(t);
      } else if (key == "lock-range" || key == "lock-previous") {
        p.Expect(line, key, value, {"false"});
      } else if (section == Section::kOutput && key == "aggregation") {
        p.Expect(line, key, value, {"none"});
      } else if (section == Section::kOutput && key == "defuzzifier") {
        p.Expect(line, key, value, {"WeightedAverage TakagiSugeno", "WeightedAverage"});
      } else if (section == Section::kOutput && key == "default") {
        if (w.size() != 1) p.Fail(line, "default of '" + v.name + "': expected one value");
        v.default_value = p.Number(line, w[0], "default");
      } else {
        p.Fail(line, "unknown key '" + key + "' in variable '" + v.name + "'");
      }
    } else if (section == Section::kRules) {
      if (key == "conjunction") {
        p.Expect(line, key, value, {"AlgebraicProduct", "Minimum"});
        e.conjunction_ = value == "Minimum" ? Conjunction::kMinimum : Conjunction::kProduct;
      } else if (key == "disjunction" || key == "implication") {
        p.Expect(line, key, value, {"none"});
      } else if (key == "activation") {
        p.Expect(line, key, value, {"General"});
      } else if (key == "rule") {
        rule_lines.emplace_back(line, value);
      } else {
        p.Fail(line, "unknown key '" + key + "' in the rule block");
      }
    } else {
      p.Fail(line, "'" + key + "' outside an InputVariable, OutputVariable or RuleBlock");
    }
  }
  if (e.inputs_.empty() || e.outputs_.empty())
    throw InputError("rules '" + source + "': needs at least one input and one output variable");
  for (const auto* vars : {&e.inputs_, &e.outputs_}) {
    for (const FuzzyVariable& v : *vars) {
      if (!(v.min < v.max))
        throw InputError("rules '" + source + "': variable '" + v.name + "' has no range");
      if (v.terms.empty())
        throw InputError("rules '" + source + "': variable '" + v.name + "' has no terms");
    }
  }
  for (const auto& [l, rule] : rule_lines)
    e.rules_.push_back(p.Rule(l, rule, e.inputs_, e.outputs_));
  if (e.rules_.empty()) throw InputError("rules '" + source + "': no rule");
  return e;
}

FuzzyEngine FuzzyEngine::Load(const std::string& path) {
  return Parse(ReadInputFile(path, "rules"), path);
}

FuzzyResult FuzzyEngine::Evaluate(const std::vector<double>& x) const {
  if (x.size() != inputs_.size()) {
    throw InputError("rules '" + source_ + "': " + std::to_string(x.size()) + " inputs given, " +
                     std::to_string(inputs_.size()) + " expected");
  }
  for (size_t i = 0; i < x.size(); ++i) {
    const FuzzyVariable& v = inputs_[i];
    if (!std::isfinite(x[i]) || x[i] < v.min || x[i] > v.max) {
      throw InputError("rules '" + source_ + "': input " + v.name + " = " + FormatNumber(x[i]) +
                       " is outside its range [" + FormatNumber(v.min) + ", " +
                       FormatNumber(v.max) + "]");
    }
  }
  FuzzyResult r;
  r.outputs.assign(outputs_.size(), 0.0);
  r.activation.resize(rules_.size());
  std::vector<double> num(outputs_.size(), 0.0), den(outputs_.size(), 0.0);
  for (size_t k = 0; k < rules_.size(); ++k) {
    const FuzzyRule& rule = rules_[k];
    double a = 1.0;
    for (const auto& [v, t] : rule.antecedent) {
      const double mu = inputs_[v].terms[t].mf(x[v]);
      a = conjunction_ == Conjunction::kProduct ? a * mu : std::min(a, mu);
    }
    a *= rule.weight;
    r.activation[k] = a;
    for (const auto& [o, t] : rule.consequent) {
      num[o] += a * outputs_[o].terms[t].value;
      den[o] += a;
    }
  }
  // Eq. (6): the weighted average of the fired singletons.
  for (size_t o = 0; o < outputs_.size(); ++o)
    r.outputs[o] = den[o] > 0 ? num[o] / den[o] : outputs_[o].default_value;
  return r;
}

void FuzzyEngine::EvaluateFast(const double* x, double* out) const {
  double num[16] = {}, den[16] = {};
  std::vector<double> heap_num, heap_den;
  double* pn = num;
  double* pd = den;
  if (outputs_.size() > 16) {
    heap_num.assign(outputs_.size(), 0.0);
    heap_den.assign(outputs_.size(), 0.0);
    pn = heap_num.data();
    pd = heap_den.data();
  }
  for (const FuzzyRule& rule : rules_) {
    double a = 1.0;
    for (const auto& [v, t] : rule.antecedent) {
      const double mu = inputs_[v].terms[t].mf(x[v]);
      a = conjunction_ == Conjunction::kProduct ? a * mu : std::min(a, mu);
      if (a == 0.0) break;
    }
    a *= rule.weight;
    if (a == 0.0) continue;
    for (const auto& [o, t] : rule.consequent) {
      pn[o] += a * outputs_[o].terms[t].value;
      pd[o] += a;
    }
  }
  for (size_t o = 0; o < outputs_.size(); ++o)
    out[o] = pd[o] > 0 ? pn[o] / pd[o] : outputs_[o].default_value;
}

}  // namespace mobman
