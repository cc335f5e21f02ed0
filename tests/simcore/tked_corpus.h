// The corpus of recorded TKED step problems (tests/simcore/tked_corpus.txt,
// written by tests/tools/tked_corpus.cc record): each problem is the window
// of cars a run of ICVs sees (the run, the car ahead of it and the one ahead
// of that, the car behind), their state at the step, the shifted previous plan
// and the readings it was recorded under. Read back, it builds exactly the
// TkedProblem the controller solved.
#ifndef TESTS_SIMCORE_TKED_CORPUS_H_
#define TESTS_SIMCORE_TKED_CORPUS_H_

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "simcore/param_registry.h"
#include "simcore/params.h"
#include "simcore/platoon.h"
#include "step_view.h"

namespace simcore::corpus {

struct CorpusCar {
  VehicleType type = VehicleType::kHV;
  double mass_kg = 0, length_m = 0, max_decel_mps2 = 0;
  double x_m = 0, v_mps = 0, a_mps2 = 0, v_prev_mps = 0;
  int cue_step = -1, brake_step = -1;
};

struct CorpusProblem {
  std::string label;     // reading/mpr/crash|nocrash/class
  std::string settings;  // "key=value,key=value" (empty: the defaults)
  int step = 0;
  int group_begin = 0, group_size = 0;  // the run, in window indices
  std::vector<CorpusCar> cars;          // the window
  std::vector<double> previous_plan;    // group_size * blocks values

  // The problem class: the label without its reading and MPR.
  std::string ProblemClass() const {
    const size_t a = label.find('/');
    const size_t b = a == std::string::npos ? a : label.find('/', a + 1);
    return b == std::string::npos ? label : label.substr(b + 1);
  }
};

// Params of the problem (defaults + its settings); false on an unknown key.
inline bool ProblemParams(const CorpusProblem& p, Params* params) {
  *params = Params{};
  // The NLopt reference and newton differ only in tked.algorithm.
  std::stringstream in(p.settings);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos) return false;
    if (!SetParamFromText(*params, item.substr(0, eq), item.substr(eq + 1))
             .ok())
      return false;
  }
  return true;
}

// The arrays a StepView points into, for one problem.
struct CorpusView {
  Platoon platoon;
  std::vector<double> x, v, a, v_prev;
  std::vector<int> cue, brake;
  std::vector<VehicleType> type;
  std::vector<int> group;
  StepView view;

  explicit CorpusView(const CorpusProblem& p) {
    const int n = static_cast<int>(p.cars.size());
    platoon.n = n;
    for (const CorpusCar& c : p.cars) {
      platoon.mass_kg.push_back(c.mass_kg);
      platoon.length_m.push_back(c.length_m);
      platoon.max_decel_mps2.push_back(c.max_decel_mps2);
      x.push_back(c.x_m);
      v.push_back(c.v_mps);
      a.push_back(c.a_mps2);
      v_prev.push_back(c.v_prev_mps);
      cue.push_back(c.cue_step);
      brake.push_back(c.brake_step);
      type.push_back(c.type);
    }
    for (int r = 0; r < p.group_size; ++r) group.push_back(p.group_begin + r);
    view.step = p.step;
    view.n = n;
    view.x_m = x.data();
    view.v_mps = v.data();
    view.a_mps2 = a.data();
    view.v_prev_mps = v_prev.data();
    view.cue_step = cue.data();
    view.brake_step = brake.data();
    view.type = type.data();
    view.platoon = &platoon;
  }
  CorpusView(const CorpusView&) = delete;
  CorpusView& operator=(const CorpusView&) = delete;
};

// Text format, one problem:
//   problem LABEL STEP GROUP_BEGIN GROUP_SIZE CARS SETTINGS|-
//   car TYPE MASS LENGTH D X V A V_PREV CUE BRAKE      (CARS lines)
//   plan V1 V2 ...
// Numbers with 17 significant digits (exact round trip); '#' lines comments.
inline std::string Format(double value) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", value);
  return buf;
}

inline void WriteProblem(std::ostream& out, const CorpusProblem& p) {
  out << "problem " << p.label << ' ' << p.step << ' ' << p.group_begin << ' '
      << p.group_size << ' ' << p.cars.size() << ' '
      << (p.settings.empty() ? "-" : p.settings) << '\n';
  for (const CorpusCar& c : p.cars) {
    out << "car " << static_cast<int>(c.type) << ' ' << Format(c.mass_kg) << ' '
        << Format(c.length_m) << ' ' << Format(c.max_decel_mps2) << ' '
        << Format(c.x_m) << ' ' << Format(c.v_mps) << ' ' << Format(c.a_mps2)
        << ' ' << Format(c.v_prev_mps) << ' ' << c.cue_step << ' '
        << c.brake_step << '\n';
  }
  out << "plan";
  for (double z : p.previous_plan) out << ' ' << Format(z);
  out << '\n';
}

// Empty on a missing or malformed file.
inline std::vector<CorpusProblem> ReadCorpus(const std::string& path) {
  std::vector<CorpusProblem> problems;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream head(line);
    std::string word;
    head >> word;
    if (word != "problem") return {};
    CorpusProblem p;
    size_t cars = 0;
    head >> p.label >> p.step >> p.group_begin >> p.group_size >> cars >>
        p.settings;
    if (!head || cars == 0 || cars > 1000) return {};
    if (p.settings == "-") p.settings.clear();
    for (size_t i = 0; i < cars; ++i) {
      if (!std::getline(in, line)) return {};
      std::istringstream row(line);
      CorpusCar c;
      int type = 0;
      row >> word >> type >> c.mass_kg >> c.length_m >> c.max_decel_mps2 >>
          c.x_m >> c.v_mps >> c.a_mps2 >> c.v_prev_mps >> c.cue_step >>
          c.brake_step;
      if (!row || word != "car") return {};
      c.type = static_cast<VehicleType>(type);
      p.cars.push_back(c);
    }
    if (!std::getline(in, line)) return {};
    std::istringstream plan(line);
    plan >> word;
    if (word != "plan") return {};
    double z = 0;
    while (plan >> z) p.previous_plan.push_back(z);
    problems.push_back(std::move(p));
  }
  return problems;
}

}  // namespace simcore::corpus

#endif  // TESTS_SIMCORE_TKED_CORPUS_H_
