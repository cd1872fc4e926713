// A configuration's list of numbers as an Eigen vector.
#ifndef MOBMAN_STUDIES_VECTORS_H_
#define MOBMAN_STUDIES_VECTORS_H_

#include <Eigen/Core>
#include <vector>

namespace mobman {

/// The values as an Eigen vector (a copy).
inline Eigen::VectorXd ToVector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), Eigen::Index(v.size()));
}

}  // namespace mobman

#endif  // MOBMAN_STUDIES_VECTORS_H_
