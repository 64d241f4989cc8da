// Drives a DepositionTwin from a sampled laser-TCP path and laser switch events that arrive as
// separate streams (on the cell: joint states and the laser output are different messages, and
// callbacks of a multi-threaded nodelet manager may run out of order). ROS-free.
//
// The path between two consecutive samples is taken as straight at constant speed, split at
// the laser events inside it; the "on" parts deposit. A sample interval is deposited only
// when the next sample has arrived (one sample of latency), so that an event stamped inside
// it has had time to arrive. Units: metres, seconds (any clock, the same for both streams).
#pragma once
#include <deque>
#include <utility>

#include "laam_correction/twin/deposition_twin.hpp"

namespace laam {

/// Feeds the twin from a stream of TCP samples and laser events, as the cell's ProcessTwin gets them.
class TwinFollower {
 public:
  /// What sample() did with a sample.
  enum class Sample { Accepted, Ignored, TimeJumpedBack };

  /// `twin` must outlive the follower. `max_gap`: a sample interval longer than this with the
  /// laser on is still deposited along the chord (the best estimate) but counted as a gap
  /// (longGaps()): the caller should warn, the path there is not known.
  /// Throws std::invalid_argument for a null twin or max_gap <= 0.
  TwinFollower(DepositionTwin* twin, double max_gap);

  /// The laser output switched at time t. Events may come in any order relative to samples of
  /// later times; an event older than the interval already deposited cannot act any more
  /// (counted in lateEvents()).
  void laserEvent(double t, bool on);

  /// A TCP position at time t. A time equal to the last sample's is ignored; an earlier time
  /// (simulation restarted) drops the pending path and events and starts again from here.
  Sample sample(double t, const Point3& p);

  /// Deposit the last pending interval (end of a stream, offline use).
  void flush();

  /// Forget samples and events (the twin itself is not touched).
  void reset();

  /// Laser state at time t (s) from the events received.
  bool laserOnAt(double t) const;
  /// Intervals longer than max_gap deposited with the laser on (the path there is a guess).
  int longGaps() const { return long_gaps_; }
  /// Longest interval deposited with the laser on (s).
  double longestGap() const { return longest_gap_; }  // s, longest interval deposited with the laser on
  /// Laser events that came too late to act.
  int lateEvents() const { return late_events_; }
  /// End of the deposited stretch (s); -inf before the first interval.
  double depositedUntil() const { return deposited_until_; }  // s, -inf before the first interval

 private:
  void depositInterval(double t0, const Point3& p0, double t1, const Point3& p1);
  void pruneEvents(double t);

  DepositionTwin* twin_;
  double max_gap_;
  std::deque<std::pair<double, Point3>> samples_;  // at most 2 pending
  std::deque<std::pair<double, bool>> events_;     // sorted by time
  bool state_before_events_ = false;               // laser state before events_.front()
  double deposited_until_;
  int long_gaps_ = 0, late_events_ = 0;
  double longest_gap_ = 0.0;
};

}  // namespace laam
