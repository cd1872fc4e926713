#include "output.h"

#include <link.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <stdexcept>

#include "mobman/model/robot_description.h"

namespace mobman {
namespace fs = std::filesystem;

nlohmann::ordered_json RuntimeLibrariesJson() {
  struct Found {
    std::string blas = "not loaded", lapack = "not loaded";
  } found;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* data) {
        auto* f = static_cast<Found*>(data);
        const std::string name = info->dlpi_name ? info->dlpi_name : "";
        const std::string base = name.substr(name.find_last_of('/') + 1);
        if (base.rfind("libblas.so", 0) == 0) f->blas = name;
        if (base.rfind("liblapack.so", 0) == 0) f->lapack = name;
        return 0;
      },
      &found);
  return {{"blas", found.blas}, {"lapack", found.lapack}};
}

std::string PrepareRunDirectory(const std::string& dir, bool explicit_path, bool force) {
  std::error_code ec;
  std::string chosen = dir;
  if (explicit_path) {
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
      throw InputError("output directory '" + dir + "' exists and is not a directory");
    }
    if (fs::exists(dir, ec) && !fs::is_empty(dir, ec) && !force) {
      throw InputError("output directory '" + dir +
                       "' already exists and is not empty; choose another --out or pass "
                       "--force to write into it");
    }
  } else {
    for (int k = 2; fs::exists(chosen, ec); ++k) chosen = dir + "-" + std::to_string(k);
  }
  fs::create_directories(chosen, ec);
  if (ec) {
    throw InputError("output directory '" + chosen + "' cannot be created: " + ec.message());
  }
  return chosen;
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".partial") {
  out_.open(tmp_, std::ios::binary | std::ios::trunc);
  if (!out_) throw InputError("output file '" + tmp_ + "' cannot be created");
}

AtomicFile::~AtomicFile() {
  if (!committed_) out_.close();
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || out_.fail()) {
    throw InputError("output file '" + path_ + "': the write failed (disk full or not writable)");
  }
  std::error_code ec;
  fs::rename(tmp_, path_, ec);
  if (ec)
    throw InputError("output file '" + path_ + "' cannot be renamed into place: " + ec.message());
  committed_ = true;
}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns)
    : file_(path), n_(columns.size()) {
  std::ostream& o = file_.stream();
  for (size_t i = 0; i < columns.size(); ++i) o << (i ? "," : "") << columns[i];
  o << "\n";
  o << std::setprecision(std::numeric_limits<double>::max_digits10);
}

void CsvWriter::row(const std::vector<double>& values) {
  if (values.size() != n_) {
    throw std::logic_error("CsvWriter::row: " + std::to_string(values.size()) + " values for " +
                           std::to_string(n_) + " columns");
  }
  std::ostream& o = file_.stream();
  for (size_t i = 0; i < values.size(); ++i) o << (i ? "," : "") << values[i];
  o << "\n";
}

void CsvWriter::rowText(const std::vector<std::string>& text, const std::vector<double>& values) {
  if (text.size() + values.size() != n_) {
    throw std::logic_error("CsvWriter::rowText: " + std::to_string(text.size() + values.size()) +
                           " values for " + std::to_string(n_) + " columns");
  }
  std::ostream& o = file_.stream();
  for (size_t i = 0; i < text.size(); ++i) o << (i ? "," : "") << text[i];
  for (size_t i = 0; i < values.size(); ++i) o << (text.empty() && i == 0 ? "" : ",") << values[i];
  o << "\n";
}

std::string RunPlotScript(const std::string& script, const std::string& run_dir) {
  const char* env = std::getenv("MOBMAN_DATA_DIR");
  const std::string path = std::string(env ? env : MOBMAN_DATA_DIR) + "/scripts/" + script;
  const int rc = std::system(("/usr/bin/python3 '" + path + "' '" + run_dir + "'").c_str());
  return rc == 0 ? "written" : "failed (python3 with matplotlib is needed; see above)";
}

void WriteJson(const std::string& path, const nlohmann::ordered_json& value) {
  AtomicFile f(path);
  f.stream() << value.dump(2) << "\n";
  f.commit();
}

}  // namespace mobman
