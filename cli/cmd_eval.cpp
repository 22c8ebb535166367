// mdfbake eval: the scripting interface to libmdf. Reads points (CSV), writes one value
// per line at full precision.
//
// Input lines (blank lines and lines starting with '#' are skipped):
//   qx,qy,dx,dy                      a disk point q and the tilt Δ (MATH.md section 1)
//   lx,ly,lz,vx,vy,vz,nx,ny,nz       light, view and perturbed normal (tangent space)
// Output: the MDF of the variant at h (the disk point, or normalize(l + v)); with --brdf
// (direction lines only) the specular BRDF as "r,g,b".
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "commands.h"
#include "common.h"
#include "eval_input.h"
#include "files/atomic_file.h"
#include "mdf/brdf.h"

namespace cli {

namespace {

struct EvalOptions {
  CommonOptions common;
  MaterialOptions material;
  std::string input;  // empty or "-": standard input
  std::string precision = "double";
  bool brdf = false;
};

// The values, in order, until the whole input was checked: in memory up to
// kMemoryBytes, then in an unnamed temporary file (unlinked at once, so that nothing is
// left behind on any exit). Memory stays bounded however long the input.
class Spool {
 public:
  static constexpr size_t kMemoryBytes = 1 << 20;
  ~Spool() {
    if (fd_ >= 0) ::close(fd_);
  }
  void append(std::string_view s) {
    if (fd_ < 0 && memory_.size() + s.size() <= kMemoryBytes) {
      memory_ += s;
      return;
    }
    if (fd_ < 0) spill();
    memory_ += s;
    if (memory_.size() >= kMemoryBytes) flushToFile();
  }
  // Calls f(chunk) on the whole content, in order.
  template <class F>
  void forEachChunk(F&& f) {
    if (fd_ < 0) {
      f(std::string_view(memory_));
      return;
    }
    flushToFile();
    std::string buffer(1 << 16, '\0');
    for (off_t at = 0;;) {
      const ssize_t n = ::pread(fd_, buffer.data(), buffer.size(), at);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) fail("read", errno);
      if (n == 0) break;
      f(std::string_view(buffer.data(), size_t(n)));
      at += n;
    }
  }

 private:
  [[noreturn]] void fail(const char* what, int err) {
    throw std::runtime_error(fmt::format("cannot {} the temporary file of the values in {}: {}",
                                         what, name_, std::strerror(err)));
  }
  void spill() {
    name_ = (std::filesystem::temp_directory_path() / "mdfbake-eval-XXXXXX").string();
    fd_ = ::mkstemp(name_.data());
    if (fd_ < 0) fail("create", errno);
    ::unlink(name_.c_str());
    name_ = std::filesystem::path(name_).parent_path().string();
  }
  void flushToFile() {
    for (size_t done = 0; done < memory_.size();) {
      const ssize_t n = ::write(fd_, memory_.data() + done, memory_.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fail("write", n < 0 ? errno : EIO);
      done += size_t(n);
    }
    memory_.clear();
  }
  std::string memory_;
  std::string name_;
  int fd_ = -1;
};

// Reads the input through the checked reader in 64 KiB blocks; read errors are errors.
// A directory is bad input (exit status 2).
void readInput(int fd, const std::string& name, EvalReader& reader) {
  struct stat st;
  if (::fstat(fd, &st) != 0)
    throw std::runtime_error(fmt::format("{}: {}", name, std::strerror(errno)));
  if (S_ISDIR(st.st_mode)) throw UsageError(name + ": is a directory; the input is a CSV file");
  std::vector<char> buffer(1 << 16);
  for (;;) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0)
      throw std::runtime_error(fmt::format("cannot read {}: {}", name, std::strerror(errno)));
    if (n == 0) break;
    if (!reader.feed(buffer.data(), size_t(n))) break;
  }
  reader.finish();
}

template <class T>
std::string evaluate(const EvalPoint& p, const mdf::Material<T>& m, bool brdf) {
  using V3 = mdf::Vec3<T>;
  const double* v = p.v;
  if (p.count == 4) {
    const auto tilt = mdf::Tilt<T>::fromDelta(mdf::Vec2<T>(T(v[2]), T(v[3])));
    return formatNumber(mdf::deformedMdf(m.variant, m.lobe, tilt, mdf::Vec2<T>(T(v[0]), T(v[1]))));
  }
  const V3 l = glm::normalize(V3(T(v[0]), T(v[1]), T(v[2])));
  const V3 e = glm::normalize(V3(T(v[3]), T(v[4]), T(v[5])));
  const auto tilt = mdf::Tilt<T>::fromNormal(glm::normalize(V3(T(v[6]), T(v[7]), T(v[8]))));
  if (brdf) {
    const V3 f = mdf::specularBrdf(m, tilt, l, e);
    return formatNumber(f.x) + "," + formatNumber(f.y) + "," + formatNumber(f.z);
  }
  const V3 sum = l + e;
  const T len = glm::length(sum);
  if (!(len > T(0))) return formatNumber(T(0));
  return formatNumber(mdf::deformedMdf(m.variant, m.lobe, tilt, V3(sum / len)));
}

