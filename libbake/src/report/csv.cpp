// report.csv (writeReportCsv, bake/report.h): a line a row, the verdict's columns with it.
#include <fmt/format.h>

#include "report/common.h"

namespace bake {

void writeReportCsv(const ReportData& d, render::OutputSet& set, const fs::path& path) {
  const Verdict& v = reportVerdict(d);
  std::string csv =
      "id,technique,lut,filter,samples,frame_ms,bake_ms,rel_rmse,max_error,highlight_rel_rmse,psnr_"
      "db,"
      "shading_rel_rmse,vs_nmap,pareto,rank,image\n";
  for (size_t k = 0; k < d.rows.size(); ++k) {
    const ReportRow& r = d.rows[k];
    csv += fmt::format(
        "{},{},{},{},{},{:.6g},{:.6g},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g},{:.6g},{},{},{}\n", r.id,
        r.technique, r.lut, r.filter, r.samples, 1e3 * r.frameSeconds, 1e3 * r.bakeSeconds,
        r.relRmse, r.maxError, r.highlightRelRmse, r.psnrDb, r.shadingRelRmse, v.vsBaseline[k],
        v.pareto[k] ? "true" : "false", v.rank[k], r.image.lexically_relative(d.dir).string());
  }
  set.addText(path, csv);
}

}  // namespace bake
