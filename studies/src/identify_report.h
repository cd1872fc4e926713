// `mobman identify`'s result as its outputs: the identified model file's
// text and the report the command prints (docs/identification.md).
#ifndef MOBMAN_STUDIES_IDENTIFY_REPORT_H_
#define MOBMAN_STUDIES_IDENTIFY_REPORT_H_

#include <string>

#include "identify.h"

namespace mobman {

/// The identified model file (model/model_file.h): the keys
/// LoadNominalArmModel reads and the identification's record (every
/// method's estimates, residuals, validation, friction, motor electrics).
std::string IdentifiedModelText(const IdentifyResult& result);

/// The report of the fit (without the model file's path): samples, rank,
/// residuals and validation per method, motors, friction, warnings, times.
std::string IdentifyReportText(const IdentifyResult& result);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_IDENTIFY_REPORT_H_
