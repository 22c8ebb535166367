// One declaration per parameter of a stage (oiiotool's `ap.arg` is the model): its name
// (the scene key, and the flag with '-' for '_'), its type and range, its help line and
// unit. The command-line parser (cli/params_cli.h), the scene reader (apply), --help, the
// man page's key list (a test holds them together) and the content key of the bake (key)
// all come from the one table. Values are typed once they pass it (a range is a
// ParamRange, not text), and each key read from a file keeps its SourceLoc.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace scene {

// Where a value was written: the file as named, its line (0: not from a file, or the
// file as a whole), the key ("normal_map.pits.radius") and the value as the file writes
// it (may be empty). str() is the message prefix "file:line: key" (pbrt's FileLoc and
// ErrorExit(&loc, ...)); stated() adds " = value".
struct SourceLoc {
  std::string file;
  int line = 0;
  std::string key;
  std::string value = {};
  std::string str() const;
  std::string stated() const;
};

// A number or a range [lo, hi], as written: `single` when one value was given (the
// canonical text is then "lo", else "lo:hi"; a single jitter J means [-J, J]).
struct ParamRange {
  double lo = 0, hi = 0;
  bool single = true;
  static ParamRange fixed(double v) { return {v, v, true}; }
  bool operator==(const ParamRange&) const = default;
};

// One item of an array of a scene file.
using ArrayItem = std::variant<int64_t, double, std::string>;

// A value as it came from a scene file or a flag (text), then as a table holds it once
// checked: a Range parameter's value is a ParamRange.
using Scalar = std::variant<bool, int64_t, double, std::string, std::vector<ArrayItem>, ParamRange>;

// A key of a scene table and where it was written.
struct RawEntry {
  std::string key;
  Scalar value;
  int line = 0;
  std::string written;  // the value as the file writes it ("\"100\"", "[0.02, 0.03]"); may be empty
};

// A scene table kept for a stage to read with its own ParamTable ([normal_map.pits],
// [lut], [preview], [reference], [report]).
struct RawTable {
  std::string path;  // "normal_map.pits"
  int line = 0;      // of the table's header
  std::vector<RawEntry> entries;
};

// The keys a table read, each with where it was written.
using GivenKeys = std::map<std::string, SourceLoc>;

// One error of a scene file: where, and the message after "file:line: ", which begins
// with the key ("normal_map.pits.radius = 0.3: a pit must fit ...").
struct Diagnostic {
  SourceLoc loc;
  std::string message;
  std::string str() const;  // "file:line: message"
};

// A value a parameter does not allow: the message says what is allowed.
struct ParamError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// A value its own range allows but the other parameters do not (a pit wider than half a
// tile, an angle with random orientation). `key` names the parameter to change (empty:
// the table as a whole); what() says what is wrong without naming it, so that the flag
// (ParamTable::flagMessage) or the scene key and line (sceneMessage) can be put before it.
struct ParamConflict : ParamError {
  ParamConflict(std::string param, const std::string& reason)
      : ParamError(reason), key(std::move(param)) {}
  std::string key;
};

enum class ParamKind { Flag, Integer, Real, Choice, Text, Range };

struct ParamInfo {
  std::string name;  // scene key: snake_case
  ParamKind kind;
  std::string allowed;  // "an integer in [1, 5000000]", "one of opengl, directx", ...
  std::string help;
  std::string unit;          // "tile units", "degrees", "pixels"; empty: none
  std::string flag() const;  // "--" + name with '-' for '_'
};

namespace detail {
// Checks and converts `v` for the parameter `info` (numbers in range, a member of the
// choices, integers integral; a Range's value as a ParamRange, lo <= hi); throws
// ParamError saying what is allowed.
Scalar check(const ParamInfo& info, const Scalar& v, double lo, double hi,
             const std::vector<std::string>& choices);
// Parses command-line text for the parameter's kind (then check()).
Scalar fromText(const ParamInfo& info, std::string_view text);
// The canonical text of a value: shortest round-trip numbers, no quotes, no "-0"; a range
// "lo" or "lo:hi", an array its items joined by ','.
std::string toText(const Scalar& v);
// A value as a scene file writes it: strings quoted, arrays in brackets.
std::string writtenText(const Scalar& v);
}  // namespace detail

