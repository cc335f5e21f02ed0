// The record codec (api/record_codec) on random simcore records: the JSON
// objects and CSV rows of /iterations, /crashes and /trajectory. Besides not
// crashing: JSON and CSV carry the same fields in the column order, a finite
// double reads back bit for bit from both (JSON null and an empty CSV field
// otherwise), integers and names unchanged.
#include <fuzzer/FuzzedDataProvider.h>

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "api/record_codec.h"
#include "fuzz_check.h"
#include "random_records.h"

using namespace platoonlab;

namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

void CheckCell(const api::Cell& cell, const api::Json& j,
               const std::string& csv) {
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double>) {
          if (!std::isfinite(v)) {
            FUZZ_CHECK(j.is_null() && csv.empty());
            return;
          }
          FUZZ_CHECK(j.is_number() && j.get<double>() == v);
          double back = 0;
          auto r = std::from_chars(csv.data(), csv.data() + csv.size(), back);
          FUZZ_CHECK(r.ec == std::errc() && r.ptr == csv.data() + csv.size());
          FUZZ_CHECK(back == v && std::signbit(back) == std::signbit(v));
        } else if constexpr (std::is_same_v<T, std::string_view>) {
          FUZZ_CHECK(j.get<std::string>() == v && csv == v);
        } else if constexpr (std::is_same_v<T, bool>) {
          FUZZ_CHECK(j.get<bool>() == v && csv == (v ? "true" : "false"));
        } else {
          FUZZ_CHECK(j.get<T>() == v && csv == std::to_string(v));
        }
      },
      cell);
}

template <typename Row>
void CheckRow(const Row& row, api::Columns<Row> columns) {
  const api::Json j = api::Json::parse(api::RowJson(row, columns).dump());
  std::string line;
  api::AppendCsvRow(row, columns, &line);
  FUZZ_CHECK(!line.empty() && line.back() == '\n');
  line.pop_back();
  const std::vector<std::string> fields = SplitCsv(line);
  const std::string header = api::CsvHeader(columns);
  FUZZ_CHECK(SplitCsv(header.substr(0, header.size() - 1)).size() ==
             columns.size());
  FUZZ_CHECK(fields.size() == columns.size() && j.size() == columns.size());
  size_t i = 0;
  for (auto it = j.begin(); it != j.end(); ++it, ++i) {
    FUZZ_CHECK(it.key() == columns[i].name);
    CheckCell(columns[i].get(row), it.value(), fields[i]);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  const int n_vehicles = in.ConsumeIntegralInRange<int>(2, 40);
  const auto algorithm = simcore::kAlgorithms[in.ConsumeIntegralInRange<int>(
      0, std::size(simcore::kAlgorithms) - 1)];
  const int mpr_index = in.ConsumeIntegralInRange<int>(0, 1000);
  const double mpr = in.ConsumeProbability<double>();
  while (in.remaining_bytes() > 0) {
    switch (in.ConsumeIntegralInRange<int>(0, 2)) {
      case 0: {
        store::IterationRow row;
        row.algorithm = simcore::AlgorithmName(algorithm);
        row.mpr_index = mpr_index;
        row.mpr = mpr;
        row.record = fuzz::AnyIteration(in, n_vehicles, 0);
        CheckRow(row, api::IterationColumns());
        break;
      }
      case 1: {
        store::CrashRow row;
        row.algorithm = simcore::AlgorithmName(algorithm);
        row.mpr_index = mpr_index;
        row.mpr = mpr;
        row.iteration = in.ConsumeIntegralInRange<int64_t>(0, INT64_MAX);
        row.crash = fuzz::AnyCrash(in, n_vehicles);
        CheckRow(row, api::CrashRowColumns());
        CheckRow(row.crash, api::CrashRecordColumns());
        break;
      }
      default: {
        simcore::TraceSample s;
        s.t_s = fuzz::AnyDouble(in);
        s.car = in.ConsumeIntegralInRange<int>(1, n_vehicles);
        s.type = fuzz::AnyType(in);
        s.x_m = fuzz::AnyDouble(in);
        s.v_mps = fuzz::AnyDouble(in);
        s.a_mps2 = fuzz::AnyDouble(in);
        s.a_des_mps2 = fuzz::AnyDouble(in);
        s.gap_m = s.car == 1 ? std::nan("") : fuzz::AnyDouble(in);
        s.crash = in.ConsumeBool();
        CheckRow(s, api::TraceSampleColumns());
        break;
      }
    }
  }
  return 0;
}
