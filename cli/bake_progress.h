// The progress of mdfbake bake on standard error: a bar per stage and step, redrawn in
// place (clear to the end of the line, cut to the terminal's width so that it never
// wraps), shown from the step's start; and, under --jobs on a terminal, one combined line
// "[done/total] scene: stage: step N% | ..." that the parent draws from its children's
// progress records, with their other lines printed above it.
#pragma once

#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "bake/stage.h"

namespace cli {

// Set by the parent of --jobs children when it draws their progress: a child then writes
// progress records (bakeProgressRecord) on standard error instead of a bar.
constexpr const char* kProgressRecordsEnv = "MDFBAKE_BAKE_PROGRESS_RECORDS";

// The terminal's width in columns (80 when unknown), and `line` cut to fit in one fewer
// (at a UTF-8 character's start), so that the cursor stays on the line.
int terminalColumns();
std::string fitToWidth(std::string line, int columns);

// A bake's stage progress, "mdfbake <label>: step [###   ] 40% 3.2 s left".
// Mode Bar: drawn on the terminal; Records: one record line per percent for the parent;
// Silent: nothing (notes still printed unless quiet).
class BakeProgress final : public ::bake::Progress {
 public:
  enum class Mode { Bar, Records, Silent };
  BakeProgress(std::string label, Mode mode, bool quiet);
  ~BakeProgress() override;
  void step(std::string_view name) override;
  bool update(double fraction) override;
  void note(std::string_view message) override;
  void finish();

 private:
  void draw(double fraction);  // under mutex_
  std::string base_, label_;
  Mode mode_;
  bool quiet_, drawn_ = false;
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
  int lastPercent_ = -2;
};

// The parent's combined line under --jobs (terminal only): feed() takes a child's
// standard error as it comes, prints its lines above the status and takes its records;
// done() counts a finished scene. Every redraw clears to the end of the line.
class JobsStatus {
 public:
  explicit JobsStatus(size_t total);
  ~JobsStatus();
  void feed(size_t scene, const std::string& name, std::string_view bytes);
  void done(size_t scene);
  // Prints a line of the parent's own above the status.
  void print(const std::string& line);

 private:
  void clear();
  void draw();
  struct Running {
    std::string name, label, pending;
    int percent = -1;
  };
  std::map<size_t, Running> running_;
  size_t total_, done_ = 0;
  bool shown_ = false;
};

}  // namespace cli
