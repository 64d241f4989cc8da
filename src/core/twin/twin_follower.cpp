#include "laam_correction/twin/twin_follower.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <vector>

namespace laam {

TwinFollower::TwinFollower(DepositionTwin* twin, double max_gap)
    : twin_(twin), max_gap_(max_gap), deposited_until_(-std::numeric_limits<double>::infinity()) {
  if (!twin_) throw std::invalid_argument("TwinFollower: no twin");
  if (!(max_gap_ > 0.0)) throw std::invalid_argument("TwinFollower: max_gap must be > 0 s");
}

void TwinFollower::reset() {
  samples_.clear();
  events_.clear();
  state_before_events_ = false;
  deposited_until_ = -std::numeric_limits<double>::infinity();
}

bool TwinFollower::laserOnAt(double t) const {
  bool on = state_before_events_;
  for (const auto& e : events_) {
    if (e.first > t) break;
    on = e.second;
  }
  return on;
}

void TwinFollower::laserEvent(double t, bool on) {
  if (t < deposited_until_) ++late_events_;  // still recorded: it sets the state from now on
  const auto it = std::upper_bound(events_.begin(), events_.end(), t,
                                   [](double v, const std::pair<double, bool>& e) { return v < e.first; });
  events_.insert(it, {t, on});
}

TwinFollower::Sample TwinFollower::sample(double t, const Point3& p) {
  if (!samples_.empty()) {
    const double last = samples_.back().first;
    if (t == last) return Sample::Ignored;
    if (t < last) {
      reset();
      samples_.emplace_back(t, p);
      return Sample::TimeJumpedBack;
    }
  }
  samples_.emplace_back(t, p);
  while (samples_.size() > 2) {
    depositInterval(samples_[0].first, samples_[0].second, samples_[1].first, samples_[1].second);
    samples_.pop_front();
  }
  return Sample::Accepted;
}

void TwinFollower::flush() {
  if (samples_.size() == 2) {
    depositInterval(samples_[0].first, samples_[0].second, samples_[1].first, samples_[1].second);
    samples_.pop_front();
  }
}

void TwinFollower::depositInterval(double t0, const Point3& p0, double t1, const Point3& p1) {
  std::vector<double> cuts{t0};
  for (const auto& e : events_)
    if (e.first > t0 && e.first < t1) cuts.push_back(e.first);
  cuts.push_back(t1);
  const double T = t1 - t0;
  bool any_on = false;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    if (!laserOnAt(cuts[i])) continue;
    any_on = true;
    const double a = (cuts[i] - t0) / T, b = (cuts[i + 1] - t0) / T;
    twin_->depositMove(p0 + a * (p1 - p0), p0 + b * (p1 - p0), cuts[i], cuts[i + 1]);
  }
  if (any_on && T > max_gap_) {
    ++long_gaps_;
    longest_gap_ = std::max(longest_gap_, T);
  }
  deposited_until_ = t1;
  pruneEvents(t1);
}

void TwinFollower::pruneEvents(double t) {
  // Keep the state at t and every later event.
  while (!events_.empty() && events_.front().first <= t) {
    state_before_events_ = events_.front().second;
    events_.pop_front();
  }
}

}  // namespace laam
