// SPDX-License-Identifier: BSD-3-Clause
// chooseAutoUp: the planes' up when they are sure of it, else the VIEWPOINT orientation's.
#include <roomscan/segmentation/auto_up.h>
#include <roomscan/up_direction.h>

#include <cmath>
#include <cstdio>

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

bool
autoUpUnsure(const std::string& source, const PlaneClassifier::Info& classified)
{
  const PlaneClassifier::UpEstimate& est = classified.up_estimate;
  return source == "planes" && !(est.axis_known && est.sign_known);
}

std::vector<std::string>
autoUpWarnings(const AutoUpChoice& choice, const PlaneClassifier::Info& classified, const std::string& give_up)
{
  std::vector<std::string> warnings;
  char text[256];
  if (choice.overruled_viewpoint_up) {
    const Eigen::Vector3f& v = *choice.overruled_viewpoint_up;
    const Eigen::Vector3f& p = choice.planes_up;
    std::snprintf(text, sizeof text,
                  "the VIEWPOINT orientation puts up at (%.2f, %.2f, %.2f), the planes at (%.2f, %.2f, %.2f); the "
                  "planes are taken (give %s to choose)",
                  v.x(), v.y(), v.z(), p.x(), p.y(), p.z(), give_up.c_str());
    warnings.emplace_back(text);
  }
  const PlaneClassifier::UpEstimate& est = classified.up_estimate;
  if (autoUpUnsure(choice.source, classified))
    warnings.push_back(std::string("up is ") + (est.axis_known ? "known only up to its sign" : "unknown") + " (" +
                       est.reason + "); the planes it decides are labelled unknown (give " + give_up + ")");
  return warnings;
}

} // namespace roomscan
