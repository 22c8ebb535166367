#include "scene/params.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdlib>

namespace scene {

std::string ParamInfo::flag() const {
  std::string f = "--" + name;
  for (char& c : f)
    if (c == '_') c = '-';
  return f;
}

std::string SourceLoc::str() const {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  if (!key.empty()) s += (s.empty() ? "" : ": ") + key;
  return s;
}

std::string SourceLoc::stated() const {
  return value.empty() ? str() : str() + " = " + value;
}

std::string Diagnostic::str() const {
  std::string s = loc.file;
  if (loc.line > 0) s += ":" + std::to_string(loc.line);
  return s + (s.empty() ? "" : ": ") + message;
}

namespace detail {

namespace {

std::string itemText(const ArrayItem& v) {
  if (const int64_t* i = std::get_if<int64_t>(&v)) return std::to_string(*i);
  if (const double* d = std::get_if<double>(&v)) return fmt::format("{}", *d == 0 ? 0.0 : *d);
  return std::get<std::string>(v);
}

double finiteNumber(const std::string& part) {
  char* end = nullptr;
  const double v = std::strtod(part.c_str(), &end);
  if (part.empty() || *end != '\0' || !std::isfinite(v))
    throw ParamError(fmt::format("'{}' is not a finite number", part));
  return v;
}

const char* kOneOrTwo = "give one value, or two for a range (lo:hi; in a scene, [lo, hi])";

// "V" or "A:B" ("A,B" too, as a list is written on the command line).
ParamRange rangeFromText(const std::string& s) {
  const auto sep = s.find_first_of(":,");
  if (sep == std::string::npos) return ParamRange::fixed(finiteNumber(s));
  if (s.find_first_of(":,", sep + 1) != std::string::npos) throw ParamError(kOneOrTwo);
  return {finiteNumber(s.substr(0, sep)), finiteNumber(s.substr(sep + 1)), false};
}

ParamRange toRange(const ParamInfo& info, const Scalar& v) {
  if (const int64_t* i = std::get_if<int64_t>(&v)) return ParamRange::fixed(double(*i));
  if (const double* d = std::get_if<double>(&v)) {
    if (!std::isfinite(*d)) throw ParamError(fmt::format("'{}' is not a finite number", *d));
    return ParamRange::fixed(*d);
  }
  if (const std::string* s = std::get_if<std::string>(&v)) return rangeFromText(*s);
  if (const ParamRange* r = std::get_if<ParamRange>(&v)) return *r;
  if (const auto* a = std::get_if<std::vector<ArrayItem>>(&v)) {
    if (a->size() != 2) throw ParamError(kOneOrTwo);
    double ends[2];
    for (size_t k = 0; k < 2; ++k) {
      const ArrayItem& item = (*a)[k];
      if (const int64_t* i = std::get_if<int64_t>(&item))
        ends[k] = double(*i);
      else if (const double* d = std::get_if<double>(&item); d && std::isfinite(*d))
        ends[k] = *d;
      else
        throw ParamError(fmt::format("'{}' is not a finite number", itemText(item)));
    }
    return {ends[0], ends[1], false};
  }
  throw ParamError("expected " + info.allowed);
}

}  // namespace

std::string toText(const Scalar& v) {
  if (const bool* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (const int64_t* i = std::get_if<int64_t>(&v)) return std::to_string(*i);
  if (const double* d = std::get_if<double>(&v)) return fmt::format("{}", *d == 0 ? 0.0 : *d);
  if (const ParamRange* r = std::get_if<ParamRange>(&v))
    return r->single ? toText(r->lo) : toText(r->lo) + ":" + toText(r->hi);
  if (const auto* a = std::get_if<std::vector<ArrayItem>>(&v)) {
    std::string joined;
    for (const ArrayItem& item : *a) {
      if (!joined.empty()) joined += ',';  // appended: GCC 12 -Wrestrict false positive on +
      joined += itemText(item);
    }
    return joined;
  }
  return std::get<std::string>(v);
}

std::string writtenText(const Scalar& v) {
  if (const std::string* s = std::get_if<std::string>(&v)) return "\"" + *s + "\"";
  if (const auto* a = std::get_if<std::vector<ArrayItem>>(&v)) {
    std::string text;
    for (const ArrayItem& item : *a) {
      const std::string* s = std::get_if<std::string>(&item);
      text += (text.empty() ? "[" : ", ") + (s ? "\"" + *s + "\"" : itemText(item));
    }
    return text.empty() ? "[]" : text + "]";
  }
  return toText(v);
}

Scalar check(const ParamInfo& info, const Scalar& v, double lo, double hi,
             const std::vector<std::string>& choices) {
  switch (info.kind) {
    case ParamKind::Flag:
      if (!std::holds_alternative<bool>(v)) throw ParamError("expected " + info.allowed);
      return v;
    case ParamKind::Integer: {
      const int64_t* i = std::get_if<int64_t>(&v);
      if (!i) throw ParamError("expected " + info.allowed);
      if (double(*i) < lo || double(*i) > hi) throw ParamError("must be " + info.allowed);
      return v;
    }
    case ParamKind::Real: {
      double d;
      if (const int64_t* i = std::get_if<int64_t>(&v))
        d = double(*i);
      else if (const double* p = std::get_if<double>(&v))
        d = *p;
      else
        throw ParamError("expected " + info.allowed);
      if (!std::isfinite(d) || d < lo || d > hi) throw ParamError("must be " + info.allowed);
      return d;
    }
    case ParamKind::Choice: {
      const std::string* s = std::get_if<std::string>(&v);
      if (!s) throw ParamError("expected " + info.allowed);
      for (const auto& c : choices)
        if (c == *s) return v;
      throw ParamError("must be " + info.allowed);
    }
    case ParamKind::Text:
      if (std::holds_alternative<bool>(v)) throw ParamError("expected " + info.allowed);
      return toText(v);  // a number or an array given where text is allowed (a list)
    case ParamKind::Range: {
      const ParamRange r = toRange(info, v);
      if (r.lo > r.hi) throw ParamError("the range is reversed (give lo:hi)");
      return r;
    }
  }
  throw ParamError("unknown parameter kind");
}

Scalar fromText(const ParamInfo& info, std::string_view text) {
  switch (info.kind) {
    case ParamKind::Flag:
      if (text == "true" || text == "1" || text.empty()) return true;
      if (text == "false" || text == "0") return false;
      throw ParamError("expected " + info.allowed);
    case ParamKind::Integer: {
      int64_t i = 0;
      const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), i);
      if (ec != std::errc() || end != text.data() + text.size() || text.empty())
        throw ParamError("expected " + info.allowed);
      return i;
    }
    case ParamKind::Real: {
      const std::string s(text);
      char* end = nullptr;
      const double d = std::strtod(s.c_str(), &end);
      if (s.empty() || end != s.c_str() + s.size()) throw ParamError("expected " + info.allowed);
      return d;
    }
    case ParamKind::Choice:
    case ParamKind::Text:
    case ParamKind::Range:
      return std::string(text);
  }
  throw ParamError("unknown parameter kind");
}

}  // namespace detail
}  // namespace scene
