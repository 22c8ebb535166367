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

namespace detail {

std::string toText(const Scalar& v) {
  if (const bool* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (const int64_t* i = std::get_if<int64_t>(&v)) return std::to_string(*i);
  if (const double* d = std::get_if<double>(&v)) return fmt::format("{}", *d == 0 ? 0.0 : *d);
  return std::get<std::string>(v);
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
      return toText(v);  // a number given where text is allowed ("0.02" for a range)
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
      return std::string(text);
  }
  throw ParamError("unknown parameter kind");
}

}  // namespace detail
}  // namespace scene
