// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/experiments/time_series.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace omav_inspection {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
  return cells;
}

}  // namespace

TimeSeries TimeSeries::fromCsv(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::invalid_argument("time series: cannot read '" + path + "'");
  TimeSeries ts;
  std::string line;
  if (!std::getline(f, line)) throw std::invalid_argument("time series '" + path + "': no header");
  ts.columns_ = split(line);
  if (ts.columns_.empty() || ts.columns_[0] != "t")
    throw std::invalid_argument("time series '" + path + "': the first column must be 't'");
  for (std::size_t n = 2; std::getline(f, line); ++n) {
    const std::vector<std::string> cells = split(line);
    if (cells.size() != ts.columns_.size())
      throw std::invalid_argument("time series '" + path + "' line " + std::to_string(n) + ": " +
                                  std::to_string(cells.size()) + " cells for " + std::to_string(ts.columns_.size()) +
                                  " columns");
    std::vector<double> row(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) {
      try {
        std::size_t used = 0;
        row[i] = std::stod(cells[i], &used);
        if (used != cells[i].size()) throw std::invalid_argument(cells[i]);
      } catch (const std::exception&) {
        throw std::invalid_argument("time series '" + path + "' line " + std::to_string(n) + ": '" + cells[i] +
                                    "' in column " + ts.columns_[i] + " is not a number");
      }
    }
    ts.rows_.push_back(std::move(row));
  }
  return ts;
}

int TimeSeries::index(const std::string& name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i] == name) return static_cast<int>(i);
  return -1;
}

std::optional<double> TimeSeries::at(const std::string& column, double t_s) const {
  const int c = index(column);
  if (c < 0) return std::nullopt;
  for (const auto& row : rows_)
    if (row[0] >= t_s - 1e-9) return row[static_cast<std::size_t>(c)];
  return std::nullopt;
}

}  // namespace omav_inspection
