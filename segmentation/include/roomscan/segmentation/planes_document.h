// SPDX-License-Identifier: BSD-3-Clause
// The planes document (the JSON of `roomscan extract --planes` and of the Python module's result.document()).
#pragma once

#include <roomscan/plane.h>
#include <roomscan/segmentation/cuboid_composer.h>
#include <roomscan/segmentation/cylinder_core.h>
#include <roomscan/segmentation/grid_plane_core.h>
#include <roomscan/segmentation/plane_classifier.h>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace roomscan {

/** \brief The planes document of one extraction: input, points, parameters (toJson()), timing_ms (per stage
  * [ms]), stats (counts, and the distances [m] and angle [deg] the extraction used) and planes (toJson() of each).
  * Callers add the viewpoint, the up fields (addUpFields()), the landmarks and the shapes.
  * \param[in] input name of the cloud the planes are from ("" for points given in memory)
  * \param[in] points number of points of that cloud (NaN included)
  * \param[in] params the parameters the extraction ran with
  * \param[in] timing, stats what GridPlaneSegmentation::getTiming() and getStats() returned after the extraction
  * \param[in] planes the extracted planes (an empty vector for a summary without them)
  */
nlohmann::json planesDocument(const std::string& input, std::size_t points, const GridPlaneParams& params,
                              const GridPlaneTiming& timing, const GridPlaneStats& stats,
                              const std::vector<Plane>& planes);

/** \brief Adds the up fields of a classified planes document: up (unit), up_source, up_estimated and, when the
  * planes decided up, up_confidence, up_axis_known, up_sign_known and (when they were unsure) up_reason.
  * \param[in] up_source where up came from: "given", "orthogonal", "viewpoint" or "planes" (written as "none" when
  *            the planes found no up axis)
  * \param[in] info PlaneClassifier::getInfo() after classify()
  * \param[in,out] doc the document the fields are set in
  */
void addUpFields(const std::string& up_source, const PlaneClassifier::Info& info, nlohmann::json& doc);

/** \brief The `cylinders` array of the planes document: id, axis_point [m], axis (unit), radius [m], extent (min and
  * max of the inliers along the axis from axis_point [m]), points (inlier count), rms [m] and arc_deg [deg].
  */
nlohmann::json cylindersToJson(const std::vector<Cylinder>& cylinders);

/** \brief The `cuboids` array of the planes document: id, center [m], size [m], axes (unit rows), planes (ids of
  * its faces) and class.
  */
nlohmann::json cuboidsToJson(const std::vector<Cuboid>& cuboids);

} // namespace roomscan
