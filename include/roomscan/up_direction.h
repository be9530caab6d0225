// SPDX-License-Identifier: BSD-3-Clause
// Which way is up: the text "auto" or "x,y,z" the tools and the Python module take, and up from a VIEWPOINT.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <string>

namespace roomscan {

/** \brief What an up setting ("auto" or "x,y,z", the tool's --up) says. */
struct UpOption
{
  bool automatic = true;                         ///< "auto": from the VIEWPOINT, else from the planes
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ(); ///< unit length, no unit (a direction); used when !automatic
};

/** \brief Parses "x,y,z": three finite numbers separated by commas, nothing after them.
  * \param[in] text the text to parse
  * \param[in] usage the start of the error message, saying what valid text is (e.g. "--up must be auto or x,y,z")
  * \return the three numbers, in the unit of the caller's quantity
  * \throws std::invalid_argument "<usage>, got '<text>'" (or "<usage> (finite numbers), got '<text>'")
  */
Eigen::Vector3f parseXyz(const std::string& text, const std::string& usage);

/** \brief Parses the "x,y,z" of an up direction: a non-zero finite vector.
  * \param[in] text the text to parse
  * \param[in] usage the start of the error message for text that is no "x,y,z" (as parseXyz())
  * \return the vector at unit length
  * \throws std::invalid_argument as parseXyz(), or naming the zero vector (norm below 1e-6)
  */
Eigen::Vector3f parseUpVector(const std::string& text, const std::string& usage);

/** \brief Parses an up setting: "auto" (or "") or "x,y,z" (any non-zero finite vector).
  * \throws std::invalid_argument naming the text
  */
UpOption parseUpOption(const std::string& text);

/** \brief Up from a PCD VIEWPOINT orientation: the orientation turns the sensor's levelled frame (z up) into the
  * cloud's frame, so up is orientation * z.
  * \return the unit up vector in the cloud's frame, or nothing when the orientation is the identity (PCD's
  *         default, which says nothing) or not a unit quaternion (norm off by more than 1e-3, or not finite)
  */
std::optional<Eigen::Vector3f> upFromViewpoint(const Eigen::Quaternionf& orientation);

} // namespace roomscan
