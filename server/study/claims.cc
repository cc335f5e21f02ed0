#include "study/claims.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numeric>
#include <optional>

#include "simcore/stats.h"
#include "study/build_info.h"
#include "study/claims_marker.h"
#include "study/paired_stats.h"
#include "study/points.h"

namespace platoonlab::study {

namespace {

constexpr double kAlpha = 0.05;
using paired::kZ95;
using paired::Mean;
using paired::StdErr;
// Claim 10's "almost none": at most one platoon in a hundred crashes at the
// car.
constexpr double kAlmostNone = 0.01;
// "almost every position": at least this share of the positions.
constexpr double kAlmostEvery = 0.8;

Json Pair(double lo, double hi) { return Json::array({lo, hi}); }

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string MprText(double mpr) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%g", mpr);
  return buf;
}

// --- per-iteration series ----------------------------------------------------

using Series = paired::Series;

// The two readings of the paper's "average crash rate" (docs/summary.md).
enum class Reading { kCrashRate, kAnyCrash };

const char* ReadingName(Reading r) {
  return r == Reading::kCrashRate ? "crash_rate" : "any_crash_probability";
}

struct Context {
  const ClaimsInput& input;
  int followers() const { return std::max(1, input.cars - 1); }

  const PointRecords* Find(const std::string& algorithm, double mpr) const {
    for (const PointRecords& p : input.points) {
      if (p.algorithm == algorithm && SamePoint(p.mpr, mpr) &&
          !p.iterations.empty())
        return &p;
    }
    return nullptr;
  }
  // The MPRs at which every algorithm of `algorithms` has a point, ascending.
  std::vector<double> CommonMprs(const std::vector<std::string>& algorithms,
                                 double lo, double hi) const {
    std::vector<double> out;
    for (const PointRecords& p : input.points) {
      if (p.mpr < lo - 1e-9 || p.mpr > hi + 1e-9) continue;
      bool all = true;
      for (const std::string& a : algorithms) all = all && Find(a, p.mpr);
      bool seen = false;
      for (double m : out) seen = seen || SamePoint(m, p.mpr);
      if (all && !seen) out.push_back(p.mpr);
    }
    std::sort(out.begin(), out.end());
    return out;
  }
};

std::string Label(const PointRecords& p) {
  return p.algorithm + "@" + MprText(p.mpr);
}

Series Crashes(const PointRecords& p, Reading r) {
  Series s;
  s.reserve(p.iterations.size());
  for (const IterationOutcome& it : p.iterations) {
    s.push_back(r == Reading::kCrashRate ? it.crashes : (it.crashes > 0));
  }
  return s;
}

Series EnergyKj(const PointRecords& p) {
  Series s;
  s.reserve(p.iterations.size());
  for (const IterationOutcome& it : p.iterations)
    s.push_back(it.energy_loss_j / 1000.0);
  return s;
}

// Recorded crashes at cars [first, last] per iteration.
Series CarsCrashes(const PointRecords& p, int first, int last) {
  Series s;
  s.reserve(p.iterations.size());
  for (const IterationOutcome& it : p.iterations) {
    int k = 0;
    for (const CrashOutcome& c : it.crashes_list)
      k += (c.car >= first && c.car <= last);
    s.push_back(k);
  }
  return s;
}

// --- comparisons
// ---------------------------------------------------------------

// One comparison of a claim: an estimate (a mean of per-iteration
// differences, or of a linearised difference of ratios), its standard error,
// and the side the claim puts it on (+1: > 0, -1: < 0, 0: = 0).
struct Comparison {
  std::string what;
  std::string metric;
  double estimate = 0;
  double se = 0;
  int n = 0;
  int side = 1;
  bool defined = true;  // false: not estimable (e.g. a ratio without crashes)
  int group = 0;        // for "almost every position": the position
  // Filled by Adjust():
  double p = 1;
  double lo = 0, hi = 0, lo_holm = 0, hi_holm = 0;

