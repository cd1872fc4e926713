#include "output.h"

#include <fcntl.h>
#include <link.h>
#include <sys/resource.h>
#include <unistd.h>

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
    fs::create_directories(chosen, ec);
    if (ec) {
      throw InputError("output directory '" + chosen + "' cannot be created: " + ec.message());
    }
    return chosen;
  }
  // The study's default name: the first free one, claimed by creating it
  // (create_directory is atomic), so two runs started together never share.
  const fs::path parent = fs::path(dir).parent_path();
  if (!parent.empty()) fs::create_directories(parent, ec);
  for (int k = 2;; ++k) {
    ec.clear();
    if (fs::create_directory(chosen, ec)) return chosen;
    if (ec) {
      throw InputError("output directory '" + chosen + "' cannot be created: " + ec.message());
    }
    chosen = dir + "-" + std::to_string(k);
  }
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".partial") {
  out_.open(tmp_, std::ios::binary | std::ios::trunc);
  if (!out_) throw OutputError("output file '" + tmp_ + "' cannot be created");
}

void AtomicFile::check() {
  if (!out_) {
    throw OutputError("output file '" + path_ +
                      "': the write failed (disk full, over a size limit or not writable)");
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) out_.close();
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || out_.fail()) {
    throw OutputError("output file '" + path_ +
                      "': the write failed (disk full, over a size limit or not writable)");
  }
  // The data reaches the disk before the name does: after a crash of the
  // machine, a file under its final name is complete too.
  const int fd = ::open(tmp_.c_str(), O_RDONLY | O_CLOEXEC);
  const bool synced = fd >= 0 && ::fsync(fd) == 0;
  if (fd >= 0) ::close(fd);
  if (!synced) throw OutputError("output file '" + path_ + "': cannot be synced to the disk");
  std::error_code ec;
  fs::rename(tmp_, path_, ec);
  if (ec)
    throw OutputError("output file '" + path_ + "' cannot be renamed into place: " + ec.message());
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
  file_.check();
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
  file_.check();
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

ResourceMeter::ResourceMeter() : start_(std::chrono::steady_clock::now()) {}

double ResourceMeter::wallSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double PeakRssMib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

nlohmann::ordered_json ResourceMeter::json() const {
  rusage self{}, children{};
  getrusage(RUSAGE_SELF, &self);
  getrusage(RUSAGE_CHILDREN, &children);
  auto seconds = [](const timeval& v) { return double(v.tv_sec) + 1e-6 * double(v.tv_usec); };
  return {{"wall_s", wallSeconds()},
          {"cpu_s", seconds(self.ru_utime) + seconds(self.ru_stime)},
          {"peak_rss_mib", double(self.ru_maxrss) / 1024.0},
          {"children_peak_rss_mib", double(children.ru_maxrss) / 1024.0}};
}

void WriteResources(const std::string& dir, const ResourceMeter& meter,
                    const nlohmann::ordered_json& timings) {
  nlohmann::ordered_json j = meter.json();
  for (const auto& [k, v] : timings.items()) j[k] = v;
  WriteJson(dir + "/resources.json", j);
}

}  // namespace mobman
