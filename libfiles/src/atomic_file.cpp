#include "files/atomic_file.h"

#include <fcntl.h>
#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <mutex>
#include <set>
#include <stdexcept>
#include <system_error>
#include <utility>

namespace render {

namespace fs = std::filesystem;

namespace {

std::atomic<bool (*)()> gInterruptCheck{nullptr};

// --- The registry of temporaries: a fixed table of C strings the signal handler reads.
// A slot is free (0), being filled (1) or holds a name (2); only state-2 names are removed.
constexpr int kMaxTemporaries = 512;
struct Slot {
  std::atomic<int> state{0};
  char name[PATH_MAX];
};
Slot gSlots[kMaxTemporaries];
std::atomic<int> gCommitting{0};

int registerTemporary(const fs::path& tmp) {
  const std::string& s = tmp.native();
  if (s.size() >= PATH_MAX) throw std::runtime_error(tmp.string() + ": path too long");
  for (int k = 0; k < kMaxTemporaries; ++k) {
    int expected = 0;
    if (!gSlots[k].state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(gSlots[k].name, s.c_str(), s.size() + 1);
    gSlots[k].state.store(2);
    return k;
  }
  throw std::runtime_error(tmp.string() + ": more than " + std::to_string(kMaxTemporaries) +
                           " files open for writing at once");
}

void unregisterTemporary(int slot) {
  if (slot >= 0) gSlots[slot].state.store(0);
}

// --- Fault injection: write points counted process-wide.
std::atomic<long> gFaultAt{0}, gWritePoints{0};
std::atomic<int> gFaultErrno{ENOSPC};

// Counts one write point; false (errno set) when it is the injected fault.
bool writePoint() {
  const long n = ++gWritePoints;
  const long at = gFaultAt.load();
  if (at > 0 && n == at) {
    errno = gFaultErrno.load();
    return false;
  }
  return true;
}

[[noreturn]] void fail(const std::string& what, const fs::path& path, int err) {
  throw std::runtime_error("cannot " + what + " " + path.string() + ": " + std::strerror(err));
}

fs::path temporaryBeside(const fs::path& path, const char* kind = "tmp") {
  static std::atomic<unsigned> counter{0};
  // Appended piece by piece: 'literal' + string trips GCC 12's -Wrestrict false positive.
  std::string name = ".";
  name.append(path.stem().string()).append(".").append(kind);
  name.append(std::to_string(::getpid())).append("-").append(std::to_string(counter++));
  name.append(path.extension().string());
  fs::path tmp = path;
  tmp.replace_filename(name);
  return tmp;
}

// An existing destination must be a regular file (symbolic links followed).
void checkDestinationType(const fs::path& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return;  // a new name (or a dangling link)
  const char* kind = S_ISDIR(st.st_mode)    ? "a directory"
                     : S_ISFIFO(st.st_mode) ? "a FIFO"
                     : S_ISCHR(st.st_mode)  ? "a character device"
                     : S_ISBLK(st.st_mode)  ? "a block device"
                     : S_ISSOCK(st.st_mode) ? "a socket"
                     : S_ISREG(st.st_mode)  ? nullptr
                                            : "not a regular file";
  if (kind)
    throw std::runtime_error(path.string() + ": is " + std::string(kind) +
                             "; an output must be a regular file or a new name");
}

void checkInterrupt(const fs::path& path) {
  if (auto check = gInterruptCheck.load(); check && check())
    throw CommitInterrupted(path.string() + ": interrupted; the previous file is kept");
}

// fsync of the directory holding `path`, so that the rename itself is durable. Best
// effort: the rename is done, and reporting an error here would call a file that is in
// place a failure.
void syncDirectory(const fs::path& path) {
  const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

struct CommitGuard {
  CommitGuard() { ++gCommitting; }
  ~CommitGuard() { --gCommitting; }
};

}  // namespace

// --- AtomicFile

AtomicFile::AtomicFile(const fs::path& path) : path_(path), tmp_(temporaryBeside(path)) {
  if (path.filename().empty()) throw std::runtime_error(path.string() + ": is a directory");
  checkDestinationType(path);
  if (!path.parent_path().empty()) fs::create_directories(path.parent_path());
  slot_ = registerTemporary(tmp_);  // before open: a signal in between removes it too
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd_ < 0) {
    const int err = errno;
    unregisterTemporary(slot_);
    slot_ = -1;
    fail("create a temporary file for", path, err);
  }
}

AtomicFile::~AtomicFile() {
  discard();
}

AtomicFile::AtomicFile(AtomicFile&& o) noexcept
    : path_(std::move(o.path_)),
      tmp_(std::move(o.tmp_)),
      fd_(std::exchange(o.fd_, -1)),
      slot_(std::exchange(o.slot_, -1)),
      size_(o.size_.load()),
      appendAt_(o.appendAt_),
      committed_(o.committed_) {}

AtomicFile& AtomicFile::operator=(AtomicFile&& o) noexcept {
  if (this != &o) {
    discard();
    path_ = std::move(o.path_);
    tmp_ = std::move(o.tmp_);
    fd_ = std::exchange(o.fd_, -1);
    slot_ = std::exchange(o.slot_, -1);
    size_.store(o.size_.load());
    appendAt_ = o.appendAt_;
    committed_ = o.committed_;
  }
  return *this;
}

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (slot_ >= 0) {
    if (!committed_) ::unlink(tmp_.c_str());
    unregisterTemporary(slot_);
    slot_ = -1;
  }
}

void AtomicFile::writeAt(const void* data, size_t size, uint64_t offset) {
  if (fd_ < 0) throw std::logic_error("AtomicFile::write after close: " + path_.string());
  const char* p = static_cast<const char*>(data);
  size_t left = size;
  while (left > 0) {
    if (!writePoint()) fail("write", path_, errno);
    const ssize_t n = ::pwrite(fd_, p, left, off_t(offset));
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write", path_, errno);
    }
    if (n == 0) fail("write", path_, EIO);
    p += n;
    left -= size_t(n);
    offset += uint64_t(n);
  }
  // The largest end of a write; writeAt may run on several threads at once.
  uint64_t seen = size_.load();
  while (seen < offset && !size_.compare_exchange_weak(seen, offset)) {
  }
}

