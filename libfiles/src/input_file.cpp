#include "files/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace render {

namespace {

[[noreturn]] void refuse(const std::filesystem::path& path, const std::string& why) {
  throw InputError(path.string() + ": " + why);
}

}  // namespace

int openRegularFile(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) refuse(path, std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    refuse(path, std::strerror(err));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    refuse(path, S_ISDIR(st.st_mode)    ? "is a directory; an input must be a regular file"
                 : S_ISFIFO(st.st_mode) ? "is a FIFO; an input must be a regular file"
                 : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)
                     ? "is a device; an input must be a regular file"
                     : "is not a regular file");
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  return fd;
}

std::string readRegularFile(const std::filesystem::path& path, uint64_t maxBytes) {
  const int fd = openRegularFile(path);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) refuse(path, std::strerror(errno));
    if (n == 0) break;
    if (text.size() + size_t(n) > maxBytes)
      refuse(path, "more than " + std::to_string(maxBytes) + " bytes; not a file of this kind");
    text.append(buf, size_t(n));
  }
  return text;
}

}  // namespace render
