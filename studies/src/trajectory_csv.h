// Reading columns of a navigate run's trajectory.csv (what `mobman uub
// --from-runs` replays and `mobman view` draws).
#ifndef MOBMAN_STUDIES_TRAJECTORY_CSV_H_
#define MOBMAN_STUDIES_TRAJECTORY_CSV_H_

#include <string>
#include <vector>

namespace mobman {

/// The columns `wanted` of the CSV file at path, one row per record, in
/// the order of `wanted`; t (the first wanted column) must increase. A
/// non-finite number ("nan", "inf") is refused unless `finite_only` is
/// false (a diverged run's records). Throws InputError beginning with
/// `where`, naming the line and the column: a missing column, a cell that is
/// not a number, fewer than 2 records, a file or row count above the limits
/// of a log (docs/reliability.md, "Input limits").
std::vector<std::vector<double>> ReadTrajectoryColumns(const std::string& path,
                                                       const std::vector<std::string>& wanted,
                                                       const std::string& where,
                                                       bool finite_only = true);

}  // namespace mobman

#endif  // MOBMAN_STUDIES_TRAJECTORY_CSV_H_
