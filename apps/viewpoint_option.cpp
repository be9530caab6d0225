// SPDX-License-Identifier: BSD-3-Clause
// --viewpoint: a cloud read with its sensor position, and the tool's note when the rows moved it.
#include "viewpoint_option.h"

#include <roomscan/exceptions.h>

#include <cstdio>

namespace roomscan::apps {

SensorCloud
loadSensorCloud(const std::string& path, const std::string& viewpoint, bool keep_zero, bool quiet)
{
  SensorCloud c = roomscan::loadSensorCloud(path, viewpoint, keep_zero);
  if (c.sensor.source == "rows" && !quiet)
    std::fprintf(stderr,
                 "roomscan: note: '%s': the rows of this scan put the sensor %.2f m from the VIEWPOINT, at (%.3f, "
                 "%.3f, %.3f) (--viewpoint file keeps the VIEWPOINT)\n",
                 printable(path).c_str(), static_cast<double>((c.sensor.origin - c.origin.head<3>()).norm()),
                 static_cast<double>(c.sensor.origin.x()), static_cast<double>(c.sensor.origin.y()),
                 static_cast<double>(c.sensor.origin.z()));
  return c;
}

} // namespace roomscan::apps
