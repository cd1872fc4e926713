// Writing an arm model file, beside its reader (nominal_model.h,
// LoadNominalArmModel): the keys the reader takes (joints,
// standard_parameters, motors.<joint>.{resistance, inductance,
// back_emf_constant, torque_constant}) are written by their own methods, so
// that the two cannot drift apart; what a file records about how the model
// was made (the identification's estimates and diagnostics, an excitation
// run's truth) is written between them, in the writer's order. Numbers are
// written with 17 significant digits (they round-trip).
#ifndef MOBMAN_MODEL_MODEL_FILE_H_
#define MOBMAN_MODEL_MODEL_FILE_H_

#include <Eigen/Core>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace mobman {

/// A YAML mapping of an arm model file, written key by key (yaml-cpp's
/// emitter). Nested maps and sequences must be closed in order; text()
/// throws InputError if one is left open.
class ArmModelFileWriter {
 public:
  /// `comment`: the file's first line (without the '# ').
  explicit ArmModelFileWriter(const std::string& comment);
  ~ArmModelFileWriter();
  ArmModelFileWriter(const ArmModelFileWriter&) = delete;
  ArmModelFileWriter& operator=(const ArmModelFileWriter&) = delete;

  // --- The keys LoadNominalArmModel reads --------------------------------
  /// joints: the arm's joint names, base to tip.
  void joints(const std::vector<std::string>& names);
  /// standard_parameters: pi of the parametric model (13 n).
  void standardParameters(const Eigen::VectorXd& pi);
  /// Opens a map of motor constants by joint: "motors" is what the reader
  /// takes; another key records constants it does not take.
  void beginMotors(const std::string& key = "motors");
  /// One joint's entry of the open motors map: each (name, value) pair, in
  /// order (the reader takes resistance, inductance, back_emf_constant and
  /// torque_constant; others are records).
  void motor(const std::string& joint,
             const std::vector<std::pair<std::string, double>>& constants);
  void endMotors();  ///< closes the motors map

  // --- What the file records besides --------------------------------------
  /// key: value (text, a number written with 17 digits, or a boolean).
  void scalar(const std::string& key, const std::string& value);
  void scalar(const std::string& key, const char* value);  ///< key: text
  void scalar(const std::string& key, double value);       ///< key: number
  void scalar(const std::string& key, long value);         ///< key: integer
  void scalar(const std::string& key, int value);          ///< key: integer
  void scalar(const std::string& key, bool value);         ///< key: true or false
  /// A flow sequence: [a, b, ...].
  void list(const std::string& key, const std::vector<std::string>& values);
  void list(const std::string& key, const std::vector<double>& values);  ///< [numbers]
  void list(const std::string& key, const Eigen::VectorXd& values);      ///< [numbers]
  /// A block map under key; scalars and lists go into it until endMap().
  void beginMap(const std::string& key);
  void endMap();  ///< closes the innermost open map
  /// A flow map under key: {name: value, ...}, the first entry text.
  void flowMap(const std::string& key, const std::pair<std::string, std::string>& first,
               const std::vector<std::pair<std::string, double>>& values);
  /// A block sequence of flow maps under key; items go in with item().
  void beginSequence(const std::string& key);
  /// One flow map item: {name: text, key: value, ...}.
  void item(const std::pair<std::string, std::string>& first,
            const std::vector<std::pair<std::string, double>>& values);
  void endSequence();  ///< closes the open sequence

  /// The file's text (the comment line, the mapping, a final newline); the
  /// mapping is closed by the first call, nothing can be added after it.
  std::string text();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mobman

#endif  // MOBMAN_MODEL_MODEL_FILE_H_
