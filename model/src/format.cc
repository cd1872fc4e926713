#include "mobman/model/format.h"

#include <sstream>

namespace mobman {

std::string FormatNumber(double v, int precision) {
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

}  // namespace mobman
