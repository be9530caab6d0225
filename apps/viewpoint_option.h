// SPDX-License-Identifier: BSD-3-Clause
// --viewpoint for the commands that orient normals towards the sensor: the settings and the reading of a cloud
// with its sensor position are the library's (roomscan/sensor_position.h); the tool adds its note on stderr.
#pragma once

#include <roomscan/sensor_position.h>

#include <string>

namespace roomscan::apps {

/** \brief roomscan::loadSensorCloud(), with a note on stderr (unless quiet) when the rows of the scan moved the
  * sensor away from the stored VIEWPOINT.
  * \throws IOError, DataError naming the file, std::invalid_argument for bad --viewpoint text
  */
SensorCloud loadSensorCloud(const std::string& path, const std::string& viewpoint, bool keep_zero, bool quiet);

} // namespace roomscan::apps
