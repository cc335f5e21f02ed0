#include "cli/report.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include "simcore/catalogue.h"

namespace platoonlab::cli {
namespace {

using study::Json;

std::string Num(double v, const char* fmt = "%.4g") {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::string NumOf(const Json& j, const char* fmt = "%.4g") {
  return j.is_number() ? Num(j.get<double>(), fmt) : "-";
}

// One number of a claim's evidence: "SD@0 crash_rate 0.106 [0.098, 0.114]".
std::string NumberText(const Json& n) {
  std::string s = n.value("point", "") + " ";
  if (n.contains("crashes")) {
    s += "crashes at cars " + std::to_string(n.value("first_car", 2)) + "..:";
    for (const Json& c : n["crashes"]) {
      s += ' ';
      s += NumOf(c);
    }
    return s;
  }
  s += n.value("metric", "") + " " + NumOf(n["value"]);
  if (n.contains("ci95") && n["ci95"].is_array()) {
    s += " [" + NumOf(n["ci95"][0]) + ", " + NumOf(n["ci95"][1]) + "]";
  }
  return s;
}

std::string NumbersText(const Json& evidence, size_t most) {
  std::string s;
  if (!evidence.contains("numbers")) return s;
  size_t k = 0;
  for (const Json& n : evidence["numbers"]) {
    if (k == most) {
      s += "; …";
      break;
    }
    if (k++) s += "; ";
    s += NumberText(n);
  }
  return s;
}

std::string OtherVerdict(const Json& claim) {
  if (!claim.contains("readings")) return "(same)";
  return claim["readings"]["any_crash_probability"].value("verdict", "");
}

std::string MdCell(std::string s) {
  std::string out;
  for (char c : s) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

std::string Html(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// Text that sits inside <script>: nothing in it may close the element early.
// JSON: every "</" is written "<\/" (the same string in JSON). Scripts: only
// "</script" (case-insensitive) is, which leaves regular expressions such as
// /</g alone; the inlined libraries contain none (nor "<!--").
std::string ScriptSafe(const std::string& s, bool json) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    bool escape = false;
    if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') {
      escape = json;
      if (!json && i + 8 <= s.size()) {
        std::string tag = s.substr(i + 2, 6);
        for (char& c : tag) c = static_cast<char>(std::tolower(c));
        escape = tag == "script";
      }
    }
    if (escape) {
      out += "<\\/";
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

// An ES module of web/js as a classic script: its imports dropped (every module
// of the bundle shares one scope) and "export " removed.
std::string ModuleAsScript(const std::string& text) {
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.rfind("import ", 0) == 0) continue;
    if (line.rfind("export ", 0) == 0) line = line.substr(7);
    out += line + "\n";
  }
  return out;
}

std::string Provenance(const ReportInput& in) {
  const Json& p = in.claims["provenance"];
  std::string s = "seed " + std::to_string(p.value("seed", 0)) + ", " +
                  std::to_string(p.value("iterations", 0)) +
                  " iterations per point for DB, SD, SMC and " +
                  std::to_string(p.value("tked_iterations", 0)) +
                  " for TKED, MPR 0:1:0.1; " + Num(in.seconds, "%.1f") +
                  " s wall; platoonlab " + p.value("version", "");
  if (p["git_commit"].is_string())
    s += " (" + p["git_commit"].get<std::string>().substr(0, 12) + ")";
  if (p.contains("calibration")) {
    const Json& c = p["calibration"];
    s += "; calibrated " + c.value("key", "") + " = " + NumOf(c["value"]) +
         " (MPR-0 crash rate " + NumOf(c["mpr0_crash_rate"]) + ")";
  }
  return s;
}

const Json* FindPoint(const Json& summary, const std::string& algorithm,
                      double mpr) {
  for (const Json& p : summary["points"]) {
    if (p["algorithm"] == algorithm &&
        std::fabs(p["mpr"].get<double>() - mpr) < 1e-9)
      return &p;
  }
  return nullptr;
}

// The algorithms' columns: the catalogue's (simcore/catalogue.h), in its
// order; a summary without one shows "-".
std::vector<const char*> AlgorithmColumns() {
  std::vector<const char*> names;
  for (const simcore::AlgorithmInfo& a : simcore::AlgorithmCatalogue())
    names.push_back(a.name);
  return names;
}

// "|---|---|...": the MPR's column and one per algorithm.
std::string RuleRow(size_t columns) {
  std::string row = "|---|";
  for (size_t i = 0; i < columns; ++i) row += "---|";
  return row + "\n";
}

std::string FiguresMarkdown(const Json& summary) {
  const std::vector<const char*> algorithms = AlgorithmColumns();
  std::ostringstream o;
  std::vector<double> mprs;
  for (int i = 0; i <= 10; ++i) mprs.push_back(i / 10.0);
  auto table = [&](const std::string& title, auto cell) {
    o << "### " << title << "\n\n| MPR |";
    for (const char* a : algorithms) o << " " << a << " |";
    o << "\n" << RuleRow(algorithms.size());
    for (double m : mprs) {
      o << "| " << Num(m, "%.1f") << " |";
      for (const char* a : algorithms) {
        const Json* p = FindPoint(summary, a, m);
        o << " " << (p ? cell(*p) : "-") << " |";
      }
      o << "\n";
    }
    o << "\n";
  };
  table("Crash rate vs MPR (crashes per follower and iteration, 95 % CI)",
        [](const Json& p) {
          return NumOf(p["crash_rate"]) + " [" +
                 NumOf(p["crash_rate_ci95"][0]) + ", " +
                 NumOf(p["crash_rate_ci95"][1]) + "]";
        });
  table("Share of platoons with a crash vs MPR",
        [](const Json& p) { return NumOf(p["any_crash_probability"]); });
  table("Energy loss per iteration vs MPR (kJ)", [](const Json& p) {
    return NumOf(p["mean_energy_loss_per_iteration_kj"]);
  });
  table("Energy loss per crash vs MPR (kJ, mean)", [](const Json& p) {
    const Json& e = p["energy_loss_per_crash_kj"];
    return e.is_object() ? NumOf(e["mean"]) : std::string("-");
  });
  for (const char* a : algorithms) {
    o << "### " << a << ": crashes by car per MPR\n\n| MPR |";
    const Json* first = FindPoint(summary, a, 0);
    if (!first) continue;
    for (const Json& c : (*first)["by_car"]) o << " " << c["car"] << " |";
    o << "\n|---|";
    for (size_t i = 0; i < (*first)["by_car"].size(); ++i) o << "---|";
    o << "\n";
    for (double m : mprs) {
      const Json* p = FindPoint(summary, a, m);
      if (!p) continue;
      o << "| " << Num(m, "%.1f") << " |";
      for (const Json& c : (*p)["by_car"]) o << " " << c["crashes"] << " |";
      o << "\n";
    }
    o << "\n";
  }
  for (double m : {0.2, 0.5, 0.8}) {
    o << "### Energy loss per crash at MPR " << Num(m, "%.1f")
      << " (histogram: crashes per bin, non-empty bins)\n\n";
    o << "| bin (kJ) |";
    for (const char* a : algorithms) o << " " << a << " |";
    o << "\n" << RuleRow(algorithms.size());
    const Json* ref = FindPoint(summary, "SD", m);
    if (!ref) continue;
    const Json& edges = (*ref)["energy_histogram"]["edges_kj"];
    for (size_t b = 0; b + 1 < edges.size(); ++b) {
      std::string row;
      bool any = false;
      for (const char* a : algorithms) {
        const Json* p = FindPoint(summary, a, m);
        const int64_t c =
            p ? (*p)["energy_histogram"]["counts"][b].get<int64_t>() : 0;
        any = any || c > 0;
        row += ' ';
        row += std::to_string(c);
        row += " |";
      }
      if (any)
        o << "| " << NumOf(edges[b]) << "–" << NumOf(edges[b + 1]) << " |"
          << row << "\n";
    }
    o << "\n";
  }
  return o.str();
}

}  // namespace

std::string ClaimsTableMarkdown(const Json& claims) {
  std::ostringstream o;
  o << "| # | claim | the paper | our numbers (95 % CI) | verdict (crash_rate) "
       "| verdict (any_crash_probability) |\n"
       "|---|---|---|---|---|---|\n";
  for (const Json& c : claims["claims"]) {
    const Json& e = c["evidence"];
    std::string ours = e.value("summary", "");
    const std::string nums = NumbersText(e, 4);
    if (!nums.empty()) ours += " — " + nums;
    o << "| " << c.value("id", "") << " | " << MdCell(c.value("text", ""))
      << " | "
      << MdCell(std::string("\"").append(c.value("paper", "")) + "\" (" +
                c.value("source", "") + ")")
      << " | " << MdCell(ours) << " | **" << c.value("verdict", "") << "** | "
      << OtherVerdict(c) << " |\n";
  }
  return o.str();
}

std::string ReportMarkdown(const ReportInput& in) {
  std::ostringstream o;
  o << "# The paper's claims, checked\n\n"
    << "Yang, Wang, Pei et al., \"Longitudinal Safety Analysis For "
       "Heterogeneous Platoon Of Automated And Human Vehicles\": "
    << Provenance(in)
    << ". Verdicts and tests: docs/reproduction.md; every "
       "number and interval is in claims.json.\n\n"
    << "## Claims\n\n"
    << ClaimsTableMarkdown(in.claims) << "\n## Figures' data\n\n"
    << FiguresMarkdown(in.summary);
  return o.str();
}

bool ReportHasFigures() {
  int libs = 0;
  for (const EmbeddedScript& s : EmbeddedReportScripts()) {
    const std::string name = s.name;
    if (name == "vega" || name == "vega-lite" || name == "vega-embed") {
      if (s.text[0] == '\0') return false;
      ++libs;
    }
  }
  return libs == 3;
}

std::string ReportHtml(const ReportInput& in) {
  std::ostringstream o;
  o << "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta "
       "charset=\"utf-8\">\n<title>PlatoonLab: the paper's claims</title>\n"
    << "<style>\nbody{font-family:system-ui,sans-serif;margin:2em;max-width:"
       "1100px}\ntable{border-collapse:collapse;font-size:13px}\ntd,th{border:"
       "1px solid #ccc;padding:4px 6px;vertical-align:top}\n.pass{background:"
       "#d8f0d8}.fail{background:#f6d5d5}.partial{background:#fbefc8}"
       ".not_covered,.info{background:#eee}\n.figure{width:100%;margin:1.5em "
       "0}\n</style>\n";
  bool have_libs = true;
  std::string bundle;
  for (const EmbeddedScript& s : EmbeddedReportScripts()) {
    const std::string name = s.name;
    if (name == "vega" || name == "vega-lite" || name == "vega-embed") {
      have_libs = have_libs && s.text[0] != '\0';
      o << "<script>" << ScriptSafe(s.text, false) << "</script>\n";
    } else {
      bundle += "// web/js/" + name + "\n" + ModuleAsScript(s.text);
    }
  }
  o << "</head>\n<body>\n<h1>The paper's claims, checked</h1>\n<p>"
    << Html(Provenance(in)) << "</p>\n<h2>Claims</h2>\n<table>\n<tr><th>#</th>"
    << "<th>claim</th><th>the paper</th><th>our numbers (95 % CI)</th>"
       "<th>verdict (crash_rate)</th><th>verdict "
       "(any_crash_probability)</th></tr>\n";
  for (const Json& c : in.claims["claims"]) {
    const Json& e = c["evidence"];
    const std::string v = c.value("verdict", "");
    const std::string v2 = OtherVerdict(c);
    o << "<tr><td>" << Html(c.value("id", "")) << "</td><td>"
      << Html(c.value("text", "")) << "</td><td>&ldquo;"
      << Html(c.value("paper", "")) << "&rdquo; ("
      << Html(c.value("source", "")) << ")</td><td>"
      << Html(e.value("summary", "")) << "<br><small>"
      << Html(NumbersText(e, 6)) << "</small></td><td class=\"" << Html(v)
      << "\">" << Html(v) << "</td><td class=\"" << Html(v2) << "\">"
      << Html(v2) << "</td></tr>\n";
  }
  o << "</table>\n<h2>Figures</h2>\n";
  if (!have_libs) {
    o << "<p id=\"no-figures\">This build of platoonlab had no "
         "web/node_modules (run <code>npm ci</code> in web/ and rebuild): no "
         "figures.</p>\n";
  }
  o << "<div id=\"figures\"></div>\n"
    << "<script type=\"application/json\" id=\"summary-data\">"
    << ScriptSafe(in.summary.dump(), true) << "</script>\n";
  if (have_libs) {
    o << "<script>\n"
      << ScriptSafe(bundle, false) << "\n"
      << ScriptSafe(R"js(
// The paper's figures from the dashboard's own specs (web/js/specs/study.js).
(function () {
  const summary = JSON.parse(document.getElementById('summary-data').textContent);
  const algorithms = ['DB', 'SD', 'SMC', 'TKED'].filter((a) => summary.points.some((p) => p.algorithm === a));
  const figures = [];
  for (const a of algorithms) figures.push(crashByCarSpec(summary, a));
  figures.push(crashRateSpec(summary));
  figures.push(energySpec(summary));
  for (const m of [0.2, 0.5, 0.8]) figures.push(histogramSpec(summary, m));
  for (const m of [0.2, 0.5, 0.8]) figures.push(crashLocationSpec(summary, m));
  const root = document.getElementById('figures');
  const drawn = figures.map((spec) => {
    const div = document.createElement('div');
    div.className = 'figure';
    root.appendChild(div);
    return vegaEmbed(div, spec, { renderer: 'svg', actions: false });
  });
  Promise.all(drawn).then(() => {
    document.body.setAttribute('data-figures', String(figures.length));
  }).catch((e) => {
    console.error('a figure failed: ' + e);
    document.body.setAttribute('data-figures', 'error');
  });
})();
)js",
                    false)
      << "</script>\n";
  }
  o << "</body>\n</html>\n";
  return o.str();
}

}  // namespace platoonlab::cli