void AtomicFile::write(const void* data, size_t size) {
  writeAt(data, size, appendAt_);
  appendAt_ += size;
}

uint64_t AtomicFile::size() const {
  return size_.load();
}

void AtomicFile::close() {
  if (fd_ < 0) return;
  struct stat st;
  if (::fstat(fd_, &st) != 0) fail("check", path_, errno);
  if (uint64_t(st.st_size) != size_.load())
    throw std::runtime_error("cannot write " + path_.string() + ": " + std::to_string(st.st_size) +
                             " bytes on disk, " + std::to_string(size_.load()) + " written");
  if (!writePoint() || ::fsync(fd_) != 0) fail("write", path_, errno);
  const int fd = std::exchange(fd_, -1);
  if (!writePoint()) {
    const int err = errno;
    ::close(fd);
    fail("write", path_, err);
  }
  if (::close(fd) != 0) fail("write", path_, errno);
}

void AtomicFile::closeNoSync() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void AtomicFile::syncByName() {
  const int fd = ::open(tmp_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail("write", path_, errno);
  struct stat st;
  int err = 0;
  if (::fstat(fd, &st) != 0)
    err = errno;
  else if (!writePoint() || ::fsync(fd) != 0)
    err = errno;
  ::close(fd);
  if (err) fail("write", path_, err);
  if (st.st_size == 0) throw std::runtime_error("cannot write " + path_.string() + ": empty");
}

void AtomicFile::commit() {
  commitChecked(true);
}

void AtomicFile::commitEvenIfInterrupted() {
  commitChecked(false);
}

void AtomicFile::commitChecked(bool interruptible) {
  if (committed_) return;
  if (slot_ < 0) throw std::logic_error("AtomicFile::commit of a moved-from or discarded file");
  try {
    close();
    if (interruptible) checkInterrupt(path_);
    checkDestinationType(path_);
    {
      CommitGuard guard;
      if (!writePoint() || ::rename(tmp_.c_str(), path_.c_str()) != 0) fail("write", path_, errno);
      committed_ = true;
      unregisterTemporary(slot_);
      slot_ = -1;
    }
    syncDirectory(path_);
  } catch (...) {
    discard();
    throw;
  }
}

// --- OutputSet

struct OutputSet::Impl {
  std::vector<std::unique_ptr<AtomicFile>> files;
  std::set<fs::path> names;

  void add(std::unique_ptr<AtomicFile> f) {
    const fs::path key = fs::absolute(f->path()).lexically_normal();
    if (!names.insert(key).second)
      throw std::logic_error(f->path().string() + ": two outputs of one set have this name");
    files.push_back(std::move(f));
  }
};

OutputSet::OutputSet() : impl_(std::make_unique<Impl>()) {}
OutputSet::~OutputSet() = default;  // each AtomicFile removes its temporary

AtomicFile& OutputSet::create(const fs::path& path) {
  const fs::path key = fs::absolute(path).lexically_normal();
  if (impl_->names.count(key))
    throw std::logic_error(path.string() + ": two outputs of one set have this name");
  impl_->add(std::make_unique<AtomicFile>(path));
  return *impl_->files.back();
}

void OutputSet::adopt(AtomicFile&& file) {
  if (file.committed() || file.slot_ < 0)
    throw std::logic_error("OutputSet::adopt: " + file.path().string() + " is not a pending file");
  impl_->add(std::make_unique<AtomicFile>(std::move(file)));
}

void OutputSet::addText(const fs::path& path, std::string_view text) {
  create(path).write(text);
}

void OutputSet::close() {
  for (auto& f : impl_->files) f->close();
}

size_t OutputSet::size() const {
  return impl_->files.size();
}

std::vector<fs::path> OutputSet::paths() const {
  std::vector<fs::path> out;
  for (const auto& f : impl_->files) out.push_back(f->path());
  return out;
}

void OutputSet::commit() {
  auto& files = impl_->files;
  struct Backup {
    fs::path name;
    int slot = -1;
  };
  std::vector<Backup> backups(files.size());
  auto dropBackups = [&] {
    for (Backup& b : backups)
      if (b.slot >= 0) {
        ::unlink(b.name.c_str());
        unregisterTemporary(b.slot);
        b.slot = -1;
      }
  };
  size_t renamed = 0;
  try {
    for (auto& f : files) f->close();  // the fsyncs, before anything is renamed
    for (auto& f : files) {
      checkInterrupt(f->path());
      checkDestinationType(f->path());
    }
    CommitGuard guard;
    // Keep each previous file as a hard link, for the rollback.
    for (size_t k = 0; k < files.size(); ++k) {
      struct stat st;
      if (::lstat(files[k]->path().c_str(), &st) != 0) continue;  // a new name
      backups[k].name = temporaryBeside(files[k]->path(), "old");
      backups[k].slot = registerTemporary(backups[k].name);
      if (!writePoint() || ::link(files[k]->path().c_str(), backups[k].name.c_str()) != 0) {
        const int err = errno;
        unregisterTemporary(backups[k].slot);
        backups[k].slot = -1;
        // No hard links here (or a failure): the set is committed without a rollback
        // for this member, unless the error is a full disk or I/O.
        if (err == ENOSPC || err == EIO || err == EDQUOT) fail("write", files[k]->path(), err);
      }
    }
    for (; renamed < files.size(); ++renamed) {
      AtomicFile& f = *files[renamed];
      if (!writePoint() || ::rename(f.tmp_.c_str(), f.path_.c_str()) != 0)
        fail("write", f.path_, errno);
      f.committed_ = true;
    }
  } catch (...) {
    // Roll back the renames done: the previous file where there was one, none where
    // there was none; a previous file without a backup link cannot be restored.
    for (size_t k = 0; k < renamed; ++k) {
      const AtomicFile& f = *files[k];
      if (backups[k].slot >= 0) {
        if (::rename(backups[k].name.c_str(), f.path_.c_str()) == 0) {
          unregisterTemporary(backups[k].slot);
          backups[k].slot = -1;
        }
      } else if (backups[k].name.empty()) {
        ::unlink(f.path_.c_str());
      }
    }
    dropBackups();
    files.clear();  // removes the temporaries not renamed
    impl_->names.clear();
    throw;
  }
  dropBackups();
  for (auto& f : files) f->discard();  // unregisters; a committed file is not unlinked
  std::set<fs::path> synced;
  for (auto& f : files)
    if (synced.insert(f->path().parent_path()).second) syncDirectory(f->path());
  files.clear();
  impl_->names.clear();
}

// --- Free functions

void writeAtomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  AtomicFile file(path);
  file.closeNoSync();  // the writer opens the temporary by its name
  try {
    write(file.temporary());
    file.syncByName();
    file.commit();
  } catch (...) {
    file.discard();
    throw;
  }
}

