// mdfbake eval's CSV reader: bytes in, checked points out, in bounded memory (one field
// of at most kMaxFieldChars is kept, never a whole line). Also the entry point of the
// fuzz target fuzz_eval_csv (tests/fuzz).
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace cli {

// One good input line: 4 numbers (qx,qy,dx,dy) or 9 (l, v, n), all finite and checked
// (MATH.md section 1: |q| <= 1, |Δ| < 1; non-zero directions, n.z > 0).
struct EvalPoint {
  int count = 0;
  double v[9] = {};
  long line = 0;
};

class EvalReader {
 public:
  static constexpr size_t kMaxFieldChars = 256;     // longer: "too long", never stored whole
  static constexpr size_t kMaxLineBytes = 1 << 20;  // longer: reading stops (e.g. /dev/zero)
  static constexpr size_t kEchoChars = 60;          // of a bad field, quoted in the error
  static constexpr size_t kKeptErrors = 20;         // the rest are counted

  // `name` names the input in errors ("<stdin>", a path); brdf: lines must be directions.
  EvalReader(std::string name, bool brdf, std::function<void(const EvalPoint&)> onPoint);

  // Reads bytes; every good line completed is passed to onPoint, every bad one recorded.
  // Returns false once a line over kMaxLineBytes stopped the reading (an error recorded).
  bool feed(const char* data, size_t size);
  // The end of the input: a last line without its newline is taken.
  void finish();

  size_t errorCount() const { return errorCount_; }
  const std::vector<std::string>& errors() const { return errors_; }  // the first kKeptErrors
  // "N bad input lines:" and the kept errors, one a line; empty when there were none.
  std::string errorReport() const;

 private:
  void endField();
  void endLine();
  void error(const std::string& problem);

  std::string name_;
  bool brdf_;
  std::function<void(const EvalPoint&)> onPoint_;
  long lineNo_ = 1;
  size_t lineBytes_ = 0;
  bool stopped_ = false, skipLine_ = false, lineStarted_ = false;
  bool pendingCr_ = false;    // a '\r' held back: dropped before '\n', kept otherwise
  std::string field_;         // at most kMaxFieldChars + 1
  size_t fieldChars_ = 0;     // the field's true length
  size_t pendingBlanks_ = 0;  // blanks after a field's text: dropped unless text follows
  int fields_ = 0;
  EvalPoint point_;
  std::string problem_;  // the line's first problem
  size_t errorCount_ = 0;
  std::vector<std::string> errors_;
};

}  // namespace cli