// Streams the input: each good line is evaluated as it is read and its value spooled; a
// bad line stops the command before anything is written, however long the input.
int runEval(const EvalOptions& o) {
  if (!o.common.output.empty()) checkOutputPath("-o", o.common.output);
  const bool useFloat = o.precision == "float";
  const auto mf = o.material.material<float>();
  const auto md = o.material.material<double>();
  Spool spool;
  size_t count = 0;
  bool failed = false;
  auto onPoint = [&](const EvalPoint& p) {
    if (failed) return;  // after a bad line, only checking goes on
    spool.append(useFloat ? evaluate(p, mf, o.brdf) : evaluate(p, md, o.brdf));
    spool.append("\n");
    ++count;
  };
  const bool fromStdin = o.input.empty() || o.input == "-";
  EvalReader reader(fromStdin ? "<stdin>" : o.input, o.brdf, [&](const EvalPoint& p) {
    failed = failed || reader.errorCount() > 0;
    onPoint(p);
  });
  if (fromStdin) {
    readInput(STDIN_FILENO, "<stdin>", reader);
  } else {
    const int fd = ::open(o.input.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
      throw UsageError(
          fmt::format("{}: cannot open the input file: {}", o.input, std::strerror(errno)));
    struct Closer {
      int fd;
      ~Closer() { ::close(fd); }
    } closer{fd};
    readInput(fd, o.input, reader);
  }
  if (reader.errorCount() > 0) throw UsageError(reader.errorReport());

  if (!o.common.output.empty()) {
    render::AtomicFile file(o.common.output);
    spool.forEachChunk([&](std::string_view chunk) { file.write(chunk); });
    file.commit();
  } else if (!o.common.json) {
    spool.forEachChunk(
        [](std::string_view chunk) { std::fwrite(chunk.data(), 1, chunk.size(), stdout); });
  }
  if (o.common.json) {
    // The object through nlohmann-json, its last member "values" streamed after it: the
    // spooled numbers (formatNumber's text, no strings) need not be held in memory.
    nlohmann::json head = {{"command", "eval"},
                           {"variant", o.material.variant},
                           {"precision", o.precision},
                           {"count", count}};
    if (!o.common.output.empty()) head["output"] = o.common.output.string();
    std::string text = head.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    text.pop_back();  // the closing brace: "values" follows
    text += ",\"values\":[";
    std::fputs(text.c_str(), stdout);
    // The spooled lines as JSON: "a\nb\n" -> a,b (with --brdf "r,g,b\n" -> [r,g,b]).
    bool lineStart = true, first = true;
    spool.forEachChunk([&](std::string_view chunk) {
      std::string out;
      for (char c : chunk) {
        if (lineStart) {
          if (!first) out += ',';
          if (o.brdf) out += '[';
          first = lineStart = false;
        }
        if (c == '\n') {
          if (o.brdf) out += ']';
          lineStart = true;
        } else {
          out += c;
        }
      }
      std::fwrite(out.data(), 1, out.size(), stdout);
    });
    std::fputs("]}\n", stdout);
  }
  return kExitOk;
}

}  // namespace

Command registerEval(CLI::App& root) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = root.add_subcommand(
      "eval",
      "Evaluate an MDF variant or the BRDF at points read as CSV: 'qx,qy,dx,dy' (disk point and "
      "tilt) or 'lx,ly,lz,vx,vy,vz,nx,ny,nz' (light, view, normal; tangent space). One value per "
      "line, full precision.");
  cmd->add_option("input", o->input, "CSV file of points (default or '-': standard input)");
  addCommonOptions(*cmd, o->common, kOutput | kJson | kQuiet | kThreads,
                   "write the values to this file (atomically) instead of standard output");
  addMaterialOptions(*cmd, o->material, true);
  cmd->add_option("--precision", o->precision,
                  "arithmetic: float (the path shaders mirror) or double")
      ->check(CLI::IsMember({"float", "double"}))
      ->capture_default_str();
  cmd->add_flag("--brdf", o->brdf,
                "evaluate the specular BRDF (r,g,b per line) instead of the MDF");
  return {cmd, [o] {
            ThreadLimit limit(o->common.threads);
            return runEval(*o);
          }};
}

}  // namespace cli
