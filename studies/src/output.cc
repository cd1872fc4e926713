#include "output.h"

#include <fcntl.h>
#include <link.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "mobman/model/data_directory.h"
#include "mobman/model/errors.h"
#include "mobman/model/format.h"
#include "mobman/model/input_limits.h"
#include "provenance.h"

extern char** environ;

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

namespace {

// Locks the run directory for the rest of the process (flock on a
// descriptor kept open; O_CLOEXEC, so the plot scripts and a sweep's points
// do not inherit it): a second run into it is refused, even with --force,
// while this one runs. The kernel drops the lock when the process ends,
// however it ends.
void LockRunDirectory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    throw InputError("output directory '" + dir + "' cannot be opened: " + std::strerror(errno));
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    if (err == EWOULDBLOCK) {
      throw InputError("output directory '" + dir +
                       "' is in use by another mobman run; wait for it to end or choose "
                       "another --out");
    }
    throw InputError("output directory '" + dir + "' cannot be locked: " + std::strerror(err));
  }
  static std::vector<int> held;  // never closed: the lock lasts as long as the process
  held.push_back(fd);
}

// The directory with its parent resolved once (symbolic links among the
// parents are followed here, and the resolved path is the one printed and
// written to); a symbolic link as the run directory itself is refused, so
// that a link planted in an earlier run's directory cannot redirect this
// one's results.
std::string ResolveRunDirectory(const std::string& dir) {
  std::error_code ec;
  const fs::path p = fs::absolute(fs::path(dir).lexically_normal(), ec);
  if (ec) throw InputError("output directory '" + dir + "': " + ec.message());
  const fs::path name = p.filename().empty() ? p.parent_path().filename() : p.filename();
  const fs::path parent = p.filename().empty() ? p.parent_path().parent_path() : p.parent_path();
  // parent / name, not p: "link/" with its trailing slash would be followed.
  if (fs::is_symlink(fs::symlink_status(parent / name, ec))) {
    throw InputError("output directory '" + dir + "' is a symbolic link (to '" +
                     fs::read_symlink(parent / name, ec).string() +
                     "'); give the directory it points to, or another --out");
  }
  fs::create_directories(parent, ec);
  if (ec) {
    throw InputError("output directory '" + dir + "': its parent '" + parent.string() +
                     "' cannot be created: " + ec.message());
  }
  const fs::path real_parent = fs::canonical(parent, ec);
  if (ec) throw InputError("output directory '" + dir + "': " + ec.message());
  return (real_parent / name).string();
}

}  // namespace

std::string PrepareRunDirectory(const std::string& given, bool explicit_path, bool force) {
  std::error_code ec;
  const std::string dir = ResolveRunDirectory(given);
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
    LockRunDirectory(chosen);
    return chosen;
  }
  // The study's default name: the first free one, claimed by creating it
  // (create_directory is atomic), so two runs started together never share.
  for (int k = 2;; ++k) {
    ec.clear();
    if (fs::create_directory(chosen, ec)) {
      LockRunDirectory(chosen);
      return chosen;
    }
    if (ec) {
      throw InputError("output directory '" + chosen + "' cannot be created: " + ec.message());
    }
    chosen = dir + "-" + std::to_string(k);
  }
}

std::string ExistingOutputProblem(const std::string& path, bool force,
                                  const std::string& force_flag) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(path, ec);
  if (!fs::exists(st)) return "";
  if (!fs::is_regular_file(st) && !fs::is_symlink(st)) {
    return "'" + path + "' exists and is not a regular file; give the name of a file to write";
  }
  return force ? "" : "'" + path + "' exists; pass " + force_flag + " to overwrite it";
}

std::string CsvField(const std::string& text) {
  const bool quote = text.find_first_of(",\"\r\n") != std::string::npos ||
                     (!text.empty() && (text.front() == ' ' || text.back() == ' '));
  return quote ? CsvQuoted(text) : text;
}

std::string CsvQuoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

namespace {

// The one CSV format of every table: the header, then rows whose leading
// text cells are quoted where CsvField must and whose numbers have 17
// significant digits (a double's exact round trip).
void CsvHeader(std::ostream& o, const std::vector<std::string>& columns) {
  for (size_t i = 0; i < columns.size(); ++i) o << (i ? "," : "") << CsvField(columns[i]);
  o << "\n";
  o << std::setprecision(std::numeric_limits<double>::max_digits10);
}

void CsvRow(std::ostream& o, const std::vector<std::string>& text,
            const std::vector<double>& values) {
  for (size_t i = 0; i < text.size(); ++i) o << (i ? "," : "") << CsvField(text[i]);
  for (size_t i = 0; i < values.size(); ++i) o << (text.empty() && i == 0 ? "" : ",") << values[i];
  o << "\n";
}

}  // namespace

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns)
    : file_(path), n_(columns.size()) {
  CsvHeader(file_.stream(), columns);
}

