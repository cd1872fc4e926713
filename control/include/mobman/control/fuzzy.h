// Zero-order Sugeno fuzzy engine (Section 3 of the paper, eq. 6): input
// variables with triangular, trapezoidal and shoulder (ramp) membership
// functions, rules joined by product or minimum, outputs defuzzified as the
// weighted average of singletons. Rule bases are read from the FLL language
// of fuzzylite (the subset below), so other fuzzy tools can read them; the
// engine is mobman's own (fuzzylite is GPL-3 and is not linked).
//
// FLL subset (one statement per line, '#' starts a comment):
//   Engine: NAME
//   InputVariable: NAME
//     enabled: true
//     range: MIN MAX
//     lock-range: false
//     term: NAME Triangle A B C
//     term: NAME Trapezoid A B C D
//     term: NAME Ramp START END        (a shoulder: 0 at START, 1 at END)
//   OutputVariable: NAME
//     enabled: true
//     range: MIN MAX
//     lock-range: false
//     aggregation: none
//     defuzzifier: WeightedAverage TakagiSugeno
//     default: VALUE | nan
//     lock-previous: false
//     term: NAME Constant VALUE
//   RuleBlock: NAME
//     enabled: true
//     conjunction: AlgebraicProduct | Minimum
//     disjunction: none
//     implication: none
//     activation: General
//     rule: if X is A and Y is B then Z is C and W is D [with WEIGHT]
#ifndef MOBMAN_CONTROL_FUZZY_H_
#define MOBMAN_CONTROL_FUZZY_H_

#include <string>
#include <vector>

namespace mobman {

enum class MembershipShape { kTriangle, kTrapezoid, kRamp };

/// A membership function of a fuzzy term: its shape and up to four breakpoints.
struct Membership {
  MembershipShape shape = MembershipShape::kTriangle;
  double p[4] = {0, 0, 0, 0};  ///< Triangle a b c; Trapezoid a b c d; Ramp start end
  /// Degree of x in [0, 1].
  double operator()(double x) const;
};

/// A linguistic term of a fuzzy variable: a membership function (inputs) or a constant (outputs of
/// the zero-order Sugeno engine).
struct FuzzyTerm {
  std::string name;
  Membership mf;       ///< inputs
  double value = 0.0;  ///< outputs: the singleton (Constant)
};

/// An input or output variable of the fuzzy engine: its range and its terms.
struct FuzzyVariable {
  std::string name;
  double min = 0.0, max = 0.0;
  std::vector<FuzzyTerm> terms;
  double default_value = 0.0;               ///< outputs: when no rule fires (NaN allowed)
  int term(const std::string& name) const;  ///< index or -1
};

/// One parsed rule "if ... then ..." of an FLL file, with the line it came from.
struct FuzzyRule {
  std::string text;
  int line = 0;
  std::vector<std::pair<int, int>> antecedent;  ///< (input, term)
  std::vector<std::pair<int, int>> consequent;  ///< (output, term)
  double weight = 1.0;
};

enum class Conjunction { kProduct, kMinimum };

/// What one evaluation gives.
struct FuzzyResult {
  std::vector<double> outputs;     ///< per output variable, eq. (6)
  std::vector<double> activation;  ///< per rule: weight times the conjunction of its degrees
};

/// Zero-order Sugeno fuzzy inference over the rules of an FLL file (the planners' rule bases,
/// Section 3).
class FuzzyEngine {
 public:
  /// Parses FLL text; `source` names the file in messages. Throws
  /// InputError naming the source, the line and the term for a syntax error,
  /// an unknown variable or term, a bad number or a range with min >= max.
  static FuzzyEngine Parse(const std::string& text, const std::string& source);
  /// Reads and parses a file.
  static FuzzyEngine Load(const std::string& path);

  const std::string& name() const { return name_; }
  const std::vector<FuzzyVariable>& inputs() const { return inputs_; }
  const std::vector<FuzzyVariable>& outputs() const { return outputs_; }
  const std::vector<FuzzyRule>& rules() const { return rules_; }
  Conjunction conjunction() const { return conjunction_; }
  int input(const std::string& name) const;   ///< index or -1
  int output(const std::string& name) const;  ///< index or -1

  /// Evaluates at the inputs (in inputs() order). Throws InputError naming
  /// the variable if a value is outside its range or not finite.
  FuzzyResult Evaluate(const std::vector<double>& x) const;
  /// The same without the checks and the per-rule activations, for the
  /// planners' inner loops; out has outputs().size() entries.
  void EvaluateFast(const double* x, double* out) const;

 private:
  std::string name_, source_;
  std::vector<FuzzyVariable> inputs_, outputs_;
  std::vector<FuzzyRule> rules_;
  Conjunction conjunction_ = Conjunction::kProduct;
};

}  // namespace mobman

#endif  // MOBMAN_CONTROL_FUZZY_H_