  bool OnSide() const {
    if (!defined) return false;
    return side > 0 ? lo_holm > 0 : hi_holm < 0;
  }
  bool Opposite() const {
    if (!defined) return false;
    return side > 0 ? hi_holm < 0 : lo_holm > 0;
  }
};

Comparison FromEstimate(std::string what, std::string metric,
                        const paired::Estimate& e, int side) {
  Comparison c;
  c.what = std::move(what);
  c.metric = std::move(metric);
  c.n = e.n;
  c.side = side;
  c.estimate = e.estimate;
  c.se = e.se;
  c.defined = e.defined;
  return c;
}

// Paired difference a_j - b_j over the iterations both have, times `scale`.
Comparison PairedDiff(std::string what, std::string metric, const Series& a,
                      const Series& b, int side, double scale = 1.0) {
  return FromEstimate(std::move(what), std::move(metric),
                      paired::PairedDifference(a, b, scale), side);
}

// Mean of s minus a constant (a one-sample comparison).
Comparison OneSample(std::string what, std::string metric, const Series& s,
                     double offset, int side) {
  return FromEstimate(std::move(what), std::move(metric),
                      paired::OneSample(s, offset), side);
}

// Energy per crash of a point: R = sum E / sum C [kJ], with the influence
// function of the ratio per iteration, (E_j - R C_j) / mean(C).
using paired::Ratio;

Ratio EnergyPerCrash(const PointRecords& p, size_t n) {
  n = std::min(n, p.iterations.size());
  Series e(n), k(n);
  for (size_t j = 0; j < n; ++j) {
    e[j] = p.iterations[j].energy_loss_j / 1000.0;
    k[j] = p.iterations[j].crashes;
  }
  return paired::RatioOfSums(e, k, n);
}

// Difference of the energy per crash of a and b (delta method, paired).
Comparison RatioDiff(const PointRecords& a, const PointRecords& b, int side) {
  const size_t n = std::min(a.iterations.size(), b.iterations.size());
  const Ratio ra = EnergyPerCrash(a, n), rb = EnergyPerCrash(b, n);
  return FromEstimate(Label(a) + " - " + Label(b), "energy_loss_per_crash_kj",
                      paired::RatioDifference(ra, rb, n), side);
}

// Holm's step-down over one claim's comparisons: the comparison with the k-th
// smallest p (k = 0..m-1) gets the interval at level alpha / (m - k).
void Adjust(std::vector<Comparison>* cs) {
  std::vector<double> p(cs->size());
  std::vector<bool> defined(cs->size());
  for (size_t i = 0; i < cs->size(); ++i) {
    Comparison& c = (*cs)[i];
    c.p = c.defined ? paired::TwoSidedP(c.estimate, c.se) : 1.0;
    const paired::Interval ci = paired::NormalInterval(c.estimate, c.se);
    c.lo = ci.lo;
    c.hi = ci.hi;
    p[i] = c.p;
    defined[i] = c.defined;
  }
  const std::vector<double> z = paired::HolmCriticalValues(p, defined, kAlpha);
  for (size_t i = 0; i < cs->size(); ++i) {
    Comparison& c = (*cs)[i];
    if (!c.defined) continue;
    c.lo_holm = c.estimate - z[i] * c.se;
    c.hi_holm = c.estimate + z[i] * c.se;
  }
}

Json ComparisonJson(const Comparison& c) {
  Json j = Json::object();
  j["what"] = c.what;
  j["metric"] = c.metric;
  j["claimed"] = c.side > 0 ? "> 0" : c.side < 0 ? "< 0" : "= 0";
  j["iterations"] = c.n;
  if (!c.defined) {
    j["estimate"] = nullptr;
    j["note"] = "not estimable (no crash in a point)";
    return j;
  }
  j["estimate"] = c.estimate;
  j["ci95"] = Pair(c.lo, c.hi);
  j["ci95_holm"] = Pair(c.lo_holm, c.hi_holm);
  j["p"] = c.p;
  return j;
}

// --- parts and verdicts
// -------------------------------------------------------

enum class Rule { kDirectional, kEqual, kAlmostEvery };

struct Part {
  explicit Part(std::string part_name, Rule part_rule = Rule::kDirectional)
      : name(std::move(part_name)), rule(part_rule) {}
  std::string name;
  Rule rule;
  std::vector<Comparison> comparisons;
  std::vector<std::string> notes;
  std::string verdict;  // filled by Decide
  std::string summary;
};

void Decide(Part* part) {
  std::vector<Comparison>& cs = part->comparisons;
  if (cs.empty()) {
    part->verdict = "not_covered";
    part->summary = part->name + ": no comparison";
    return;
  }
  Adjust(&cs);
  int on = 0, opposite = 0;
  for (const Comparison& c : cs) {
    if (part->rule == Rule::kEqual) {
      on += c.defined && c.lo <= 0 && c.hi >= 0;  // unadjusted CI covers 0
      opposite += c.defined && (c.lo_holm > 0 || c.hi_holm < 0);
    } else {
      on += c.OnSide();
      opposite += c.Opposite();
    }
  }
  const int m = static_cast<int>(cs.size());
  char buf[256];
  if (part->rule == Rule::kEqual) {
    part->verdict = opposite > 0 ? "fail" : on == m ? "pass" : "partial";
    std::snprintf(buf, sizeof buf,
                  "%s: %d of %d differences not significant (95 %%), %d "
                  "significant after Holm",
                  part->name.c_str(), on, m, opposite);
  } else if (part->rule == Rule::kAlmostEvery) {
    // Positions (groups): on side when all its comparisons are.
    std::vector<int> groups;
    for (const Comparison& c : cs) {
      if (std::find(groups.begin(), groups.end(), c.group) == groups.end())
        groups.push_back(c.group);
    }
    int g_on = 0, g_opp = 0;
    for (int g : groups) {
      bool all = true, any_opp = false;
      for (const Comparison& c : cs) {
        if (c.group != g) continue;
        all = all && c.OnSide();
        any_opp = any_opp || c.Opposite();
      }
      g_on += all;
      g_opp += any_opp;
    }
    const double ng = groups.size();
    part->verdict = (g_on >= kAlmostEvery * ng && g_opp == 0) ? "pass"
                    : g_opp > (1 - kAlmostEvery) * ng         ? "fail"
                                                              : "partial";
    std::snprintf(buf, sizeof buf,
                  "%s: on the claimed side at %d of %d positions, opposite "
                  "at %d (pass: >= %g %% and none opposite)",
                  part->name.c_str(), g_on, static_cast<int>(ng), g_opp,
                  kAlmostEvery * 100);
  } else {
    part->verdict = opposite > 0 ? "fail" : on == m ? "pass" : "partial";
    std::snprintf(buf, sizeof buf,
                  "%s: %d of %d comparisons on the claimed side, %d opposite",
                  part->name.c_str(), on, m, opposite);
  }
  part->summary = buf;
}

Json PartJson(const Part& p) {
  Json j = Json::object();
  j["part"] = p.name;
  j["verdict"] = p.verdict;
  j["summary"] = p.summary;
  switch (p.rule) {
    case Rule::kDirectional:
      j["test"] =
          "paired per-iteration differences, normal 95 % CI, Holm-adjusted "
          "over the part's comparisons; pass = every adjusted CI on the "
          "claimed side, fail = any wholly on the opposite side";
      break;
    case Rule::kEqual:
      j["test"] =
          "\"about equally\": pass = no pairwise 95 % CI excludes 0; fail = "
          "some Holm-adjusted CI excludes 0; partial otherwise";
      break;
    case Rule::kAlmostEvery:
      j["test"] =
          "\"almost every position\": a position is on the claimed side when "
          "all its Holm-adjusted CIs are; pass = at least 80 % of positions "
          "and none opposite, fail = more than 20 % opposite";
      break;
  }
  if (!p.notes.empty()) j["notes"] = p.notes;
  Json cs = Json::array();
  for (const Comparison& c : p.comparisons) cs.push_back(ComparisonJson(c));
  j["comparisons"] = std::move(cs);
  return j;
}

// --- point statistics for the evidence
// -----------------------------------------

Json RateNumber(const Context& ctx, const PointRecords& p, Reading r) {
  const Series s = Crashes(p, r);
  const double scale = r == Reading::kCrashRate ? 1.0 / ctx.followers() : 1.0;
  Json j = Json::object();
  j["point"] = Label(p);
  j["metric"] = ReadingName(r);
  j["iterations"] = s.size();
  j["value"] = Mean(s) * scale;
  if (r == Reading::kAnyCrash) {
    uint64_t k = 0;
    for (double v : s) k += v > 0;
    const simcore::Interval w = simcore::Wilson95(k, s.size());
    j["ci95"] = Pair(w.lo, w.hi);
  } else {
    const double m = Mean(s), se = StdErr(s);
    j["ci95"] = Pair(std::max(0.0, (m - kZ95 * se) * scale),
                     std::min(1.0, (m + kZ95 * se) * scale));
  }
  return j;
}

Json EnergyNumber(const PointRecords& p) {
  const Series s = EnergyKj(p);
  const double m = Mean(s), se = StdErr(s);
  Json j = Json::object();
  j["point"] = Label(p);
  j["metric"] = "mean_energy_loss_per_iteration_kj";
  j["iterations"] = s.size();
  j["value"] = m;
  j["ci95"] = Pair(m - kZ95 * se, m + kZ95 * se);
  return j;
}

Json PerCrashNumber(const PointRecords& p) {
  const Ratio r = EnergyPerCrash(p, p.iterations.size());
  Json j = Json::object();
  j["point"] = Label(p);
  j["metric"] = "energy_loss_per_crash_kj";
  j["iterations"] = p.iterations.size();
  if (!r.defined) {
    j["value"] = nullptr;
    return j;
  }
  const double se = StdErr(r.influence);
  j["value"] = r.value;
  j["ci95"] = Pair(r.value - kZ95 * se, r.value + kZ95 * se);
  return j;
}

Json CarsNumber(const PointRecords& p, int first, int last) {
  Json j = Json::object();
  j["point"] = Label(p);
  j["metric"] = "crashes by car";
  j["first_car"] = first;
  Json counts = Json::array();
  for (int car = first; car <= last; ++car) {
    const Series s = CarsCrashes(p, car, car);
    counts.push_back(static_cast<int64_t>(std::lround(Mean(s) * s.size())));
  }
  j["crashes"] = std::move(counts);
  j["iterations"] = p.iterations.size();
  return j;
}

// --- claims
// ---------------------------------------------------------------------

struct Outcome {
  std::string verdict;
  Json evidence = Json::object();
};

struct ClaimDef {
  std::string id;
  std::string text;
  std::string source;
  std::string paper;   // the paper's words
  std::string metric;  // what is measured
  bool by_reading = false;
  std::function<Outcome(const Context&, Reading)> evaluate;
};

Outcome NotCovered(const std::string& why) {
  Outcome o;
  o.verdict = "not_covered";
  o.evidence["summary"] = why;
  return o;
}

// Combines parts: all pass -> pass, all fail -> fail, otherwise partial.
Outcome FromParts(std::vector<Part> parts, Json numbers) {
  Outcome o;
  int pass = 0, fail = 0;
  std::string summary;
  Json pj = Json::array();
  for (Part& p : parts) {
    Decide(&p);
    if (p.verdict == "not_covered") return NotCovered(p.summary);
    pass += p.verdict == "pass";
    fail += p.verdict == "fail";
    if (!summary.empty()) summary += "; ";
    summary += p.summary;
    pj.push_back(PartJson(p));
  }
  const int m = static_cast<int>(parts.size());
  o.verdict = pass == m ? "pass" : fail == m ? "fail" : "partial";
  o.evidence["summary"] = summary;
  if (m > 1)
    o.evidence["combination"] =
        "all parts pass -> pass, all fail -> fail, otherwise partial";
  o.evidence["parts"] = std::move(pj);
  o.evidence["numbers"] = std::move(numbers);
  return o;
}

std::string MissingText(const std::vector<std::string>& algorithms,
                        const std::vector<double>& mprs) {
  std::string s = "needs points ";
  for (const std::string& a : algorithms) {
    s += a;
    s += ' ';
  }
  s += "at MPR";
  for (double m : mprs) {
    s += ' ';
    s += MprText(m);
  }
  return s;
}

// Points of `algorithms` at every one of `mprs`, or nullopt.
std::optional<std::vector<std::vector<const PointRecords*>>> Grid(
    const Context& ctx, const std::vector<std::string>& algorithms,
    const std::vector<double>& mprs) {
  std::vector<std::vector<const PointRecords*>> g;
  for (const std::string& a : algorithms) {
    g.emplace_back();
    for (double m : mprs) {
      const PointRecords* p = ctx.Find(a, m);
      if (!p) return std::nullopt;
      g.back().push_back(p);
    }
  }
  return g;
}

const std::vector<std::string> kFour = {"DB", "SD", "SMC", "TKED"};

std::string RateMetric(Reading r) { return ReadingName(r); }
double RateScale(const Context& ctx, Reading r) {
  return r == Reading::kCrashRate ? 1.0 / ctx.followers() : 1.0;
}

// Rate (under the reading) and energy per iteration comparisons, b -> a.
void AddRateAndEnergy(const Context& ctx, Reading r, const PointRecords& a,
                      const PointRecords& b, int side, Part* rate,
                      Part* energy) {
  rate->comparisons.push_back(
      PairedDiff(Label(a) + " - " + Label(b), RateMetric(r), Crashes(a, r),
                 Crashes(b, r), side, RateScale(ctx, r)));
  if (energy) {
    energy->comparisons.push_back(PairedDiff(
        Label(a) + " - " + Label(b), "mean_energy_loss_per_iteration_kj",
        EnergyKj(a), EnergyKj(b), side));
  }
}

Outcome Claim1(const Context& ctx, Reading r) {
  const PointRecords* p0 = ctx.Find("DB", 0.0);
  const PointRecords* p1 = ctx.Find("DB", 0.1);
  if (!p0 || !p1) return NotCovered(MissingText({"DB"}, {0, 0.1}));
  Part rate{"crash rate rises"}, energy{"energy loss rises"};
  AddRateAndEnergy(ctx, r, *p1, *p0, +1, &rate, &energy);
  Json numbers = {RateNumber(ctx, *p0, r), RateNumber(ctx, *p1, r),
                  EnergyNumber(*p0), EnergyNumber(*p1)};
  return FromParts({rate, energy}, numbers);
}

Outcome Claim2(const Context& ctx, Reading r) {
  Part rate{"crash rate falls between consecutive MPRs"},
      energy{"energy loss falls between consecutive MPRs"};
  Json numbers = Json::array();
  for (const std::string a : {"SD", "SMC", "TKED"}) {
    const std::vector<double> mprs = ctx.CommonMprs({a}, 0, 1);
    if (mprs.size() < 2) return NotCovered("needs " + a + " at two MPRs");
    for (size_t k = 0; k + 1 < mprs.size(); ++k) {
      AddRateAndEnergy(ctx, r, *ctx.Find(a, mprs[k + 1]), *ctx.Find(a, mprs[k]),
                       -1, &rate, &energy);
    }
    numbers.push_back(RateNumber(ctx, *ctx.Find(a, mprs.front()), r));
    numbers.push_back(RateNumber(ctx, *ctx.Find(a, mprs.back()), r));
  }
  return FromParts({rate, energy}, numbers);
}

// Claims 3 and 4: rankings at 0 < MPR < 0.8.
Outcome Ranking(const Context& ctx, Reading r, bool tked_second) {
  const std::vector<double> mprs = ctx.CommonMprs(kFour, 1e-6, 0.8 - 1e-6);
  if (mprs.empty())
    return NotCovered("needs DB, SD, SMC, TKED at an MPR in (0, 0.8)");
  Part part{tked_second ? "TKED above SD and below DB and SMC"
                        : "SD below DB, SMC and TKED"};
  Json numbers = Json::array();
  for (double m : mprs) {
    auto P = [&](const char* a) { return *ctx.Find(a, m); };
    auto add = [&](const PointRecords& hi, const PointRecords& lo) {
      part.comparisons.push_back(
          PairedDiff(Label(hi) + " - " + Label(lo), RateMetric(r),
                     Crashes(hi, r), Crashes(lo, r), +1, RateScale(ctx, r)));
    };
    if (tked_second) {
      add(P("TKED"), P("SD"));
      add(P("DB"), P("TKED"));
      add(P("SMC"), P("TKED"));
    } else {
      add(P("DB"), P("SD"));
      add(P("SMC"), P("SD"));
      add(P("TKED"), P("SD"));
    }
    for (const std::string& a : kFour)
      numbers.push_back(RateNumber(ctx, P(a.c_str()), r));
  }
  return FromParts({part}, numbers);
}

Outcome Claim5(const Context& ctx, Reading) {
  const PointRecords* p = ctx.Find("TKED", 1.0);
  if (!p) return NotCovered(MissingText({"TKED"}, {1}));
  const Series s = Crashes(*p, Reading::kCrashRate);
  const double total = Mean(s) * s.size();
  const double m = Mean(s), se = StdErr(s);
  Outcome o;
  // One crash is not "no crash", but a rate whose CI reaches 0 does not
  // contradict a model that "can theoretically eradicate all crashes".
  o.verdict = total == 0 ? "pass" : (m - kZ95 * se > 0 ? "fail" : "partial");
  char buf[160];
  std::snprintf(
      buf, sizeof buf,
      "%.0f recorded crashes in %zu iterations at TKED@1 (pass: none; "
      "fail: the crash rate's 95 %% CI excludes 0)",
      total, s.size());
  o.evidence["summary"] = buf;
  o.evidence["test"] = "count of recorded crashes; normal 95 % CI of the rate";
  o.evidence["numbers"] = {RateNumber(ctx, *p, Reading::kCrashRate)};
  return o;
}

const std::vector<double> kTypical = {0.2, 0.5, 0.8};

Outcome Claim6(const Context& ctx, Reading) {
  const std::vector<double> mprs = ctx.CommonMprs(kFour, 0, 1);
  std::vector<double> used;
  for (double m : kTypical) {
    for (double x : mprs) {
      if (std::fabs(x - m) < 1e-9) used.push_back(m);
    }
  }
  if (used.empty())
    return NotCovered("needs DB, SD, SMC, TKED at 0.2, 0.5 or 0.8");
  Part lowest{"TKED lowest"}, highest{"DB highest"};
  Json numbers = Json::array();
  for (double m : used) {
    auto P = [&](const char* a) -> const PointRecords& {
      return *ctx.Find(a, m);
    };
    for (const char* a : {"DB", "SD", "SMC"})
      lowest.comparisons.push_back(RatioDiff(P(a), P("TKED"), +1));
    for (const char* a : {"SD", "SMC", "TKED"})
      highest.comparisons.push_back(RatioDiff(P("DB"), P(a), +1));
    for (const std::string& a : kFour)
      numbers.push_back(PerCrashNumber(P(a.c_str())));
  }
  return FromParts({lowest, highest}, numbers);
}

Outcome Claim7(const Context& ctx, Reading) {
  Part part{"energy per crash falls from MPR 0.2 to 0.5 to 0.8"};
  Json numbers = Json::array();
  for (const std::string& a : kFour) {
    std::vector<const PointRecords*> ps;
    for (double m : kTypical) {
      if (const PointRecords* p = ctx.Find(a, m)) ps.push_back(p);
    }
    if (ps.size() < 2)
      return NotCovered("needs " + a + " at two of 0.2, 0.5, 0.8");
    for (size_t k = 0; k + 1 < ps.size(); ++k)
      part.comparisons.push_back(RatioDiff(*ps[k + 1], *ps[k], -1));
    for (const PointRecords* p : ps) numbers.push_back(PerCrashNumber(*p));
  }
  return FromParts({part}, numbers);
}

// Cars 2..last_front are the front half, first_back..n the back half (the
// middle car is left out when the followers are odd in number).
struct Halves {
  int front_first, front_last, back_first, back_last;
};
Halves HalvesOf(const Context& ctx) {
  const int f = ctx.followers();
  return {2, 1 + f / 2, ctx.input.cars - f / 2 + 1, ctx.input.cars};
}

Outcome Claim8(const Context& ctx, Reading) {
  const Halves h = HalvesOf(ctx);
  if (ctx.followers() < 2) return NotCovered("needs at least two followers");
  Part part{"front half crashes more than back half"};
  Json numbers = Json::array();
  for (const std::string a : {"SD", "TKED"}) {
    const std::vector<double> mprs = ctx.CommonMprs({a}, 0, 1);
    if (mprs.empty()) return NotCovered("needs " + a);
    for (double m : mprs) {
      const PointRecords& p = *ctx.Find(a, m);
      const Series front = CarsCrashes(p, h.front_first, h.front_last);
      const Series back = CarsCrashes(p, h.back_first, h.back_last);
      if (Mean(front) == 0 && Mean(back) == 0) {
        part.notes.push_back(Label(p) + ": no crash, no comparison");
        continue;
      }
      part.comparisons.push_back(PairedDiff(
          Label(p) + " cars " + std::to_string(h.front_first) + "-" +
              std::to_string(h.front_last) + " - cars " +
              std::to_string(h.back_first) + "-" + std::to_string(h.back_last),
          "crashes per iteration", front, back, +1));
      numbers.push_back(CarsNumber(p, 2, ctx.input.cars));
    }
  }
  return FromParts({part}, numbers);
}

Outcome Claim9(const Context& ctx, Reading) {
  const Halves h = HalvesOf(ctx);
  const std::vector<double> mprs = ctx.CommonMprs(kFour, 1e-6, 1 - 1e-6);
  if (mprs.empty())
    return NotCovered("needs DB, SD, SMC, TKED at an MPR in (0, 1)");
  Part part{"back half: DB and SMC crash more than SD and TKED"};
  Json numbers = Json::array();
  for (double m : mprs) {
    for (const char* x : {"DB", "SMC"}) {
      for (const char* y : {"SD", "TKED"}) {
        const PointRecords &a = *ctx.Find(x, m), &b = *ctx.Find(y, m);
        part.comparisons.push_back(PairedDiff(
            Label(a) + " - " + Label(b) + " cars " +
                std::to_string(h.back_first) + "-" +
                std::to_string(h.back_last),
            "crashes per iteration", CarsCrashes(a, h.back_first, h.back_last),
            CarsCrashes(b, h.back_first, h.back_last), +1));
      }
    }
    for (const std::string& a : kFour)
      numbers.push_back(CarsNumber(*ctx.Find(a, m), 2, ctx.input.cars));
  }
  return FromParts({part}, numbers);
}

// Comparisons a - b of crashes at `car`, side `side`.
Comparison CarDiff(const PointRecords& a, const PointRecords& b, int car,
                   int side) {
  Comparison c =
      PairedDiff(Label(a) + " - " + Label(b) + " car " + std::to_string(car),
                 "crash probability at the car", CarsCrashes(a, car, car),
                 CarsCrashes(b, car, car), side);
  c.group = car;
  return c;
}

Json AllCars(const Context& ctx, double m) {
  Json numbers = Json::array();
  for (const std::string& a : kFour)
    numbers.push_back(CarsNumber(*ctx.Find(a, m), 2, ctx.input.cars));
  return numbers;
}

Outcome Claim10(const Context& ctx, Reading) {
  const int n = ctx.input.cars;
  if (!Grid(ctx, kFour, {0.2})) return NotCovered(MissingText(kFour, {0.2}));
  if (n < 9) return NotCovered("needs at least 9 cars");
  auto P = [&](const std::string& a) -> const PointRecords& {
    return *ctx.Find(a, 0.2);
  };
  Part equal{"cars 2-5 about equal under all four"};
  equal.rule = Rule::kEqual;
  for (int car = 2; car <= 5; ++car) {
    for (size_t i = 0; i < kFour.size(); ++i) {
      for (size_t j = i + 1; j < kFour.size(); ++j)
        equal.comparisons.push_back(CarDiff(P(kFour[i]), P(kFour[j]), car, 0));
    }
  }
  Part db{"DB the most from car 6"};
  for (int car = 6; car <= n; ++car) {
    for (const char* a : {"SD", "SMC", "TKED"})
      db.comparisons.push_back(CarDiff(P("DB"), P(a), car, +1));
  }
  Part none{"SD and TKED almost none at cars " + std::to_string(n - 2) + "-" +
            std::to_string(n)};
  none.notes.push_back("\"almost none\": crash probability at the car below " +
                       Num(kAlmostNone) + " (one platoon in a hundred)");
  for (const char* a : {"SD", "TKED"}) {
    for (int car = n - 2; car <= n; ++car) {
      none.comparisons.push_back(
          OneSample(Label(P(a)) + " car " + std::to_string(car) + " - " +
                        Num(kAlmostNone),
                    "crash probability at the car", CarsCrashes(P(a), car, car),
                    kAlmostNone, -1));
    }
  }
  return FromParts({equal, db, none}, AllCars(ctx, 0.2));
}

Outcome Claim11(const Context& ctx, Reading) {
  const int n = ctx.input.cars;
  if (!Grid(ctx, kFour, {0.5})) return NotCovered(MissingText(kFour, {0.5}));
  if (n < 5) return NotCovered("needs at least 5 cars");
  auto P = [&](const std::string& a) -> const PointRecords& {
    return *ctx.Find(a, 0.5);
  };
  Part tked{"TKED more at cars 2-4"};
  for (int car = 2; car <= 4; ++car) {
    for (const char* a : {"DB", "SD", "SMC"})
      tked.comparisons.push_back(CarDiff(P("TKED"), P(a), car, +1));
  }
  Part sd{"SD the fewest at almost every position"};
  sd.rule = Rule::kAlmostEvery;
  for (int car = 2; car <= n; ++car) {
    for (const char* a : {"DB", "SMC", "TKED"})
      sd.comparisons.push_back(CarDiff(P(a), P("SD"), car, +1));
  }
  return FromParts({tked, sd}, AllCars(ctx, 0.5));
}

Outcome Claim12(const Context& ctx, Reading) {
  const int n = ctx.input.cars;
  if (!Grid(ctx, kFour, {0.8})) return NotCovered(MissingText(kFour, {0.8}));
  if (n < 4) return NotCovered("needs at least 4 cars");
  auto P = [&](const std::string& a) -> const PointRecords& {
    return *ctx.Find(a, 0.8);
  };
  Part most{"TKED the most at car 2"};
  for (const char* a : {"DB", "SD", "SMC"})
    most.comparisons.push_back(CarDiff(P("TKED"), P(a), 2, +1));
  Part falls{"TKED falls quickly behind car 2"};
  const Halves h = HalvesOf(ctx);
  const PointRecords& t = P("TKED");
  falls.comparisons.push_back(
      PairedDiff(Label(t) + " car 2 - car 3", "crashes per iteration",
                 CarsCrashes(t, 2, 2), CarsCrashes(t, 3, 3), +1));
  falls.comparisons.push_back(
      PairedDiff(Label(t) + " front half - back half", "crashes per iteration",
                 CarsCrashes(t, h.front_first, h.front_last),
                 CarsCrashes(t, h.back_first, h.back_last), +1));
  Part sd{"SD the fewest at every position"};
  for (int car = 2; car <= n; ++car) {
    for (const char* a : {"DB", "SMC", "TKED"})
      sd.comparisons.push_back(CarDiff(P(a), P("SD"), car, +1));
  }
  return FromParts({most, falls, sd}, AllCars(ctx, 0.8));
}

Outcome Claim13(const Context& ctx, Reading r) {
  const std::vector<double> mprs = ctx.CommonMprs({"SD"}, 0, 1);
  if (mprs.size() < 2) return NotCovered("needs SD at two MPRs");
  if (!Grid(ctx, {"SD"}, {0, 0.5, 1}))
    return NotCovered(MissingText({"SD"}, {0, 0.5, 1}));
  Part cars{"at every position crashes fall between consecutive MPRs"};
  Json numbers = Json::array();
  for (int car = 2; car <= ctx.input.cars; ++car) {
    for (size_t k = 0; k + 1 < mprs.size(); ++k) {
      const PointRecords &a = *ctx.Find("SD", mprs[k + 1]),
                         &b = *ctx.Find("SD", mprs[k]);
      if (CarsCrashes(a, car, car) == CarsCrashes(b, car, car) &&
          Mean(CarsCrashes(a, car, car)) == 0) {
        continue;  // no crash at this car in either point
      }
      cars.comparisons.push_back(CarDiff(a, b, car, -1));
    }
  }
  Part steeper{"steeper below MPR 0.5 than above"};
  const PointRecords &p0 = *ctx.Find("SD", 0), &p5 = *ctx.Find("SD", 0.5),
                     &p1 = *ctx.Find("SD", 1);
  {
    const Series a = Crashes(p0, r), b = Crashes(p5, r), c = Crashes(p1, r);
    const size_t len = std::min({a.size(), b.size(), c.size()});
    Series d(len);
    for (size_t j = 0; j < len; ++j) d[j] = a[j] - 2 * b[j] + c[j];
    // Slope over [0, 0.5] minus slope over [0.5, 1], negated: (r0 - r.5) -
    // (r.5 - r1) > 0 when the curve falls faster below 0.5.
    Comparison cmp = OneSample("(" + Label(p0) + " - " + Label(p5) + ") - (" +
                                   Label(p5) + " - " + Label(p1) + ")",
                               RateMetric(r), d, 0, +1);
    cmp.estimate *= RateScale(ctx, r);
    cmp.se *= RateScale(ctx, r);
    steeper.comparisons.push_back(cmp);
  }
  for (double m : mprs)
    numbers.push_back(RateNumber(ctx, *ctx.Find("SD", m), r));
  return FromParts({cars, steeper}, numbers);
}

Outcome Claim14(const Context& ctx, Reading r) {
  const PointRecords* p0 = ctx.Find("SD", 0);
  const PointRecords* p1 = ctx.Find("SD", 1);
  if (!p0 || !p1) return NotCovered(MissingText({"SD"}, {0, 1}));
  Outcome o;
  o.verdict = "info";
  const Json a = RateNumber(ctx, *p0, r), b = RateNumber(ctx, *p1, r);
  o.evidence["summary"] = std::string(ReadingName(r)) +
                          " of SD: " + Num(a["value"].get<double>()) +
                          " at MPR 0, " + Num(b["value"].get<double>()) +
                          " at MPR 1 (the paper: 0.44 and 0.02)";
  o.evidence["paper"] = {{"mpr_0", 0.44}, {"mpr_1", 0.02}};
  o.evidence["numbers"] = {a, b};
  return o;
}

std::vector<ClaimDef> Claims() {
  using namespace std::placeholders;
  return {
      {"1", "DB: crash rate and energy loss rise from MPR 0 to 0.1.", "III.A",
       "as the MPR goes from 0 to 0.1, the crash and total energy both "
       "increases",
       "crash rate; mean_energy_loss_per_iteration_kj", true, Claim1},
      {"2",
       "SD, SMC, TKED: crash rate falls as MPR grows; energy loss likewise.",
       "III.B",
       "for all algorithms except for DB, the average crash rate decreases as "
       "the MPR grows ... Similar trend can be found using energy loss",
       "crash rate; mean_energy_loss_per_iteration_kj", true, Claim2},
      {"3", "SD has the lowest crash rate for 0 < MPR < 0.8.", "III.B",
       "SD have the strongest efficacy for eliminating crashes at low MPR "
       "(<80%)",
       "crash rate", true,
       [](const Context& c, Reading r) { return Ranking(c, r, false); }},
      {"4", "TKED ranks second for 0 < MPR < 0.8.", "III.B",
       "While TKED ranked 2nd for low MPR", "crash rate", true,
       [](const Context& c, Reading r) { return Ranking(c, r, true); }},
      {"5", "TKED has no crash at MPR 1.", "III.B",
       "it can theoretically eradicate all crashes when the MPR reaches 1",
       "crashes", false, Claim5},
      {"6",
       "Energy loss per crash: TKED lowest, DB highest (at MPR 0.2, 0.5, 0.8).",
       "III.B",
       "the average energy loss is the smallest when using TKED ... The "
       "energy loss is highest when DB is used",
       "energy_loss_per_crash_kj", false, Claim6},
      {"7",
       "Higher MPR, lower energy loss per crash for all four (0.2 vs 0.5 vs "
       "0.8).",
       "III.B",
       "when MPR is higher, the average energy loss from all four CA "
       "algorithms are lower",
       "energy_loss_per_crash_kj", false, Claim7},
      {"8",
       "SD and TKED: crashes fall from the front to the back of the platoon "
       "at every MPR.",
       "III.A",
       "the number of crashes decreases from front to the back ... for all "
       "MPRs, the number of crashes decreases from front to back",
       "crashes by car (front half vs back half)", false, Claim8},
      {"9", "DB and SMC: the back of the platoon still has many crashes.",
       "III.B",
       "when using DB or SMC algorithms, vehicles at the back of the platoon "
       "still have a lot of crashes",
       "crashes by car (back half, against SD and TKED)", false, Claim9},
      {"10",
       "Low MPR (0.2): the front cars crash about equally under all four; "
       "from car 6 on DB has the most; at cars 9-11 SD and TKED have almost "
       "none.",
       "III.B",
       "under low MPR, the front cars have quite similar crash numbers. But "
       "start from the car 6, DB has the highest number of crashes. At the "
       "back of the platoon (car 9, 10, and 11) SD and TKED has almost no "
       "crashes",
       "crash probability by car", false, Claim10},
      {"11",
       "Medium MPR (0.5): TKED has more crashes at cars 2-4; SD the fewest at "
       "almost every position.",
       "III.B",
       "TKED algorithm has higher crash numbers at the front of the platoon "
       "(car 2, 3, and 4). SD has the lowest number of crashes at almost "
       "every location",
       "crash probability by car", false, Claim11},
      {"12",
       "High MPR (0.8): TKED has the most crashes between cars 1 and 2, "
       "falling quickly behind; SD the fewest at every position.",
       "III.B",
       "TKED has the highest number of crashes between the lead car and the "
       "second car, but as car number goes up, the number of crashes reduced "
       "rapidly. SD has the lowest number of crashes at every location",
       "crash probability by car", false, Claim12},
      {"13",
       "SD: at every position crashes fall as MPR grows; the crash-rate curve "
       "is steeper below MPR 0.5 than above it.",
       "III.A",
       "As MPR goes up ... the number of crashes at every position of the "
       "platoon reduced ... The curve is steeper before the MPR reaches 0.5",
       "crash probability by car; crash rate", true, Claim13},
      {"14",
       "The level: the average crash rate under SD goes from about 0.44 at "
       "MPR 0 to 0.02 at MPR 1.",
       "III.A", "The crash rate reduces from 0.44 to 0.02", "crash rate", true,
       Claim14},
  };
}

}  // namespace

