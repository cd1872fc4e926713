// The one writer of result files: a file written under a temporary name,
// synced and renamed into place when complete, created so that no link or
// file planted under either name is written through (docs/reliability.md).
#ifndef MOBMAN_MODEL_ATOMIC_FILE_H_
#define MOBMAN_MODEL_ATOMIC_FILE_H_

#include <ext/stdio_filebuf.h>
#include <memory>
#include <ostream>
#include <string>

namespace mobman {

/// A file written to `<path>.partial` and renamed to `<path>` by commit().
/// Destroyed without commit(), the partial file is left under its
/// temporary name, which no reader takes for a result. The temporary is
/// created with O_CREAT | O_EXCL | O_NOFOLLOW after removing any stale
/// entry of that name (a symbolic link is removed, never followed), and the
/// rename replaces a link planted under the final name instead of writing
/// through it: a write never reaches outside the run directory.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::ostream& stream() { return out_; }
  /// Throws OutputError naming the file if a write so far failed (the
  /// writers call it as they go, so a full disk stops a run early).
  void check();
  /// Who syncs the data to the disk: commit() itself (kFile), or the caller
  /// once for a whole set of files with SyncFileSystem (kCaller; a sweep's
  /// 100 000 configurations spent 0.3 ms each in fsync).
  enum class Sync {
    kFile,   ///< fsync before the rename
    kCaller  ///< the caller's SyncFileSystem, once for many files
  };
  /// Flushes, checks for write errors, syncs the data to the disk (unless
  /// `sync` is kCaller) and renames. Throws OutputError naming the file if
  /// the disk refused it.
  void commit(Sync sync = Sync::kFile);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string tmp_;
  std::unique_ptr<__gnu_cxx::stdio_filebuf<char>> buf_;
  std::ostream out_{nullptr};
  bool committed_ = false;
};

/// Syncs the file system that holds `dir` (syncfs): the data of every file
/// committed there with Sync::kCaller reaches the disk. Throws OutputError
/// naming dir.
void SyncFileSystem(const std::string& dir);

}  // namespace mobman

#endif  // MOBMAN_MODEL_ATOMIC_FILE_H_
