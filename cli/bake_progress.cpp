// mdfbake bake's progress (bake_progress.h).
#include "bake_progress.h"

#include <fmt/format.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cstdio>

#include "common.h"

namespace cli {

namespace {

// A progress record: the marker, the percent and the label, on one line. The marker
// (ASCII unit separators) cannot begin a line a bake prints otherwise.
constexpr std::string_view kRecordMarker =
    "\x1f"
    "mdfbake-progress\x1f";

void writeAll(const std::string& s) {
  std::fwrite(s.data(), 1, s.size(), stderr);
  std::fflush(stderr);
}

}  // namespace

int terminalColumns() {
  winsize w{};
  if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col > 0) return int(w.ws_col);
  return 80;
}

std::string fitToWidth(std::string line, int columns) {
  const size_t room = size_t(std::max(columns - 1, 10));
  size_t chars = 0;
  for (size_t i = 0; i < line.size(); ++i) {
    if ((static_cast<unsigned char>(line[i]) & 0xC0) == 0x80) continue;  // a continuation
    if (chars++ == room) {
      line.resize(i);
      break;
    }
  }
  return line;
}

BakeProgress::BakeProgress(std::string label, Mode mode, bool quiet)
    : base_(label),
      label_(std::move(label)),
      mode_(quiet ? Mode::Silent : mode),
      quiet_(quiet),
      start_(std::chrono::steady_clock::now()) {
  std::lock_guard lock(mutex_);
  draw(-1);  // the stage's name at once, before any step reports
}

BakeProgress::~BakeProgress() {
  finish();
}

void BakeProgress::step(std::string_view name) {
  std::lock_guard lock(mutex_);
  label_ = base_ + ": " + std::string(name);
  start_ = std::chrono::steady_clock::now();
  lastPercent_ = -2;
  draw(-1);
}

bool BakeProgress::update(double fraction) {
  if (interrupted()) return false;
  if (mode_ == Mode::Silent) return true;
  std::lock_guard lock(mutex_);
  draw(fraction);
  return true;
}

void BakeProgress::draw(double fraction) {
  // Never backwards within a step: threads report their own fractions.
  const int percent = fraction < 0 ? -1 : int(std::min(fraction, 1.0) * 100);
  if (mode_ == Mode::Silent || percent == lastPercent_ || (percent >= 0 && percent < lastPercent_))
    return;
  lastPercent_ = percent;
  if (mode_ == Mode::Records) {
    writeAll(fmt::format("{}{}\x1f{}\n", kRecordMarker, percent, label_));
    return;
  }
  std::string line = "mdfbake " + label_;
  if (percent >= 0) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double left = fraction > 0 ? elapsed * (1 - fraction) / fraction : 0;
    const int width = 20, filled = int(std::min(fraction, 1.0) * width);
    line += fmt::format(" [{}{}] {:3d}% {:5.1f} s left", std::string(size_t(filled), '#'),
                        std::string(size_t(width - filled), ' '), percent, left);
  } else {
    line += " ...";
  }
  // \033[K clears what a longer earlier line left to the right of this one.
  writeAll("\r" + fitToWidth(line, terminalColumns()) + "\033[K");
  drawn_ = true;
}

void BakeProgress::note(std::string_view message) {
  if (quiet_) return;
  std::lock_guard lock(mutex_);
  std::string line = fmt::format("mdfbake {}: {}\n", base_, message);
  if (mode_ == Mode::Bar && drawn_) line = "\r\033[K" + line;
  writeAll(line);
  drawn_ = false;
  lastPercent_ = -2;  // the bar comes back at the next update
}

void BakeProgress::finish() {
  std::lock_guard lock(mutex_);
  if (mode_ == Mode::Bar && drawn_) writeAll("\r\033[K");
  drawn_ = false;
  if (mode_ != Mode::Silent) mode_ = Mode::Silent;
}

JobsStatus::JobsStatus(size_t total) : total_(total) {}

JobsStatus::~JobsStatus() {
  clear();
}

void JobsStatus::clear() {
  if (shown_) writeAll("\r\033[K");
  shown_ = false;
}

void JobsStatus::draw() {
  std::string line = fmt::format("mdfbake bake: [{}/{}]", done_, total_);
  bool first = true;
  for (const auto& [k, r] : running_) {
    line += first ? " " : " | ";
    first = false;
    line += r.name;
    if (!r.label.empty()) {
      // The label is "bake: NAME: stage: step"; the name is already there.
      const std::string prefix = "bake: " + r.name + ": ";
      line += ": " + (r.label.rfind(prefix, 0) == 0 ? r.label.substr(prefix.size()) : r.label);
    }
    if (r.percent >= 0) line += fmt::format(" {}%", r.percent);
  }
  writeAll("\r" + fitToWidth(line, terminalColumns()) + "\033[K");
  shown_ = true;
}

void JobsStatus::print(const std::string& line) {
  clear();
  writeAll(line + "\n");
  draw();
}

void JobsStatus::feed(size_t scene, const std::string& name, std::string_view bytes) {
  Running& r = running_[scene];
  r.name = name;
  r.pending.append(bytes);
  bool changed = false;
  for (size_t end; (end = r.pending.find('\n')) != std::string::npos;) {
    std::string line = r.pending.substr(0, end);
    r.pending.erase(0, end + 1);
    if (line.rfind(kRecordMarker, 0) == 0) {
      const std::string rest = line.substr(kRecordMarker.size());
      const size_t sep = rest.find('\x1f');
      if (sep != std::string::npos) {
        r.percent = std::atoi(rest.substr(0, sep).c_str());
        r.label = rest.substr(sep + 1);
        changed = true;
      }
      continue;
    }
    print(line);
    changed = false;
  }
  if (changed || !shown_) draw();
}

void JobsStatus::done(size_t scene) {
  const auto it = running_.find(scene);
  if (it != running_.end() && !it->second.pending.empty()) print(it->second.pending);
  running_.erase(scene);
  ++done_;
  draw();
}

}  // namespace cli