IterationOutcome OutcomeOf(const simcore::IterationRecord& record) {
  IterationOutcome o;
  o.crashes = record.crashes;
  o.energy_loss_j = record.energy_loss_j;
  o.crashes_list.reserve(record.crash_records.size());
  for (const simcore::CrashRecord& c : record.crash_records)
    o.crashes_list.push_back({c.car, c.energy_loss_j});
  return o;
}

Json EvaluateClaims(const ClaimsInput& input) {
  const Context ctx{input};
  Json claims = Json::array();
  for (const ClaimDef& def : Claims()) {
    Json c = Json::object();
    c["id"] = def.id;
    c["text"] = def.text;
    c["source"] = def.source;
    c["paper"] = def.paper;
    c["metric"] = def.metric;
    const Outcome primary = def.evaluate(ctx, Reading::kCrashRate);
    c["verdict"] = primary.verdict;
    c["evidence"] = primary.evidence;
    if (def.by_reading) {
      const Outcome other = def.evaluate(ctx, Reading::kAnyCrash);
      c["readings"] = {
          {"crash_rate",
           {{"verdict", primary.verdict},
            {"summary", primary.evidence.value("summary", "")}}},
          {"any_crash_probability",
           {{"verdict", other.verdict}, {"evidence", other.evidence}}}};
    }
    claims.push_back(std::move(c));
  }
  Json doc = Json::object();
  doc["schema"] = kClaimsSchema;
  doc["claims"] = std::move(claims);
  return doc;
}

