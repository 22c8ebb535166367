// The file layer: every file mdfbake writes goes through here. A file is written to a
// temporary beside its destination, every write()'s result checked, fsync'd, and
// renamed over the destination; the directory is fsync'd after the rename (best effort). A failure
// or an interruption leaves the previous file (or none) and no partial one, and the error names the
// destination and the OS error (strerror).
//
// The temporaries this process made are tracked by exact name in a fixed-size table, so
// that a signal handler can remove them (removeTemporariesNow(), async-signal-safe).
// Only regular files, or names that do not exist yet, are destinations: a FIFO, a
// device node (/dev/null, /dev/full), a directory or a socket is refused.
#pragma once

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace render {

// What a commit throws when the interrupt check (setInterruptCheck) said stop: nothing was
// renamed, the previous files are in place and the temporaries removed. A stage turns it
// into its own "interrupted" rather than a failure.
struct CommitInterrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One file being written: a temporary beside `path`, opened on construction and
// registered for removal on a signal. Nothing touches `path` until commit(); without
// commit() the destructor removes the temporary.
class AtomicFile {
 public:
  // Creates the missing parent directories and the temporary (a hidden name in path's
  // directory, ".<stem>.tmp<pid>-<n><ext>", keeping the extension). Throws
  // std::runtime_error naming `path` when it is not a regular file or a new name, or
  // when the temporary cannot be created.
  explicit AtomicFile(const std::filesystem::path& path);
  ~AtomicFile();
  AtomicFile(AtomicFile&& other) noexcept;
  AtomicFile& operator=(AtomicFile&& other) noexcept;
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& temporary() const { return tmp_; }

  // Appends `size` bytes (short writes and EINTR retried). Throws std::runtime_error
  // "cannot write <path>: <strerror>" on any error. Thread-compatible, not thread-safe.
  void write(const void* data, size_t size);
  void write(std::string_view text) { write(text.data(), text.size()); }
  // Writes at `offset` without moving the append position (pwrite). Thread-safe
  // against other writeAt calls.
  void writeAt(const void* data, size_t size, uint64_t offset);
  // The file's size so far: the largest end of any write.
  uint64_t size() const;

  // Flushes the temporary to disk (fsync) and closes it, checking both and that its size
  // on disk is size(). Called by commit(); call it early to pay the fsync outside a set's
  // commit. Throws std::runtime_error naming `path`.
  void close();
  // close(), then renames the temporary over `path` and fsyncs the directory. Throws
  // (the temporary removed, `path` untouched) on an error, or CommitInterrupted when the
  // interrupt check (setInterruptCheck) says so.
  void commit();
  // commit() without the interrupt check: for bookkeeping that describes files already in
  // place (a bake's state and manifest), which must follow them even after Ctrl-C.
  void commitEvenIfInterrupted();
  bool committed() const { return committed_; }

 private:
  friend class OutputSet;
  friend void writeAtomically(const std::filesystem::path&,
                              const std::function<void(const std::filesystem::path&)>&);
  void discard() noexcept;
  void syncByName();  // for writers that write by name: fsync the file at tmp_
  void closeNoSync();
  void commitChecked(bool interruptible);
  std::filesystem::path path_, tmp_;
  int fd_ = -1;
  int slot_ = -1;  // registry slot of tmp_
  std::atomic<uint64_t> size_{0};
  uint64_t appendAt_ = 0;
  bool committed_ = false;
};

// The outputs of one stage, put into place together. Each member is written to its own
// temporary (create() / adopt()); commit() renames them all, in the order they were
// added, only after every one was written and flushed. If a rename fails, those already
// renamed are rolled back (the previous files are kept as hard links until the end of
// commit; on a file system without hard links a rollback restores what it can), so the
// previous set stays whole. Signals that would end the process wait until commit()
// returns. The destructor, or any exception, removes every temporary not committed.
// Add the manifest last: it then goes into place after the files it describes.
// Two members with the same destination (after lexical normalisation) are refused.
class OutputSet {
 public:
  OutputSet();
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  // A new member for `path`: write to the returned file, do not commit it yourself.
  // The reference stays valid for the set's life. Throws as AtomicFile's constructor,
  // or std::logic_error when `path` is already in the set.
  AtomicFile& create(const std::filesystem::path& path);
  // Takes a written, not committed file (e.g. ImageRowWriter::finish(OutputSet&)).
  void adopt(AtomicFile&& file);
  // A member holding `text`.
  void addText(const std::filesystem::path& path, std::string_view text);
  // Flushes and closes the members so far (AtomicFile::close), paying their fsyncs now
  // rather than in commit() (e.g. before timing work). Members may still be added.
  void close();
  // Renames every member over its destination; see above. Throws std::runtime_error
  // naming the file that failed (CommitInterrupted when the interrupt check says stop);
  // the set is then as before commit() (see above), and every temporary is removed. An
  // empty set commits nothing.
  void commit();
  size_t size() const;
  std::vector<std::filesystem::path> paths() const;  // the destinations, in order

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// For writers that can only write to a file name (an external library): creates the
// temporary, calls write(temporaryPath) and, when it returns without throwing, fsyncs the
// temporary by name, checks it is not empty, and renames it over `path`. Prefer AtomicFile
// (every write checked): a writer by name may not report a full disk. On any exception
// the temporary is removed and the exception propagates; `path` is untouched.
void writeAtomically(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path&)>& write);

// Writes text to `path` atomically (AtomicFile).
void writeTextAtomically(const std::filesystem::path& path, std::string_view text);
// The same, without the interrupt check (AtomicFile::commitEvenIfInterrupted): for a
// bake's state and manifest, written after an interrupt to describe what is on disk.
void writeRecordAtomically(const std::filesystem::path& path, std::string_view text);

// A process-wide check consulted before a rename (AtomicFile::commit, OutputSet::commit,
// writeAtomically): when it returns true (e.g. Ctrl-C was pressed), the temporaries are
// removed and the call throws CommitInterrupted, leaving `path` as it was. The CLI installs it;
// nullptr: none.
void setInterruptCheck(bool (*check)());

// Throws std::runtime_error naming the path when it is not a possible destination: an
// existing directory, FIFO, socket or device node (symbolic links followed), or when the
// nearest existing directory above it is not a writable directory (missing directories are
// created when writing). The check the CLI makes before long work, so that bad output
// paths fail at once, before anything is computed.
void checkWritable(const std::filesystem::path& path);

// The temporaries this process has open, by exact name (for tests and for a bake's
// clean-up of its own files). Not async-signal-safe.
std::vector<std::filesystem::path> liveTemporaries();

// Removes every registered temporary with unlink(). Async-signal-safe: the one call a
// signal handler makes before _exit(). Does nothing while a commit renames (returns
// false then; the caller retries later), true otherwise.
bool removeTemporariesNow() noexcept;

// True while an AtomicFile or OutputSet commit is renaming files (async-signal-safe):
// a signal handler that would end the process waits until it is false.
bool commitInProgress() noexcept;

// Fault injection for tests, process-wide. Every write point of the file layer (each
// write/pwrite call, fsync, close, rename, link) counts one; after this
// call the `nth` point from now (1-based) fails with `error` (ENOSPC: a full disk) as the
// OS would. nth = 0 turns it off. Thread-safe.
void setWriteFaultForTesting(long nth, int error = ENOSPC);
// Write points passed since the last setWriteFaultForTesting call.
long writePointsForTesting();

}  // namespace render
