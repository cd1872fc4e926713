// The operating envelope (control/operating_envelope.h) in the studies'
// files: navigate's summary.json `envelope`, the uub study's
// `envelope_covered`, and the certified envelope navigate's monitor reads
// back (docs/uub.md, "Operating envelope").
#ifndef MOBMAN_STUDIES_ENVELOPE_JSON_H_
#define MOBMAN_STUDIES_ENVELOPE_JSON_H_

#include <nlohmann/json.hpp>
#include <string>

#include "mobman/control/operating_envelope.h"

namespace mobman {

/// {"turning_rate", "all": {...}, "turning": {...}}, each extent with its
/// samples, v, omega, v_dot, omega_dot and the arm's per-joint arrays.
nlohmann::ordered_json EnvelopeJson(const OperatingEnvelope& e);

/// The envelope of `j` (EnvelopeJson's layout). Throws InputError naming
/// `source` (the file and the key it came from) and the field for anything
/// missing, of the wrong type, negative or not finite, or a turning_rate
/// other than OperatingEnvelope::kTurningRate.
OperatingEnvelope EnvelopeFromJson(const nlohmann::json& j, const std::string& source);

/// An envelope a uub study certified, and for which robot.
struct CertifiedEnvelope {
  std::string path;            ///< the file it was read from
  std::string robot;           ///< the robot description's name the study ran
  OperatingEnvelope envelope;  ///< what its whole-robot trials covered
};

/// The certified envelope of a uub summary.json or envelope.json (its
/// `envelope_covered`). Throws InputError naming the file if it cannot be
/// read, is not JSON, has no envelope_covered (a study that did not run the
/// whole robot), is not certified (envelope_certified false: a whole-robot
/// verdict other than holds) or has an envelope EnvelopeFromJson refuses.
CertifiedEnvelope ReadCertifiedEnvelope(const std::string& path);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_ENVELOPE_JSON_H_
