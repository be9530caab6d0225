// SPDX-License-Identifier: BSD-3-Clause
// chooseAutoUp: the planes' up when they are sure of it, else the VIEWPOINT orientation's.
#include <roomscan/segmentation/auto_up.h>
#include <roomscan/up_direction.h>

#include <cmath>

namespace roomscan {

AutoUpChoice
chooseAutoUp(PlaneClassifier& classifier, const std::vector<Plane>& planes, const Eigen::Quaternionf& orientation)
{
  const PlaneClassifier::UpEstimate estimate = classifier.estimateUpFromRoom(planes);
  const bool sure = estimate.axis_known && estimate.sign_known;
  const std::optional<Eigen::Vector3f> from_viewpoint = upFromViewpoint(orientation);
  AutoUpChoice choice;
  choice.planes_up = estimate.up;
  if (!sure && from_viewpoint) {
    classifier.setAutoUp(false);
    classifier.setEstimateUp(false);
    classifier.setUp(*from_viewpoint);
    choice.source = "viewpoint";
    return choice;
  }
  const float disagreement_cos = std::cos(0.35f); // (20 degrees)
  if (sure && from_viewpoint && estimate.up.dot(*from_viewpoint) < disagreement_cos)
    choice.overruled_viewpoint_up = from_viewpoint;
  classifier.setAutoUp(true); // (classify() finds the same estimate again and keeps it in getInfo() for the JSON)
  choice.source = "planes";
  return choice;
}

} // namespace roomscan
