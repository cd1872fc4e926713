// The uub study's parts that its files share (not installed): one run,
// a phase of runs, the draws' initial-error radii.
#ifndef MOBMAN_STUDIES_UUB_INTERNAL_H_
#define MOBMAN_STUDIES_UUB_INTERNAL_H_

#include <string>
#include <vector>

#include "uub.h"

namespace mobman {

/// One closed-loop run: its plant drawn for (seed, its stream, spec.index),
/// its controllers, the monitor; keep_series keeps the norms' series. A
/// whole-robot run with envelope.enabled draws its references from it.
UubRun RunUubOne(const UubRunSpec& spec, const UubConfig& c, const RobotDescription& robot,
                 const NominalArmModel& nominal, const UubEnvelopeSource& envelope,
                 bool keep_series);

/// The runs of one phase on options.jobs threads, in the specs' order; a
/// run that fails numerically (NumericalError, a Simbody exception) is a
/// failed run, anything else propagates. `phase` names it in the progress.
std::vector<UubRun> RunUubPhase(const std::vector<UubRunSpec>& specs, const UubConfig& c,
                                const RobotDescription& robot, const NominalArmModel& nominal,
                                const UubEnvelopeSource& envelope, const UubRunOptions& options,
                                const std::string& phase);

/// The radius fraction of the initial error of trial `index` on `plant`
/// (uniform in the n-ball), from the trial's draw.
double UubErrorRadiusFraction(const UubConfig& c, const RobotDescription& robot, int n,
                              UubPlant plant, int index);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_UUB_INTERNAL_H_
