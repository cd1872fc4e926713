#include "trajectory_csv.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "mobman/model/errors.h"
#include "mobman/model/input_limits.h"

namespace mobman {

namespace {

std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  return cells;
}

}  // namespace

std::vector<std::vector<double>> ReadTrajectoryColumns(const std::string& path,
                                                       const std::vector<std::string>& wanted,
                                                       const std::string& where, bool finite_only) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (!ec && bytes > limits::kMaxLogBytes)
    throw InputError(where + ": larger than the limit of a log (docs/reliability.md#input-limits)");
  InputFile file(path, "trajectory");
  std::string line;
  if (!std::getline(file.stream(), line)) throw InputError(where + ": empty, expected a header");
  const std::vector<std::string> header = Cells(line);
  std::vector<size_t> col;
  for (const std::string& w : wanted) {
    const auto it = std::find(header.begin(), header.end(), w);
    if (it == header.end()) {
      throw InputError(where + ": no column '" + w +
                       "' (a navigate trajectory.csv of a robot with these arm joints)");
    }
    col.push_back(static_cast<size_t>(it - header.begin()));
  }
  std::vector<std::vector<double>> rows;
  for (long n = 2; std::getline(file.stream(), line); ++n) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = Cells(line);
    std::vector<double> row;
    for (size_t k = 0; k < col.size(); ++k) {
      const char* s = col[k] < cells.size() ? cells[col[k]].c_str() : "";
      char* end = nullptr;
      const double v = std::strtod(s, &end);
      if (*s == '\0' || *end != '\0' || (finite_only && !std::isfinite(v)) ||
          (k == 0 && !std::isfinite(v))) {
        throw InputError(where + ", line " + std::to_string(n) + ": column '" + wanted[k] +
                         "' is '" + s + "', expected a finite number");
      }
      row.push_back(v);
    }
    if (!rows.empty() && !(row[0] > rows.back()[0]))
      throw InputError(where + ", line " + std::to_string(n) + ": t does not increase");
    if (long(rows.size()) >= limits::kMaxLogRows)
      throw InputError(where + ": more rows than the limit of a log");
    rows.push_back(std::move(row));
  }
  if (rows.size() < 2) throw InputError(where + ": fewer than 2 records");
  return rows;
}

}  // namespace mobman
