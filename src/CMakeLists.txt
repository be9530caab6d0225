# SPDX-License-Identifier: BSD-3-Clause
roomscan_add_module(core
  SOURCES plane.cpp plane_labels.cpp exceptions.cpp cloud_io.cpp cloud_formats.cpp output_file.cpp point_types.cpp polygon2d.cpp scan_origin.cpp sensor_position.cpp up_direction.cpp
  DEPS roomscan_pcl nlohmann_json::nlohmann_json)