template <class R>
class ParamTable {
 public:
  struct Param {
    ParamInfo info;
    double lo = 0, hi = 0;
    std::vector<std::string> choices;
    std::function<void(R&, const Scalar&)> set;
    std::function<Scalar(const R&)> get;
    // Text and Range parameters: checks what the kind's check cannot (a range's own rule)
    // and returns the canonical value (throws ParamError).
    std::function<Scalar(const Scalar&)> refine;
  };

  explicit ParamTable(std::string table) : table_(std::move(table)) {}

  ParamTable& flag(std::string name, bool R::*m, std::string help) {
    return add({{std::move(name), ParamKind::Flag, "true or false", std::move(help), {}},
                0,
                0,
                {},
                [m](R& r, const Scalar& v) { r.*m = std::get<bool>(v); },
                [m](const R& r) { return Scalar(r.*m); },
                {}});
  }
  template <class Int>
  ParamTable& integer(std::string name, Int R::*m, int64_t lo, int64_t hi, std::string help) {
    return add({{std::move(name),
                 ParamKind::Integer,
                 "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
                 std::move(help),
                 {}},
                double(lo),
                double(hi),
                {},
                [m](R& r, const Scalar& v) { r.*m = Int(std::get<int64_t>(v)); },
                [m](const R& r) { return Scalar(int64_t(r.*m)); },
                {}});
  }
  ParamTable& real(std::string name, double R::*m, double lo, double hi, std::string help) {
    return add({{std::move(name),
                 ParamKind::Real,
                 "a number in [" + detail::toText(lo) + ", " + detail::toText(hi) + "]",
                 std::move(help),
                 {}},
                lo,
                hi,
                {},
                [m](R& r, const Scalar& v) { r.*m = std::get<double>(v); },
                [m](const R& r) { return Scalar(r.*m); },
                {}});
  }
  ParamTable& choice(std::string name, std::string R::*m, std::vector<std::string> choices,
                     std::string help) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    return add({{std::move(name), ParamKind::Choice, "one of " + list, std::move(help), {}},
                0,
                0,
                std::move(choices),
                [m](R& r, const Scalar& v) { r.*m = std::get<std::string>(v); },
                [m](const R& r) { return Scalar(r.*m); },
                {}});
  }
  // Free text checked by `parse`, which returns its canonical form (ranges "A:B", sizes
  // "WxH", lists) or throws ParamError; `allowed` says what it takes.
  ParamTable& text(std::string name, std::string R::*m, std::string allowed,
                   std::function<std::string(std::string_view)> parse, std::string help) {
    return add({{std::move(name), ParamKind::Text, std::move(allowed), std::move(help), {}},
                0,
                0,
                {},
                [m](R& r, const Scalar& v) { r.*m = std::get<std::string>(v); },
                [m](const R& r) { return Scalar(r.*m); },
                [parse](const Scalar& v) { return Scalar(parse(std::get<std::string>(v))); }});
  }
  // A value written as text ("2048x1024") and held typed: `parse` checks the text and
  // returns the value (throws ParamError), `format` gives its canonical text, which the
  // content key and --help show; `allowed` says what it takes.
  template <class T>
  ParamTable& parsed(std::string name, T R::*m, std::string allowed,
                     std::function<T(std::string_view)> parse,
                     std::function<std::string(const T&)> format, std::string help) {
    return add({{std::move(name), ParamKind::Text, std::move(allowed), std::move(help), {}},
                0,
                0,
                {},
                [m, parse](R& r, const Scalar& v) { r.*m = parse(std::get<std::string>(v)); },
                [m, format](const R& r) { return Scalar(format(r.*m)); },
                [parse, format](const Scalar& v) {
                  return Scalar(format(parse(std::get<std::string>(v))));
                }});
  }
  // A number or a range [lo, hi] (a scene's array of two, "A:B" on the command line),
  // checked by `rule` (throws ParamError); `allowed` says what it takes.
  ParamTable& range(std::string name, ParamRange R::*m, std::string allowed,
                    std::function<void(const ParamRange&)> rule, std::string help) {
    return add({{std::move(name), ParamKind::Range, std::move(allowed), std::move(help), {}},
                0,
                0,
                {},
                [m](R& r, const Scalar& v) { r.*m = std::get<ParamRange>(v); },
                [m](const R& r) { return Scalar(r.*m); },
                [rule](const Scalar& v) {
                  rule(std::get<ParamRange>(v));
                  return v;
                }});
  }
  // The unit of the parameter declared last ("tile units"): shown in --help.
  ParamTable& unit(std::string u) {
    params_.back().info.unit = std::move(u);
    return *this;
  }

  const std::string& table() const { return table_; }
  const std::vector<Param>& params() const { return params_; }
  const Param* find(std::string_view name) const {
    for (const Param& p : params_)
      if (p.info.name == name) return &p;
    return nullptr;
  }

  // Sets one parameter from a checked value; throws ParamError ("key = v: allowed").
  void set(R& r, const Param& p, const Scalar& v) const {
    Scalar checked = detail::check(p.info, v, p.lo, p.hi, p.choices);
    if (p.refine) checked = p.refine(checked);
    p.set(r, checked);
  }
  void setText(R& r, const Param& p, std::string_view text) const {
    set(r, p, detail::fromText(p.info, text));
  }

  // Reads a scene table into r. Returns the keys it set, each with where it was written.
  // A bad key or value is a Diagnostic "source:line: table.key = value: what is allowed"
  // (or naming the unknown key and listing the known keys of the table): added to
  // `errors`, the other keys read on; without `errors`, thrown as a ParamError.
  GivenKeys apply(R& r, const RawTable& raw, const std::string& source,
                  std::vector<Diagnostic>* errors = nullptr) const {
    GivenKeys given;
    for (const RawEntry& e : raw.entries) {
      const SourceLoc loc{source, e.line, raw.path + "." + e.key};
      std::string message;
      if (const Param* p = find(e.key)) {
        try {
          set(r, *p, e.value);
          given[e.key] = loc;
          continue;
        } catch (const ParamError& err) {
          message = loc.key + " = " + (e.written.empty() ? detail::toText(e.value) : e.written) +
                    ": " + err.what();
        }
      } else {
        message =
            "unknown key '" + loc.key + "' (known keys of [" + raw.path + "]: " + knownKeys() + ")";
      }
      Diagnostic d{loc, std::move(message)};
      if (!errors) throw ParamError(d.str());
      errors->push_back(std::move(d));
    }
    return given;
  }

  // The canonical text of every parameter, one "name=value" a line: the content key's
  // share of the stage (the same values give the same text wherever the files are).
  std::string key(const R& r) const {
    std::string s;
    for (const Param& p : params_) s += p.info.name + "=" + detail::toText(p.get(r)) + "\n";
    return s;
  }

  // "--radius 0.3: <reason>", the value as r holds it.
  std::string flagMessage(const R& r, const ParamConflict& e) const {
    const Param* p = find(e.key);
    if (!p) return e.what();
    return p->info.flag() + " " + detail::toText(p->get(r)) + ": " + e.what();
  }
  // "source:line: table.key = value: <reason>" at the key's place in `given` (the
  // table's, `table`, when the key was not given).
  Diagnostic sceneMessage(const R& r, const ParamConflict& e, const GivenKeys& given,
                          const SourceLoc& table) const {
    const auto it = given.find(e.key);
    SourceLoc loc = it != given.end() ? it->second : table;
    const Param* p = find(e.key);
    if (p) loc.key = table.key + "." + e.key;
    const std::string what = p ? loc.key + " = " + detail::toText(p->get(r)) : table.key;
    return {loc, what + ": " + e.what()};
  }

  std::string knownKeys() const {
    std::string s;
    for (const Param& p : params_) s += (s.empty() ? "" : ", ") + p.info.name;
    return s;
  }

 private:
  ParamTable& add(Param p) {
    if (find(p.info.name)) throw std::logic_error("parameter declared twice: " + p.info.name);
    params_.push_back(std::move(p));
    return *this;
  }
  std::string table_;
  std::vector<Param> params_;
};

}  // namespace scene
