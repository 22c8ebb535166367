#include "common.h"

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <thread>

#include "files/atomic_file.h"
#include "mdf/metals.h"
#include "oiio/image_io.h"

namespace cli {

void addCommonOptions(CLI::App& cmd, CommonOptions& o, unsigned which,
                      const std::string& outputHelp) {
  if (which & kOutput) cmd.add_option("-o,--output", o.output, outputHelp);
  if (which & kThreads)
    cmd.add_option("--threads", o.threads, "worker threads (default: all cores)")
        ->check(CLI::Range(1, 1024));
  if (which & kQuiet)
    cmd.add_flag("-q,--quiet", o.quiet, "no progress, notes or summary on standard error");
  if (which & kJson)
    cmd.add_flag("--json", o.json, "print a machine-readable result (JSON) on standard output");
  if (which & kSeed)
    cmd.add_option("--seed", o.seed, "seed of the random numbers (same seed, same output)");
}

CLI::Validator finiteRange(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        double v;
        std::istringstream in(s);
        if (!(in >> v) || !in.eof()) return "not a number: " + s;
        if (!std::isfinite(v) || v < lo || v > hi)
          return fmt::format("{} is outside the allowed range [{}, {}]", s, lo, hi);
        return {};
      },
      fmt::format("FLOAT in [{}, {}]", lo, hi));
}

void addMaterialOptions(CLI::App& cmd, MaterialOptions& m, bool withFresnel) {
  cmd.add_option("--ex", m.ex, "Ashikhmin-Shirley exponent along the tangent (brushing) direction")
      ->check(finiteRange(0, 1e8))
      ->capture_default_str();
  cmd.add_option("--ey", m.ey, "Ashikhmin-Shirley exponent along the bitangent")
      ->check(finiteRange(0, 1e8))
      ->capture_default_str();
  std::vector<std::string> variants;
  std::string names;
  for (mdf::Variant v : mdf::kAllVariants) {
    variants.emplace_back(mdf::variantName(v));
    if (!names.empty()) names += '|';
    names += variants.back();
  }
  cmd.add_option("--variant", m.variant, "MDF variant: " + names)
      ->check(CLI::IsMember(variants))
      ->capture_default_str();
  if (withFresnel) {
    std::vector<std::string> metals;
    for (const auto& p : mdf::kMetalPresets) metals.emplace_back(p.name);
    auto* metal = cmd.add_option("--metal", m.metal, "metal preset for F0 (Schlick's Fresnel)")
                      ->check(CLI::IsMember(metals))
                      ->capture_default_str();
    cmd.add_option("--f0", m.f0, "F0 as linear RGB 'r,g,b' or one value in [0, 1]")
        ->excludes(metal);
  }
}

mdf::Variant MaterialOptions::parsedVariant() const {
  const auto v = mdf::parseVariant(variant);
  if (!v) throw UsageError("--variant " + variant + ": unknown variant");
  return *v;
}

mdf::Vec3<double> MaterialOptions::parsedF0() const {
  if (f0.empty()) {
    const auto m = mdf::findMetal(metal);
    if (!m) throw UsageError("--metal " + metal + ": unknown metal");
    return {m->f0[0], m->f0[1], m->f0[2]};
  }
  std::vector<double> c;
  std::stringstream ss(f0);
  std::string part;
  while (std::getline(ss, part, ',')) {
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != '\0' || !std::isfinite(v) || v < 0 || v > 1)
      throw UsageError("--f0 " + f0 + ": each component must be a number in [0, 1]");
    c.push_back(v);
  }
  if (c.size() == 1) return {c[0], c[0], c[0]};
  if (c.size() == 3) return {c[0], c[1], c[2]};
  throw UsageError("--f0 " + f0 + ": give one value or three ('r,g,b')");
}

struct ThreadLimit::Impl {
  std::optional<tbb::global_control> control;
};

ThreadLimit::ThreadLimit(int threads) : impl_(new Impl) {
  if (threads > 0)
    impl_->control.emplace(tbb::global_control::max_allowed_parallelism, size_t(threads));
}
ThreadLimit::~ThreadLimit() {
  delete impl_;
}

