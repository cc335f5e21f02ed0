// platoonlab sensitivity: each numeric parameter moved up and down around
// its value by a documented step, on the same platoons (common random
// numbers), with the paired change of the crash rate and of the energy loss
// per iteration; writes sensitivity.json (platoonlab.sensitivity/1) and a
// self-contained sensitivity.html with a tornado chart (docs/model.md,
// "Sensitivity").
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "jobs/local_runner.h"
#include "simcore/format.h"
#include "simcore/param_registry.h"
#include "study/sensitivity.h"
#include "study/study_spec.h"

namespace platoonlab::cli {
namespace {

using study::Json;

simcore::Status RunSeries(const study::StudySpec& spec, int threads,
                          study::SensitivitySeries* out) {
  out->crashes.assign(static_cast<size_t>(spec.iterations), 0.0);
  out->energy_kj.assign(static_cast<size_t>(spec.iterations), 0.0);
  jobs::LocalRunOptions options;
  options.threads = threads;
  options.sink = [out](const jobs::LocalPoint&,
                       std::span<const simcore::IterationRecord> recs) {
    for (const simcore::IterationRecord& r : recs) {
      out->crashes[r.iteration] = r.crashes;
      out->energy_kj[r.iteration] = r.energy_loss_j / 1000.0;
    }
    return simcore::Status::Ok();
  };
  std::vector<simcore::SummaryPoint> points;
  return jobs::RunStudyLocally(spec, options, &points);
}

std::string Html(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

// One tornado chart (inline SVG): per key a bar from the down change to the
// up change of `metric`, sorted by the larger magnitude, its CI as a line.
std::string TornadoSvg(const Json& doc, const std::string& metric,
                       const std::string& title) {
  struct Bar {
    std::string key;
    double down = 0, up = 0;
    bool has_down = false, has_up = false;
    double lo = 0, hi = 0;
  };
  std::vector<Bar> bars;
  double extent = 1e-12;
  for (const Json& p : doc["parameters"]) {
    Bar b;
    b.key = p["key"].get<std::string>();
    for (const char* side : {"down", "up"}) {
      if (!p[side].is_object()) continue;
      const Json& m = p[side][metric];
      const double d = m["difference"].get<double>();
      (std::string(side) == "down" ? b.down : b.up) = d;
      (std::string(side) == "down" ? b.has_down : b.has_up) = true;
      b.lo = std::min(b.lo, m["ci95"][0].get<double>());
      b.hi = std::max(b.hi, m["ci95"][1].get<double>());
    }
    extent = std::max({extent, std::fabs(b.lo), std::fabs(b.hi)});
    bars.push_back(b);
  }
  std::stable_sort(bars.begin(), bars.end(), [](const Bar& x, const Bar& y) {
    return std::max(std::fabs(x.down), std::fabs(x.up)) >
           std::max(std::fabs(y.down), std::fabs(y.up));
  });
  const int w = 760, left = 230, row = 26, top = 30;
  const int h = top + row * static_cast<int>(bars.size()) + 30;
  const double mid = left + (w - left - 20) / 2.0,
               scale = (w - left - 20) / 2.0 / extent;
  std::ostringstream o;
  o << "<svg class=\"tornado\" data-metric=\"" << metric
    << "\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\""
    << h << "\" font-family=\"sans-serif\" font-size=\"12\">"
    << "<text x=\"" << left << "\" y=\"16\" font-weight=\"bold\">"
    << Html(title) << "</text>";
  for (size_t i = 0; i < bars.size(); ++i) {
    const Bar& b = bars[i];
    const double y = top + row * static_cast<double>(i);
    o << "<text x=\"" << left - 6 << "\" y=\"" << y + 16
      << "\" text-anchor=\"end\">" << Html(b.key) << "</text>";
    auto rect = [&](double d, const char* colour, const char* side) {
      const double x0 = mid + std::min(0.0, d) * scale,
                   wd = std::max(1.0, std::fabs(d) * scale);
      o << "<rect class=\"bar\" data-side=\"" << side << "\" x=\"" << x0
        << "\" y=\"" << y + 4 << "\" width=\"" << wd
        << "\" height=\"16\" fill=\"" << colour << "\"><title>" << Html(b.key)
        << " " << side << ": " << simcore::FormatNumber(d) << "</title></rect>";
    };
    if (b.has_down) rect(b.down, "#4c78a8", "down");
    if (b.has_up) rect(b.up, "#e45756", "up");
    o << "<line x1=\"" << mid + b.lo * scale << "\" x2=\"" << mid + b.hi * scale
      << "\" y1=\"" << y + 22 << "\" y2=\"" << y + 22
      << "\" stroke=\"#333\" stroke-width=\"1\"/>";
  }
  o << "<line x1=\"" << mid << "\" x2=\"" << mid << "\" y1=\"" << top
    << "\" y2=\"" << h - 24 << "\" stroke=\"#000\"/>"
    << "<text x=\"" << mid << "\" y=\"" << h - 8
    << "\" text-anchor=\"middle\">change against the base (blue: down, red: "
       "up; line: 95 % CIs)</text></svg>";
  return o.str();
}

std::string SensitivityHtml(const Json& doc) {
  std::ostringstream o;
  o << "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">"
       "\n<title>PlatoonLab: sensitivity</title>\n<style>body{font-family:"
       "system-ui,sans-serif;margin:2em;max-width:1100px}table{border-"
       "collapse:collapse;font-size:13px}td,th{border:1px solid #ccc;padding:"
       "3px 6px}</style>\n</head>\n<body>\n<h1>Sensitivity of "
    << Html(doc["algorithm"].get<std::string>()) << " at MPR "
    << simcore::FormatNumber(doc["mpr"].get<double>()) << "</h1>\n<p>"
    << doc["iterations"].get<int64_t>() << " iterations per run, seed "
    << doc["seed"].get<int64_t>()
    << ", the same platoons in every run (paired by iteration). Base crash "
       "rate "
    << simcore::FormatNumber(doc["base"]["crash_rate"].get<double>())
    << ", energy loss per iteration "
    << simcore::FormatNumber(
           doc["base"]["mean_energy_loss_per_iteration_kj"].get<double>())
    << " kJ.</p>\n<div id=\"figures\">"
    << TornadoSvg(doc, "crash_rate", "crash rate") << "\n"
    << TornadoSvg(doc, "mean_energy_loss_per_iteration_kj",
                  "energy loss per iteration [kJ]")
    << "</div>\n<h2>Steps</h2>\n<table><tr><th>key</th><th>base</th>"
       "<th>down</th><th>up</th><th>note</th></tr>\n";
  for (const Json& p : doc["parameters"]) {
    auto v = [&](const char* side) {
      return p[side].is_object()
                 ? simcore::FormatNumber(p[side]["value"].get<double>())
                 : std::string("–");
    };
    o << "<tr><td>" << Html(p["key"].get<std::string>()) << "</td><td>"
      << simcore::FormatNumber(p["base"].get<double>()) << "</td><td>"
      << v("down") << "</td><td>" << v("up") << "</td><td>"
      << Html(p.value("note", "")) << "</td></tr>\n";
  }
  o << "</table>\n</body>\n</html>\n";
  return o.str();
}

}  // namespace

int SensitivityCommand(int argc, char** argv) {
  Args args({"--algorithm", "--mpr", "--keys", "--iterations", "--seed",
             "--threads", "--set", "--out"},
            {}, {"--set"});
  if (!args.Parse(argc, argv, 2))
    return UsageError("sensitivity", args.error());
  study::StudySpec base;
  simcore::Status s = study::ParseAlgorithmList(
      args.Get("--algorithm", "SD"), "--algorithm", &base.algorithms);
  if (!s.ok()) return UsageError(s.field(), s.message());
  if (base.algorithms.size() != 1)
    return UsageError("--algorithm", "takes one algorithm");
  s = study::ParseMprText(args.Get("--mpr", "0.5"), "--mpr", &base.mprs);
  if (!s.ok()) return UsageError(s.field(), s.message());
  if (base.mprs.size() != 1) return UsageError("--mpr", "takes one MPR");
  long long iterations = 1000, seed = 42;
  long long threads = std::max(1u, std::thread::hardware_concurrency());
  if (!ParseIntOption(args, "--iterations", 2, study::kMaxIterationsPerPoint,
                      &iterations) ||
      !ParseIntOption(args, "--seed", 0, study::kMaxSeed, &seed) ||
      !ParseIntOption(args, "--threads", 1, 256, &threads)) {
    return kExitUsage;
  }
  base.iterations = iterations;
  base.seed = seed;
  base.params = study::StudyDefaults(base.algorithms);
  if (!ApplySets(args, &base.params)) return kExitUsage;
  std::vector<std::string> names;
  const std::string keys_text = args.Get("--keys");
  if (!keys_text.empty()) {
    std::stringstream in(keys_text);
    for (std::string k; std::getline(in, k, ',');) names.push_back(k);
  }
  std::vector<const simcore::ParamInfo*> keys;
  s = study::ResolveSensitivityKeys(names, "--keys", false, &keys);
  if (!s.ok()) return UsageError(s.field(), s.message());
  const std::string out_dir = args.Get("--out", ".");
  struct stat st {};
  if (stat(out_dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    return UsageError("--out", "'" + out_dir + "' is not a directory");

  const std::vector<study::SensitivityStep> steps =
      study::PlanSensitivity(base.params, keys);
  const std::vector<study::SweepAxis> sweep = study::SensitivitySweep(steps);

  // The base, then each key's down and up (the sweep's points), each a run
  // over the same platoons.
  const int64_t runs = study::SweepPoints(sweep);
  std::vector<study::SensitivitySeries> series(static_cast<size_t>(runs));
  for (int64_t i = 0; i < runs; ++i) {
    study::StudySpec moved = base;
    moved.params = study::ParamsAtSweepPoint(base.params, sweep, i);
    s = RunSeries(moved, static_cast<int>(threads),
                  &series[static_cast<size_t>(i)]);
    if (!s.ok()) {
      std::cerr << "platoonlab: " << s.ToString() << "\n";
      return kExitFailure;
    }
  }
  Json doc = study::SensitivityDocument(base, steps, series);
  doc["provenance"] = study::SensitivityProvenance(base.params);
  if (!WriteOutput(out_dir + "/sensitivity.json", doc.dump(2) + "\n",
                   "--out") ||
      !WriteOutput(out_dir + "/sensitivity.html", SensitivityHtml(doc),
                   "--out")) {
    return kExitFailure;
  }
  std::cerr << "platoonlab: " << runs << " runs of " << base.iterations
            << " iterations; wrote " << out_dir
            << "/sensitivity.json, sensitivity.html\n";
  return kExitOk;
}

}  // namespace platoonlab::cli
