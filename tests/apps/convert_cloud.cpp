// SPDX-License-Identifier: BSD-3-Clause
// Test helper: writes a cloud (any format roomscan reads) as PLY through pcl::PLYWriter, or as x y z text, so that
// the CLI tests can feed the same points in every input format; or as a binary PCD whose VIEWPOINT says nothing (the
// origin, no turn), as some datasets store scans taken elsewhere; or whose VIEWPOINT orientation is turned by 90
// degrees about x, as a camera's convention would store it (up along -y); or as an ASCII PCD with all its fields,
// whose lines the CLI tests can count.
//   convert_cloud IN OUT ply-binary|ply-ascii|xyz|pcd-no-viewpoint|pcd-camera-orientation|pcd-ascii
#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

int
main(int argc, char** argv)
{
  if (argc != 4) {
    std::cerr << "usage: convert_cloud IN OUT ply-binary|ply-ascii|xyz|pcd-no-viewpoint|pcd-camera-orientation|"
                 "pcd-ascii\n";
    return 2;
  }
  const std::string mode = argv[3];
  try {
    pcl::PCLPointCloud2 blob;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    roomscan::loadCloud(argv[1], blob, &origin, &orientation);
    if (mode == "xyz") {
      pcl::PointCloud<pcl::PointXYZ> cloud;
      roomscan::blobToXYZ(blob, cloud, /*zero_is_invalid=*/false);
      std::FILE* out = std::fopen(argv[2], "w");
      if (!out)
        throw roomscan::IOError(std::string("cannot write ") + argv[2]);
      for (const auto& p : cloud) // %.9g: every float comes back exactly
        std::fprintf(out, "%.9g %.9g %.9g\n", p.x, p.y, p.z);
      return std::fclose(out) == 0 ? 0 : 1;
    }
    if (mode == "pcd-no-viewpoint") {
      roomscan::savePCD(argv[2], blob, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity());
      return 0;
    }
    if (mode == "pcd-camera-orientation") {
      const Eigen::Quaternionf camera(Eigen::AngleAxisf(static_cast<float>(M_PI / 2), Eigen::Vector3f::UnitX()));
      roomscan::savePCD(argv[2], blob, origin, orientation * camera);
      return 0;
    }
    if (mode == "pcd-ascii")
      return pcl::PCDWriter().writeASCII(argv[2], blob, origin, orientation) == 0 ? 0 : 1;
    if (mode != "ply-binary" && mode != "ply-ascii") {
      std::cerr << "convert_cloud: unknown mode '" << mode << "'\n";
      return 2;
    }
    pcl::PLYWriter writer;
    return writer.write(argv[2], blob, origin, orientation, mode == "ply-binary", /*use_camera=*/true) == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "convert_cloud: " << roomscan::describe(e) << "\n";
    return 1;
  }
}
