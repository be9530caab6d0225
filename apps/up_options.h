// SPDX-License-Identifier: BSD-3-Clause
// --up for the commands that need to know which way is up (extract --classify, render): auto or x,y,z.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <string>

namespace roomscan::apps {

/** \brief What --up says. */
struct UpOption
{
  bool automatic = true;                         ///< "auto": from the VIEWPOINT, else from the planes
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ(); ///< unit; when !automatic
};

/** \brief Parses "x,y,z" (three finite numbers). \throws std::invalid_argument with `usage` and the text */
Eigen::Vector3f parseXyz(const std::string& text, const std::string& usage);

/** \brief Parses "x,y,z" of --up: a non-zero finite vector, returned at unit length.
  * \throws std::invalid_argument with `usage` and the text, or naming the zero vector */
Eigen::Vector3f parseUpVector(const std::string& text, const std::string& usage);

/** \brief Parses "auto" or "x,y,z" (any non-zero finite vector). \throws std::invalid_argument naming the text */
UpOption parseUpOption(const std::string& text);

/** \brief Up from a PCD VIEWPOINT orientation: the orientation turns the sensor's levelled frame (z up) into the
  * cloud's frame, so up is orientation * z. Nothing when the orientation is the identity (PCD's default, which
  * says nothing) or not a unit quaternion.
  */
std::optional<Eigen::Vector3f> upFromViewpoint(const Eigen::Quaternionf& orientation);

} // namespace roomscan::apps
