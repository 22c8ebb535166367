// mdfbake pits: seamless pit and scratch maps (Kang 2010, section 2.4; MATH.md section 7).
// The options are the pits table (scene/pits_params.h) plus the files; the work is the
// pits stage (bake/pits.h).
#include <fmt/format.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "bake/pits.h"
#include "commands.h"
#include "common.h"
#include "params_cli.h"

namespace cli {

namespace {

struct PitsOptions {
  CommonOptions common;
  scene::PitsParams params;
  std::set<std::string> given;  // the flags of the table given (a preset fills the others)
  bake::PitsRequest request;
};

int runPits(PitsOptions& o) {
  o.request.pits = resolvePitsFlags(o.params, o.given);
  o.request.normalMap = o.common.output;
  Progress progress("pits", o.common.quiet);
  bake::StageResult result;
  try {
    result = bake::runPits(o.request, progress);
  } catch (const bake::InputError& e) {
    throw UsageError(e.what());
  } catch (const bake::Interrupted&) {
    progress.finish();
    std::fprintf(stderr, "mdfbake pits: interrupted; nothing written\n");
    return kExitInterrupted;
  }
  progress.finish();
  const nlohmann::json& s = result.summary;
  if (o.common.json) {
    std::cout << s.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  } else if (!o.common.quiet) {
    for (const auto& out : s["outputs"])
      progress.note(fmt::format("wrote {} ({}, {}x{}, {})", out["path"].get<std::string>(),
                                out["map"].get<std::string>(), s["width"].get<int>(),
                                s["height"].get<int>(), out["type"].get<std::string>()));
    progress.note(
        fmt::format("{} pits, {:.1f}% of the tile carved; {:.3f} s to place, {:.3f} s to draw "
                    "(the encoding overlaps it), {:.3f} s in all",
                    s["pits"].get<uint64_t>(), 100 * s["coverage"].get<double>(),
                    s["placeSeconds"].get<double>(), s["rasterSeconds"].get<double>(),
                    s["totalSeconds"].get<double>()));
  }
  return kExitOk;
}

}  // namespace

Command registerPits(CLI::App& root) {
  auto o = std::make_shared<PitsOptions>();
  CLI::App* cmd = root.add_subcommand(
      "pits",
      "Carve pits and scratches into a seamless tile (Kang 2010, section 2.4) and write its normal "
      "map, and optionally its height, pit ids, coverage mask and LEAN slope moments. Every "
      "parameter is also a key of a scene's [normal_map.pits].");
  addCommonOptions(*cmd, o->common, kOutput | kThreads | kQuiet | kJson,
                   "the normal map to write (.png, .tif or .exr)");
  addParams(*cmd, scene::pitsTable(), o->params, &o->given);
  bake::PitsRequest& r = o->request;
  cmd->add_option("--height", r.height, "also write the height map (.png, .tif or .exr)");
  cmd->add_option("--ids", r.ids, "also write the pit-id map (0: no pit)");
  cmd->add_option("--mask", r.mask, "also write the coverage mask (share of each texel carved)");
  cmd->add_option("--moments", r.moments, "also write the LEAN slope moments (.exr, 5 channels)");
  return {cmd, [o] {
            ThreadLimit limit(o->common.threads);
            return runPits(*o);
          }};
}

}  // namespace cli