Json PointsOnlyClaims(const StudyPlan& plan) {
  ClaimsInput input;
  input.cars = plan.params.platoon.n_vehicles;
  // A sweep study is not the paper's design: every claim not_covered.
  for (int p = 0; p < (plan.sweep.empty() ? plan.points() : 0); ++p) {
    PointRecords pr;
    pr.algorithm = std::string(simcore::AlgorithmName(plan.algorithm_of(p)));
    pr.mpr = plan.mpr_of(plan.mpr_index_of(p));
    pr.iterations.emplace_back();
    input.points.push_back(std::move(pr));
  }
  return EvaluateClaims(input);
}

Json NotCoveredClaims(int cars) {
  ClaimsInput none;
  none.cars = cars;
  return EvaluateClaims(none);
}

std::string ClaimsDocumentText(Json doc, const StudyRow& row) {
  // What the numbers were computed from (the CLI's reproduce adds its own).
  // The server binary that serves it names its version and commit, as
  // reproduce's claims.json does.
  Json provenance = Json::object();
  provenance["version"] = kVersion;
  provenance["git_commit"] = GitCommitJson();
  provenance["study"] = row.id;
  provenance["seed"] = row.seed;
  provenance["iterations"] = row.iterations;
  provenance["algorithms"] = Json::parse(row.algorithms_json, nullptr, false);
  provenance["mpr"] = Json::parse(row.mprs_json, nullptr, false);
  provenance["finished"] = row.finished_at.value_or("");
  provenance["config"] = Json::parse(row.config_json, nullptr, false);
  doc["provenance"] = std::move(provenance);
  return doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
         "\n";
}

}  // namespace platoonlab::study
