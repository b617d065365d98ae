// SPDX-License-Identifier: BSD-3-Clause
// The last N samples of one input by stamp: how a nodelet pairs messages of one sample that arrive on
// separate connections (odometry k with its estimate k, wrench_applied k-1 with odometry k, a command with
// the attitude of its sample).
#pragma once

#include <ros/time.h>

#include <array>
#include <cstddef>

namespace omav_inspection {

template <typename T, std::size_t N>
class StampedRing {
 public:
  struct Entry {
    ros::Time stamp;  // zero: empty
    T value{};
  };

  void push(const ros::Time& stamp, const T& value) {
    entries_[head_] = {stamp, value};
    head_ = (head_ + 1) % N;
  }
  void clear() { entries_.fill(Entry{}); }

  // The entry stamped exactly `stamp` (never an empty one), or nullptr.
  const Entry* at(const ros::Time& stamp) const {
    if (stamp.isZero()) return nullptr;
    for (const Entry& e : entries_)
      if (e.stamp == stamp) return &e;
    return nullptr;
  }
  // The newest entry stamped at or before `stamp` (strictly before if `strict`), or nullptr.
  const Entry* newestUpTo(const ros::Time& stamp, bool strict) const {
    const Entry* best = nullptr;
    for (const Entry& e : entries_)
      if (!e.stamp.isZero() && (strict ? e.stamp < stamp : e.stamp <= stamp) &&
          (best == nullptr || e.stamp > best->stamp))
        best = &e;
    return best;
  }
  // The entry pushed last (empty if none).
  const Entry& last() const { return entries_[(head_ + N - 1) % N]; }

 private:
  std::array<Entry, N> entries_{};
  std::size_t head_ = 0;
};

}  // namespace omav_inspection
