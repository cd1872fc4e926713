#include "mobman/model/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "mobman/model/errors.h"

namespace mobman {
namespace fs = std::filesystem;

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".partial") {
  // A stale temporary of an interrupted run, or anything planted under its
  // name, is removed first; unlink removes a symbolic link, not its target.
  if (::unlink(tmp_.c_str()) != 0 && errno != ENOENT) {
    throw OutputError("output file '" + tmp_ +
                      "' exists and cannot be removed: " + std::strerror(errno));
  }
  const int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw OutputError("output file '" + tmp_ + "' cannot be created: " + std::strerror(errno));
  }
  buf_ = std::make_unique<__gnu_cxx::stdio_filebuf<char>>(fd, std::ios::out | std::ios::binary);
  out_.rdbuf(buf_.get());
}

void AtomicFile::check() {
  if (!out_) {
    throw OutputError("output file '" + path_ +
                      "': the write failed (disk full, over a size limit or not writable)");
  }
}

AtomicFile::~AtomicFile() {
  if (buf_) buf_->close();
}

void AtomicFile::commit(Sync sync) {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  // The data reaches the disk before the name does: after a crash of the
  // machine, a file under its final name is complete too.
  const bool synced = ok && (sync == Sync::kCaller || ::fsync(buf_->fd()) == 0);
  const bool closed = buf_->close() != nullptr;
  buf_.reset();
  if (!ok || !closed) {
    throw OutputError("output file '" + path_ +
                      "': the write failed (disk full, over a size limit or not writable)");
  }
  if (!synced) throw OutputError("output file '" + path_ + "': cannot be synced to the disk");
  std::error_code ec;
  fs::rename(tmp_, path_, ec);
  if (ec)
    throw OutputError("output file '" + path_ + "' cannot be renamed into place: " + ec.message());
  committed_ = true;
}

void SyncFileSystem(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  const bool ok = fd >= 0 && ::syncfs(fd) == 0;
  const std::string why = std::strerror(errno);
  if (fd >= 0) ::close(fd);
  if (!ok) throw OutputError("output directory '" + dir + "' cannot be synced to the disk: " + why);
}

}  // namespace mobman
