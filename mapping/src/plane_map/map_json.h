// SPDX-License-Identifier: BSD-3-Clause
// The JSON form of map planes and poses (PlaneMap::save / load). Doubles are written in their shortest exact form,
// so a map read back is the map written, bit for bit.
#pragma once

#include <roomscan/mapping/plane_map.h>

#include <nlohmann/json.hpp>

#include <string>

namespace roomscan {
namespace plane_map {

nlohmann::json planeToJson(const MapPlane& plane);
/** \throws DataError naming `where` and the missing or malformed field */
MapPlane planeFromJson(const nlohmann::json& j, const std::string& where);

/** \brief A cylinder landmark with the keys of the planes document's cylinders (id, axis_point, axis, radius,
  * extent, points: `roomscan render --planes` draws it) plus sweeps and its observations, which are read back. */
nlohmann::json cylinderToJson(const MapCylinder& cylinder);
/** \throws DataError naming `where` */
MapCylinder cylinderFromJson(const nlohmann::json& j, const std::string& where);

/** \brief Pose as its 3x4 matrix (rows) plus the TUM form for people; the matrix is what is read back. */
nlohmann::json poseToJson(const MapPose& pose);
/** \throws DataError naming `where` */
MapPose poseFromJson(const nlohmann::json& j, const std::string& where);

} // namespace plane_map
} // namespace roomscan
