// SPDX-License-Identifier: BSD-3-Clause
// How `--up auto` settles the up direction of one cloud's planes, for the tool and the Python module alike.
#pragma once

#include <roomscan/plane.h>
#include <roomscan/segmentation/plane_classifier.h>

#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <vector>

namespace roomscan {

/** \brief What chooseAutoUp() chose. */
struct AutoUpChoice
{
  std::string source; ///< "planes": their own reading (setAutoUp(true)); "viewpoint": the VIEWPOINT orientation's
  /** When the planes were sure of up and the VIEWPOINT orientation puts it more than 20 degrees away: that up, which
    * lost (a caller may warn that the stored orientation says otherwise). */
  std::optional<Eigen::Vector3f> overruled_viewpoint_up;
  Eigen::Vector3f planes_up = Eigen::Vector3f::UnitZ(); ///< the planes' reading (unit)
};

/** \brief Sets classifier's up as `--up auto` does, before its classify(planes): the planes' own reading
  * (PlaneClassifier::estimateUpFromRoom) when they are sure of it, else the up of the VIEWPOINT orientation when that
  * is not the identity, else the planes' unsure reading (classify() then labels what it decides unknown). The planes
  * come first because VIEWPOINT orientations follow no one convention (PCL's Kinect files store a camera's).
  */
AutoUpChoice chooseAutoUp(PlaneClassifier& classifier, const std::vector<Plane>& planes,
                          const Eigen::Quaternionf& orientation);

/** \brief Whether up stayed unsure after classify() with up from `source` ("planes", "viewpoint", "given", ...):
  * the planes' own reading was taken and it knows the vertical axis or its sign not (the classes it decides are
  * unknown then). */
bool autoUpUnsure(const std::string& source, const PlaneClassifier::Info& classified);

/** \brief The warnings a caller of chooseAutoUp() gives after classify(): that the planes overruled the VIEWPOINT
  * orientation, and that up stayed unsure so the classes it decides are unknown; none when neither happened.
  * \param[in] give_up how the caller's user gives up instead ("--up x,y,z"), for the hint the warnings end with */
std::vector<std::string> autoUpWarnings(const AutoUpChoice& choice, const PlaneClassifier::Info& classified,
                                        const std::string& give_up);

} // namespace roomscan
