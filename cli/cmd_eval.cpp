// mdfbake eval: the scripting interface to libmdf. Reads points (CSV), writes one value
// per line at full precision.
//
// Input lines (blank lines and lines starting with '#' are skipped):
//   qx,qy,dx,dy                      a disk point q and the tilt Δ (MATH.md section 1)
//   lx,ly,lz,vx,vy,vz,nx,ny,nz       light, view and perturbed normal (tangent space)
// Output: the MDF of the variant at h (the disk point, or normalize(l + v)); with --brdf
// (direction lines only) the specular BRDF as "r,g,b".
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "common.h"
#include "mdf/brdf.h"
#include "render/atomic_file.h"

namespace cli {

namespace {

struct EvalOptions {
  CommonOptions common;
  MaterialOptions material;
  std::string input;  // empty or "-": standard input
  std::string precision = "double";
  bool brdf = false;
};

struct Point {
  std::vector<double> v;  // 4 or 9 numbers
};

// Parses the whole input first: a bad line stops the command before anything is written.
std::vector<Point> readPoints(std::istream& in, const std::string& name, bool brdf) {
  std::vector<Point> points;
  std::vector<std::string> errors;
  std::string line;
  for (int lineNo = 1; std::getline(in, line); ++lineNo) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    Point p;
    std::string problem;
    size_t pos = 0;
    while (problem.empty()) {
      const size_t comma = line.find(',', pos);
      std::string field = line.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      const size_t a = field.find_first_not_of(" \t"), b = field.find_last_not_of(" \t");
      field = a == std::string::npos ? "" : field.substr(a, b - a + 1);
      double value = 0;
      const auto res = std::from_chars(field.data(), field.data() + field.size(), value);
      if (field.empty() || res.ec != std::errc() || res.ptr != field.data() + field.size())
        problem = fmt::format("field {} '{}' is not a number", p.v.size() + 1, field);
      else if (!std::isfinite(value))
        problem = fmt::format("field {} '{}' is not finite", p.v.size() + 1, field);
      p.v.push_back(value);
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
    if (problem.empty() && p.v.size() != 4 && p.v.size() != 9)
      problem = fmt::format("{} fields; expected 4 (qx,qy,dx,dy) or 9 (l, v, n)", p.v.size());
    if (problem.empty() && brdf && p.v.size() != 9)
      problem = "--brdf needs directions: 9 fields lx,ly,lz,vx,vy,vz,nx,ny,nz";
    if (problem.empty() && p.v.size() == 4) {
      if (std::hypot(p.v[0], p.v[1]) > 1) problem = "q is outside the unit disk (|q| > 1)";
      else if (std::hypot(p.v[2], p.v[3]) >= 1) problem = "the tilt is outside the open unit disk (|Δ| >= 1)";
    }
    if (problem.empty() && p.v.size() == 9) {
      for (int k = 0; k < 3 && problem.empty(); ++k) {
        const double len = std::hypot(p.v[3 * k], p.v[3 * k + 1], p.v[3 * k + 2]);
        if (!(len > 0)) problem = fmt::format("{} is the zero vector", "lvn"[k]);
      }
      if (problem.empty() && !(p.v[8] > 0)) problem = "the normal must have n.z > 0 (tangent space)";
    }
    if (!problem.empty()) {
      errors.push_back(fmt::format("{}:{}: {}", name, lineNo, problem));
      continue;
    }
    points.push_back(std::move(p));
  }
  if (!errors.empty()) {
    std::string msg = fmt::format("{} bad input line{}:", errors.size(), errors.size() > 1 ? "s" : "");
    for (size_t k = 0; k < errors.size() && k < 20; ++k) msg += "\n  " + errors[k];
    if (errors.size() > 20) msg += fmt::format("\n  ... and {} more", errors.size() - 20);
    throw UsageError(msg);
  }
  return points;
}

template <class T>
std::string evaluate(const Point& p, const mdf::Material<T>& m, bool brdf) {
  using V3 = mdf::Vec3<T>;
  const auto& v = p.v;
  if (v.size() == 4) {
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

int runEval(const EvalOptions& o) {
  if (!o.common.output.empty()) checkOutputPath("-o", o.common.output);
  std::vector<Point> points;
  if (o.input.empty() || o.input == "-") {
    points = readPoints(std::cin, "<stdin>", o.brdf);
  } else {
    std::ifstream in(o.input);
    if (!in) throw UsageError(o.input + ": cannot open the input file");
    points = readPoints(in, o.input, o.brdf);
  }
  const bool useFloat = o.precision == "float";
  const auto mf = o.material.material<float>();
  const auto md = o.material.material<double>();
  std::vector<std::string> values;
  values.reserve(points.size());
  for (const Point& p : points)
    values.push_back(useFloat ? evaluate(p, mf, o.brdf) : evaluate(p, md, o.brdf));

  std::string text;
  for (const auto& v : values) text += v + "\n";
  if (o.common.output.empty() && !o.common.json) {
    std::cout << text;
  } else if (!o.common.output.empty()) {
    render::writeTextAtomically(o.common.output, text);
  }
  if (o.common.json) {
    std::string arr;
    for (size_t k = 0; k < values.size(); ++k)
      arr += (k ? "," : "") + (o.brdf ? "[" + values[k] + "]" : values[k]);
    std::cout << fmt::format(
        "{{\"command\":\"eval\",\"variant\":\"{}\",\"precision\":\"{}\",\"count\":{},{}\"values\":[{}]}}\n",
        o.material.variant, o.precision, values.size(),
        o.common.output.empty() ? "" : fmt::format("\"output\":\"{}\",", o.common.output.string()), arr);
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
  cmd->add_option("--precision", o->precision, "arithmetic: float (the path shaders mirror) or double")
      ->check(CLI::IsMember({"float", "double"}))
      ->capture_default_str();
  cmd->add_flag("--brdf", o->brdf, "evaluate the specular BRDF (r,g,b per line) instead of the MDF");
  return {cmd, [o] {
            ThreadLimit limit(o->common.threads);
            return runEval(*o);
          }};
}

}  // namespace cli
