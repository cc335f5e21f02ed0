// reproduce's reports (docs/reproduction.md): the claims table and the
// figures' data as Markdown, and one self-contained HTML file that draws the
// paper's figures offline with the dashboard's own Vega-Lite specs
// (web/js/specs/study.js) and the pinned Vega libraries, both inlined.
#ifndef PLATOONLAB_CLI_REPORT_H_
#define PLATOONLAB_CLI_REPORT_H_

#include <string>
#include <vector>

#include "study/config_json.h"

namespace platoonlab::cli {

struct ReportInput {
  study::Json claims;   // platoonlab.claims/1 with provenance
  study::Json summary;  // platoonlab.summary/1 of the same run
  double seconds = 0;   // wall time of the run
};

// A script inlined into report.html (embedded at build time).
struct EmbeddedScript {
  const char* name;  // "vega", "vega-lite", "vega-embed", "specs/study.js", ...
  const char* text;  // empty when the build had no web/node_modules
};
const std::vector<EmbeddedScript>& EmbeddedReportScripts();

// Whether this binary carries the Vega libraries (web/node_modules at build
// time): without them report.html has tables and no figures, and the
// commands that write one say so on stderr.
bool ReportHasFigures();

// The warning those commands print when ReportHasFigures() is false.
inline constexpr const char* kNoFiguresWarning =
    "platoonlab: WARNING: this build has no web/node_modules (run `npm ci` in "
    "web/, then build again): report.html has tables but NO FIGURES";

// | claim | paper | our numbers | verdict (crash_rate) | verdict (any crash) |
std::string ClaimsTableMarkdown(const study::Json& claims);
std::string ReportMarkdown(const ReportInput& in);
std::string ReportHtml(const ReportInput& in);

}  // namespace platoonlab::cli

#endif  // PLATOONLAB_CLI_REPORT_H_