namespace {
std::atomic<bool> gInterrupted{false};
std::atomic<int> gSignal{0};  // the first of SIGINT, SIGTERM, SIGHUP received
// How long long work has to stop by itself after the first signal.
constexpr unsigned kInterruptGraceSeconds = 3;

// Async-signal-safe: atomics, alarm(), unlink() (in removeTemporariesNow) and _exit().
// The first signal sets the flag that long work polls; a second one, or the end of the
// grace time (SIGALRM), removes this process's temporaries and exits 128 + the first
// signal. While the file layer renames a set, the exit waits a second more.
extern "C" void onSigint(int sig) {
  const int savedErrno = errno;
  int first = 0;
  if (sig != SIGALRM && gSignal.compare_exchange_strong(first, sig)) {
    gInterrupted.store(true);
    ::alarm(kInterruptGraceSeconds);
  } else if (gSignal.load() != 0) {
    if (!render::removeTemporariesNow()) {
      ::alarm(1);
    } else {
      ::_exit(128 + gSignal.load());
    }
  }
  errno = savedErrno;
}
}  // namespace

bool interrupted() {
  return gInterrupted.load();
}
int interruptSignal() {
  return gSignal.load();
}
void installInterruptHandler() {
  struct sigaction action {};
  action.sa_handler = onSigint;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGALRM}) ::sigaction(sig, &action, nullptr);
  render::setInterruptCheck(&interrupted);
}

namespace {

// A whole number in [1, max], digits only; nullopt for anything else.
std::optional<int64_t> positiveCount(std::string_view s, int64_t max) {
  int64_t v = 0;
  const auto [end, err] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || err != std::errc() || end != s.data() + s.size() || v < 1 || v > max)
    return std::nullopt;
  return v;
}

[[noreturn]] void badKnob(const char* name, const char* value, const std::string& takes) {
  throw UsageError(fmt::format("environment variable {}=\"{}\": {}; unset it for the default", name,
                               value, takes));
}

}  // namespace

void applyEnvironmentLimits() {
  constexpr int64_t kMaxSide = int64_t(1) << 30;
  render::ReadLimits limits;
  if (const char* v = std::getenv("MDFBAKE_MAX_IMAGE_PIXELS")) {
    // A pixel count, or WxH: the limit on width x height, and on a side where larger.
    const std::string_view s(v);
    const size_t x = s.find_first_of("xX");
    std::optional<int64_t> n;
    if (x == std::string_view::npos) {
      n = positiveCount(s, int64_t(1) << 40);
    } else if (const auto w = positiveCount(s.substr(0, x), kMaxSide)) {
      if (const auto h = positiveCount(s.substr(x + 1), kMaxSide)) n = *w * *h;
    }
    if (!n || *n > int64_t(1) << 40)
      badKnob("MDFBAKE_MAX_IMAGE_PIXELS", v,
              "expected a pixel count or WxH, a whole number from 1 to 2^40");
    limits.maxPixels = *n;
    limits.maxValues = std::max(limits.maxValues, *n * 4);
    limits.maxSide = int(std::max<int64_t>(limits.maxSide, std::min(*n, kMaxSide)));
  }
  if (const char* v = std::getenv("MDFBAKE_MAX_IMAGE_CHANNELS")) {
    const auto n = positiveCount(v, 1024);
    if (!n) badKnob("MDFBAKE_MAX_IMAGE_CHANNELS", v, "expected a channel count from 1 to 1024");
    limits.maxChannels = int(*n);
  }
  // Only when given: setting them loads the image module, which a bake with nothing to do
  // never needs.
  if (std::getenv("MDFBAKE_MAX_IMAGE_PIXELS") || std::getenv("MDFBAKE_MAX_IMAGE_CHANNELS"))
    render::setReadLimits(limits);
  // Read by the mesh loader itself (render/mesh_file.h); checked here so that a bad value
  // is refused rather than ignored.
  if (const char* v = std::getenv("MDFBAKE_MAX_MESH_BYTES");
      v && !positiveCount(v, int64_t(1) << 50))
    badKnob("MDFBAKE_MAX_MESH_BYTES", v, "expected a byte count, a whole number from 1 to 2^50");
}

