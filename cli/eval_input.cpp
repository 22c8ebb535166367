#include "eval_input.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <system_error>
#include <utility>

namespace cli {

EvalReader::EvalReader(std::string name, bool brdf, std::function<void(const EvalPoint&)> onPoint)
    : name_(std::move(name)), brdf_(brdf), onPoint_(std::move(onPoint)) {}

void EvalReader::error(const std::string& problem) {
  ++errorCount_;
  if (errors_.size() < kKeptErrors)
    errors_.push_back(fmt::format("{}:{}: {}", name_, lineNo_, problem));
}

void EvalReader::endField() {
  const int index = ++fields_;
  if (!problem_.empty()) return;  // the line's first problem is the one reported
  double value = 0;
  const char* end = field_.data() + field_.size();
  const auto res = std::from_chars(field_.data(), end, value);
  // A bad field is quoted, cut to kEchoChars: a 100 MB field is not echoed whole.
  auto quoted = [&] {
    if (fieldChars_ <= kEchoChars) return fmt::format("'{}'", field_);
    return fmt::format("'{}...' ({} characters)", field_.substr(0, kEchoChars), fieldChars_);
  };
  if (field_.empty() || fieldChars_ > kMaxFieldChars || res.ec != std::errc() || res.ptr != end)
    problem_ = fmt::format("field {} {} is not a number", index, quoted());
  else if (!std::isfinite(value))
    problem_ = fmt::format("field {} {} is not finite", index, quoted());
  else if (index <= 9)
    point_.v[index - 1] = value;
}

void EvalReader::endLine() {
  if (lineStarted_ && !skipLine_) {
    endField();
    const double* v = point_.v;
    if (problem_.empty() && fields_ != 4 && fields_ != 9)
      problem_ = fmt::format("{} fields; expected 4 (qx,qy,dx,dy) or 9 (l, v, n)", fields_);
    if (problem_.empty() && brdf_ && fields_ != 9)
      problem_ = "--brdf needs directions: 9 fields lx,ly,lz,vx,vy,vz,nx,ny,nz";
    if (problem_.empty() && fields_ == 4) {
      if (std::hypot(v[0], v[1]) > 1)
        problem_ = "q is outside the unit disk (|q| > 1)";
      else if (std::hypot(v[2], v[3]) >= 1)
        problem_ = "the tilt is outside the open unit disk (|Δ| >= 1)";
    }
    if (problem_.empty() && fields_ == 9) {
      for (int k = 0; k < 3 && problem_.empty(); ++k)
        if (!(std::hypot(v[3 * k], v[3 * k + 1], v[3 * k + 2]) > 0))
          problem_ = fmt::format("{} is the zero vector", "lvn"[k]);
      if (problem_.empty() && !(v[8] > 0))
        problem_ = "the normal must have n.z > 0 (tangent space)";
    }
    if (problem_.empty()) {
      point_.count = fields_;
      point_.line = lineNo_;
      onPoint_(point_);
    } else {
      error(problem_);
    }
  }
  ++lineNo_;
  lineBytes_ = 0;
  lineStarted_ = skipLine_ = false;
  field_.clear();
  fieldChars_ = 0;
  pendingBlanks_ = 0;
  fields_ = 0;
  point_ = {};
  problem_.clear();
}

bool EvalReader::feed(const char* data, size_t size) {
  auto take = [&](char c) {
    if (c == '\n') {
      endLine();
      return;
    }
    if (++lineBytes_ > kMaxLineBytes) {
      error(fmt::format("longer than {} bytes; reading stopped", kMaxLineBytes));
      stopped_ = true;
      return;
    }
    if (skipLine_) return;
    const bool blank = c == ' ' || c == '\t';
    if (!lineStarted_) {
      if (blank) return;
      lineStarted_ = true;
      if (c == '#') {
        skipLine_ = true;
        return;
      }
    }
    if (c == ',') {
      endField();
      field_.clear();
      fieldChars_ = 0;
      pendingBlanks_ = 0;
      return;
    }
    if (blank) {
      if (fieldChars_ > 0) ++pendingBlanks_;  // leading blanks are dropped at once
      return;
    }
    for (; pendingBlanks_ > 0; --pendingBlanks_) {
      if (field_.size() <= kMaxFieldChars) field_ += ' ';
      ++fieldChars_;
    }
    if (field_.size() <= kMaxFieldChars) field_ += c;
    ++fieldChars_;
  };
  for (size_t k = 0; k < size && !stopped_; ++k) {
    const char c = data[k];
    if (pendingCr_) {
      pendingCr_ = false;
      if (c != '\n') take('\r');
    }
    if (c == '\r')
      pendingCr_ = true;
    else
      take(c);
  }
  return !stopped_;
}

void EvalReader::finish() {
  if (stopped_) return;
  pendingCr_ = false;  // a '\r' at the very end closes the last line, as before a '\n'
  if (lineStarted_ || lineBytes_ > 0) endLine();
}

std::string EvalReader::errorReport() const {
  if (errorCount_ == 0) return {};
  std::string msg = fmt::format("{} bad input line{}:", errorCount_, errorCount_ > 1 ? "s" : "");
  for (const std::string& e : errors_) msg += "\n  " + e;
  if (errorCount_ > errors_.size())
    msg += fmt::format("\n  ... and {} more", errorCount_ - errors_.size());
  return msg;
}

}  // namespace cli