void CsvWriter::row(const std::vector<double>& values) {
  if (values.size() != n_) {
    throw std::logic_error("CsvWriter::row: " + std::to_string(values.size()) + " values for " +
                           std::to_string(n_) + " columns");
  }
  CsvRow(file_.stream(), {}, values);
  file_.check();
}

void CsvWriter::rowText(const std::vector<std::string>& text, const std::vector<double>& values) {
  if (text.size() + values.size() != n_) {
    throw std::logic_error("CsvWriter::rowText: " + std::to_string(text.size() + values.size()) +
                           " values for " + std::to_string(n_) + " columns");
  }
  CsvRow(file_.stream(), text, values);
  file_.check();
}

void CsvTable::rowText(const std::vector<std::string>& t, const std::vector<double>& v) {
  if (t.size() + v.size() != columns.size()) {
    throw std::logic_error("CsvTable::rowText: " + std::to_string(t.size() + v.size()) +
                           " values for " + std::to_string(columns.size()) + " columns");
  }
  text.push_back(t);
  values.push_back(v);
}

std::string CsvText(const CsvTable& table) {
  std::ostringstream o;
  CsvHeader(o, table.columns);
  for (size_t i = 0; i < table.rows(); ++i) CsvRow(o, table.text[i], table.values[i]);
  return o.str();
}

void WriteCsv(const std::string& path, const CsvTable& table) {
  CsvWriter csv(path, table.columns);
  for (size_t i = 0; i < table.rows(); ++i) csv.rowText(table.text[i], table.values[i]);
  csv.commit();
}

namespace {

// The children RunProgram waits for (a sweep runs at most kMaxJobs at once),
// read by the signal handler: lock-free slots, 0 for free.
constexpr int kChildSlots = 2 * limits::kMaxJobs;
std::atomic<pid_t> g_children[kChildSlots];

int RegisterChild(pid_t pid) {
  for (int k = 0; k < kChildSlots; ++k) {
    pid_t free_slot = 0;
    if (g_children[k].compare_exchange_strong(free_slot, pid)) return k;
  }
  return -1;
}

extern "C" void StopChildrenAndExit(int sig) {
  for (auto& c : g_children) {
    const pid_t pid = c.load();
    if (pid > 0) ::kill(pid, sig);
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

void ForwardStopSignalsToChildren() {
  std::signal(SIGINT, StopChildrenAndExit);
  std::signal(SIGTERM, StopChildrenAndExit);
}

int RunProgram(const std::vector<std::string>& argv, const std::string& log, std::string* error) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (!log.empty()) {
    // A new file, as AtomicFile makes its temporary: whatever is under the
    // name (a link, a hard link to a file elsewhere) is removed, not written
    // through. (A log grows as the program runs; it is no result.)
    ::unlink(log.c_str());
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(),
                                     O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW, 0644);
    posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  }
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0].c_str(), &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    if (error) *error = argv[0] + " cannot be started: " + std::strerror(rc);
    return -1;
  }
  const int slot = RegisterChild(pid);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      if (slot >= 0) g_children[slot] = 0;
      if (error) *error = argv[0] + ": waitpid: " + std::strerror(errno);
      return -1;
    }
  }
  if (slot >= 0) g_children[slot] = 0;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string RunPlotScript(const std::string& script, const std::string& run_dir) {
  const std::string path = DataDirectory() + "/scripts/" + script;
  std::string error;
  const int rc = RunProgram({"/usr/bin/python3", path, run_dir}, "", &error);
  if (rc == 0) return "written";
  const std::string why = rc < 0 ? error
                                 : script + " exited with status " + std::to_string(rc) +
                                       " (python3 with matplotlib is needed; its message is above)";
  std::cerr << "mobman: warning: figures not drawn: " << why << "\n";
  return "failed: " + why;
}

nlohmann::ordered_json WithProvenance(const nlohmann::ordered_json& config) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  auto stamp = [&] {
    out["version"] = MobmanVersion();
    out["commit"] = MobmanCommit();
  };
  if (!config.contains("study")) stamp();
  for (const auto& [key, value] : config.items()) {
    if (key == "version" || key == "commit") continue;
    out[key] = value;
    if (key == "study") stamp();
  }
  return out;
}

void WriteJson(const std::string& path, const nlohmann::ordered_json& value) {
  AtomicFile f(path);
  // A name that is not UTF-8 is refused where it is read; replacing (U+FFFD)
  // is the last line of defence, so that a dump can never throw mid-write.
  f.stream() << value.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << "\n";
  f.commit();
}

void WriteOrRecordFailure(const std::string& dir, const std::function<void()>& write) {
  try {
    write();
  } catch (const OutputError& e) {
    try {
      WriteJson(dir + "/summary.json", {{"status", "output_failed"}, {"message", e.what()}});
    } catch (const OutputError&) {  // nothing fits any more: the message says it
    }
    throw;
  }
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
