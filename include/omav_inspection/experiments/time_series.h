// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace omav_inspection {

// A recorded time series (results/<name>.csv): a header of column names, the first of which is the time
// `t` [s], then one row of numbers per sample. Columns are looked up by name, never by position.
class TimeSeries {
 public:
  TimeSeries() = default;
  // Reads a CSV file; throws std::invalid_argument naming the file and line if it cannot be read or a row
  // does not have one number per column.
  static TimeSeries fromCsv(const std::string& path);

  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t size() const { return rows_.size(); }
  bool hasColumn(const std::string& name) const { return index(name) >= 0; }
  // The value of `column` at the first sample with t >= t_s; nullopt if there is no such column or sample.
  std::optional<double> at(const std::string& column, double t_s) const;

 private:
  int index(const std::string& name) const;
  std::vector<std::string> columns_;
  std::vector<std::vector<double>> rows_;
};

}  // namespace omav_inspection