Progress::Progress(std::string label, bool quiet)
    : base_(label),
      label_(std::move(label)),
      quiet_(quiet),
      enabled_(!quiet && ::isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()) {}

void Progress::step(std::string_view name) {
  finish();
  std::lock_guard lock(mutex_);
  label_ = base_.empty() ? std::string(name) : base_ + ": " + std::string(name);
  enabled_ = !quiet_ && ::isatty(STDERR_FILENO);
  start_ = std::chrono::steady_clock::now();
}

void Progress::note(std::string_view message) {
  if (quiet_) return;
  std::lock_guard lock(mutex_);
  if (enabled_ && lastPercent_ >= 0) std::fprintf(stderr, "\r\033[K");
  lastPercent_ = -1;
  std::fprintf(stderr, "mdfbake %s: %.*s\n", base_.c_str(), int(message.size()), message.data());
}

Progress::~Progress() {
  finish();
}

bool Progress::update(double fraction) {
  if (interrupted()) return false;
  if (!enabled_) return true;
  const int percent = int(fraction * 100);
  std::lock_guard lock(mutex_);
  if (percent == lastPercent_) return true;
  lastPercent_ = percent;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double left = fraction > 0 ? elapsed * (1 - fraction) / fraction : 0;
  const int width = 30, filled = int(fraction * width);
  // \033[K clears what a longer earlier line left to the right of this one.
  std::fprintf(stderr, "\rmdfbake %s [%s%s] %3d%% %5.1f s left\033[K", label_.c_str(),
               std::string(size_t(filled), '#').c_str(),
               std::string(size_t(width - filled), ' ').c_str(), percent, left);
  std::fflush(stderr);
  return true;
}

void Progress::finish() {
  std::lock_guard lock(mutex_);
  if (enabled_ && lastPercent_ >= 0) std::fprintf(stderr, "\r\033[K");
  lastPercent_ = -1;
  enabled_ = false;
}

std::string oneLocation(std::string message, const std::string& given) {
  if (const size_t newline = message.find('\n'); newline != std::string::npos)
    return oneLocation(message.substr(0, newline), given) + "\n" +
           oneLocation(message.substr(newline + 1), given);
  if (!given.empty()) {
    std::error_code ec;
    const std::string absolute = std::filesystem::absolute(given, ec).lexically_normal().string();
    if (!ec && absolute != given) {
      const std::string both = given + ": " + absolute + ":";
      if (message.rfind(both, 0) == 0)
        message = given + message.substr(both.size() - 1);
      else if (message.rfind(absolute + ":", 0) == 0)
        message = given + message.substr(absolute.size());
    }
  }
  // "P: P: what" -> "P: what" and "P: P:4: what" -> "P:4: what", for a P without spaces
  // (a path).
  for (size_t at = 0;;) {
    const size_t colon = message.find(": ", at);
    if (colon == std::string::npos) break;
    const size_t space = message.rfind(' ', colon);
    const size_t start = space == std::string::npos ? 0 : space + 1;
    const std::string word = message.substr(start, colon - start);
    if (word.size() > 1 && message.compare(colon + 2, word.size() + 1, word + ":") == 0) {
      message.erase(start, colon + 2 - start);
      at = start;
    } else {
      at = colon + 2;
    }
  }
  return message;
}

void printLines(const std::string& command, const std::string& message, const std::string& given) {
  std::istringstream lines(oneLocation(message, given));
  std::string line;
  while (std::getline(lines, line))
    std::fprintf(stderr, "mdfbake %s: %s\n", command.c_str(), line.c_str());
}

std::string asGiven(const std::string& file, const std::string& given) {
  if (given.empty()) return file;
  std::error_code ec;
  const std::string absolute = std::filesystem::absolute(given, ec).lexically_normal().string();
  return !ec && file == absolute ? given : file;
}

std::string formatNumber(double v) {
  return fmt::format("{}", v);
}
std::string formatNumber(float v) {
  return fmt::format("{}", v);
}

}  // namespace cli
