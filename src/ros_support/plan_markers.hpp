// RViz markers of one correction plan (/laam/plan/markers): the cross-section outline, the
// points above each reference plane coloured by DBSCAN cluster, the cluster hulls and dents,
// the deposition regions and the tool path (laser on red, travel green).
#pragma once

#include <ros/time.h>
#include <visualization_msgs/MarkerArray.h>

#include <string>

#include "laam_correction/planner/correction_planner.hpp"

namespace laam_correction {

/// The plan's markers in `frame`, led by a DELETEALL that drops the previous plan's.
visualization_msgs::MarkerArray planMarkers(const laam::CorrectionPlan& plan, const laam::PolygonWithHoles& section,
                                            const std::string& frame, const ros::Time& stamp);

}  // namespace laam_correction
