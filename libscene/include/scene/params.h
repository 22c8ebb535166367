// One declaration per parameter of a stage (oiiotool's `ap.arg` is the model): its name
// (the scene key, and the flag with '-' for '_'), its type and range, its help line. The
// command-line parser (cli/params_cli.h), the scene reader (apply), --help, the man
// page's key list and the content key of the bake (key) all come from the one table.
#pragma once

#include <cstdint>
#include <functional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace scene {

// A value as it came from a scene file or a flag, before a table checks it. Arrays of
// numbers arrive as text ("a:b" for two, "a,b,c" for more), as on the command line.
using Scalar = std::variant<bool, int64_t, double, std::string>;

// A key of a scene table with its line (0: not from a file).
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

enum class ParamKind { Flag, Integer, Real, Choice, Text };

struct ParamInfo {
  std::string name;  // scene key: snake_case
  ParamKind kind;
  std::string allowed;  // "an integer in [1, 5000000]", "one of opengl, directx", ...
  std::string help;
  std::string flag() const;  // "--" + name with '-' for '_'
};

namespace detail {
// Checks and converts `v` for the parameter `info` (numbers in range, a member of the
// choices, integers integral); throws ParamError saying what is allowed.
Scalar check(const ParamInfo& info, const Scalar& v, double lo, double hi,
             const std::vector<std::string>& choices);
// Parses command-line text for the parameter's kind (then check()).
Scalar fromText(const ParamInfo& info, std::string_view text);
// The canonical text of a value: shortest round-trip numbers, no quotes.
std::string toText(const Scalar& v);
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
    // Text parameters: checks and normalises the text (throws ParamError).
    std::function<std::string(std::string_view)> parseText;
  };

  explicit ParamTable(std::string table) : table_(std::move(table)) {}

  ParamTable& flag(std::string name, bool R::*m, std::string help) {
    return add({{std::move(name), ParamKind::Flag, "true or false", std::move(help)},
                0,
                0,
                {},
                [m](R& r, const Scalar& v) { r.*m = std::get<bool>(v); },
                [m](const R& r) { return Scalar(r.*m); },
                {}});
  }
  template <class Int>
  ParamTable& integer(std::string name, Int R::*m, int64_t lo, int64_t hi, std::string help) {
    return add({{std::move(name), ParamKind::Integer,
                 "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
                 std::move(help)},
                double(lo),
                double(hi),
                {},
                [m](R& r, const Scalar& v) { r.*m = Int(std::get<int64_t>(v)); },
                [m](const R& r) { return Scalar(int64_t(r.*m)); },
                {}});
  }
  ParamTable& real(std::string name, double R::*m, double lo, double hi, std::string help) {
    return add(
        {{std::move(name), ParamKind::Real,
          "a number in [" + detail::toText(lo) + ", " + detail::toText(hi) + "]", std::move(help)},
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
    return add({{std::move(name), ParamKind::Choice, "one of " + list, std::move(help)},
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
    return add({{std::move(name), ParamKind::Text, std::move(allowed), std::move(help)},
                0,
                0,
                {},
                [m](R& r, const Scalar& v) { r.*m = std::get<std::string>(v); },
                [m](const R& r) { return Scalar(r.*m); },
                std::move(parse)});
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
    if (p.parseText) checked = p.parseText(std::get<std::string>(checked));
    p.set(r, checked);
  }
  void setText(R& r, const Param& p, std::string_view text) const {
    set(r, p, detail::fromText(p.info, text));
  }

  // Reads a scene table into r. Returns the keys it set. Throws ParamError with the
  // message "source:line: table.key ...: what is allowed", or naming the unknown key and
  // listing the known keys of the table.
  std::set<std::string> apply(R& r, const RawTable& raw, const std::string& source) const {
    std::set<std::string> given;
    for (const RawEntry& e : raw.entries) {
      const Param* p = find(e.key);
      if (!p)
        throw ParamError(source + ":" + std::to_string(e.line) + ": unknown key '" + raw.path +
                         "." + e.key + "' (known keys of [" + raw.path + "]: " + knownKeys() + ")");
      try {
        set(r, *p, e.value);
      } catch (const ParamError& err) {
        throw ParamError(source + ":" + std::to_string(e.line) + ": " + raw.path + "." + e.key +
                         " = " + (e.written.empty() ? detail::toText(e.value) : e.written) + ": " +
                         err.what());
      }
      given.insert(e.key);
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
  // "source:line: table.key = value: <reason>", the line of the key in raw (of the
  // table's header when the key is not in the file).
  std::string sceneMessage(const R& r, const ParamConflict& e, const RawTable& raw,
                           const std::string& source) const {
    int line = raw.line;
    for (const RawEntry& entry : raw.entries)
      if (entry.key == e.key) line = entry.line;
    const Param* p = find(e.key);
    const std::string what =
        p ? raw.path + "." + e.key + " = " + detail::toText(p->get(r)) : raw.path;
    return source + ":" + std::to_string(line) + ": " + what + ": " + e.what();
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