void writeTextAtomically(const fs::path& path, std::string_view text) {
  AtomicFile file(path);
  file.write(text);
  file.commit();
}

void writeRecordAtomically(const fs::path& path, std::string_view text) {
  AtomicFile file(path);
  file.write(text);
  file.commitEvenIfInterrupted();
}

void setInterruptCheck(bool (*check)()) {
  gInterruptCheck.store(check);
}

void checkWritable(const fs::path& path) {
  std::error_code ec;
  // Missing directories are created when writing; the nearest existing one must be a
  // writable directory.
  fs::path dir = fs::absolute(path, ec).parent_path();
  while (!dir.empty() && !fs::exists(dir, ec) && dir != dir.parent_path()) dir = dir.parent_path();
  if (!fs::is_directory(dir, ec))
    throw std::runtime_error(path.string() + ": " + dir.string() + " is not a directory");
  if (path.filename().empty()) throw std::runtime_error(path.string() + ": is a directory");
  checkDestinationType(path);
  if (::access(dir.c_str(), W_OK) != 0)
    throw std::runtime_error(path.string() + ": directory " + dir.string() + " is not writable");
}

std::vector<fs::path> liveTemporaries() {
  std::vector<fs::path> out;
  for (Slot& s : gSlots)
    if (s.state.load() == 2) out.emplace_back(s.name);
  return out;
}

bool removeTemporariesNow() noexcept {
  if (gCommitting.load() > 0) return false;
  for (Slot& s : gSlots)
    if (s.state.load() == 2) ::unlink(s.name);
  return true;
}

bool commitInProgress() noexcept {
  return gCommitting.load() > 0;
}

void setWriteFaultForTesting(long nth, int error) {
  gFaultErrno.store(error);
  gWritePoints.store(0);
  gFaultAt.store(nth);
}

long writePointsForTesting() {
  return gWritePoints.load();
}

}  // namespace render
