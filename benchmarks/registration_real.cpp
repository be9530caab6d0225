// SPDX-License-Identifier: BSD-3-Clause
// The pcl_rooms pair (PCL's NDT tutorial): no truth, so the three methods are compared with each other.
#include "registration_real.h"
#include "registration_peers.h"

#include <roomscan/registration/plane_registration_pcl.h>

#include <pcl/common/transforms.h>
#include <pcl/filters/filter.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace roomscan {
namespace bench {
namespace {

constexpr double kDeg = M_PI / 180.0;

XyzCloud::Ptr
load(const std::string& path)
{
  auto cloud = std::make_shared<XyzCloud>();
  if (pcl::io::loadPCDFile(path, *cloud) != 0)
    return nullptr;
  std::vector<int> kept;
  const Eigen::Vector4f origin = cloud->sensor_origin_;
  cloud->is_dense = false;
  pcl::removeNaNFromPointCloud(*cloud, *cloud, kept);
  cloud->sensor_origin_ = origin;
  return cloud;
}

void
printPose(const char* name, const Eigen::Isometry3d& pose, const char* extra)
{
  const Eigen::AngleAxisd aa(pose.linear());
  const Eigen::Vector3d t = pose.translation();
  std::printf("| %s | %.5f %.5f %.5f | %.4f | (%.4f, %.4f, %.4f) | %s |\n", name, t.x(), t.y(), t.z(),
              aa.angle() / kDeg, aa.axis().x(), aa.axis().y(), aa.axis().z(), extra);
}

void
printDifference(const char* a, const char* b, const Eigen::Isometry3d& pa, const Eigen::Isometry3d& pb)
{
  const double r = Eigen::AngleAxisd(pa.linear().transpose() * pb.linear()).angle() / kDeg;
  const double t = (pa.translation() - pb.translation()).norm() * 1000.0;
  std::printf("| %s against %s | %.3f deg | %.1f mm |\n", a, b, r, t);
}

/** Both scans in the target frame (the source moved by pose), walls only, and which scan each point came from. */
bool
writeMerged(const XyzCloud& source, const XyzCloud& target, const Eigen::Isometry3d& pose, const std::string& dir)
{
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  XyzCloud moved;
  pcl::transformPointCloud(source, moved, pose.matrix().cast<float>());
  // Floor and ceiling would hide the walls from above: keep what lies between the target's 2nd and 98th height
  // percentiles, 0.3 m in from each (the scans are z up).
  std::vector<float> z;
  for (const auto& p : target)
    z.push_back(p.z);
  std::sort(z.begin(), z.end());
  const float low = z[z.size() / 50] + 0.3f, high = z[z.size() - 1 - z.size() / 50] - 0.3f;
  XyzCloud merged;
  std::vector<int> scan;
  for (const XyzCloud* cloud : {&target, static_cast<const XyzCloud*>(&moved)})
    for (const auto& p : *cloud)
      if (p.z > low && p.z < high) {
        merged.push_back(p);
        scan.push_back(cloud == &target ? 0 : 1);
      }
  merged.sensor_origin_ = target.sensor_origin_;
  const std::string pcd = dir + "/pcl_rooms_aligned.pcd", labels = dir + "/pcl_rooms_aligned.labels.txt";
  if (pcl::io::savePCDFileBinary(pcd, merged) != 0)
    return false;
  std::ofstream out(labels);
  for (int label : scan)
    out << label << "\n";
  std::printf("wrote %s and %s\n", pcd.c_str(), labels.c_str());
  return bool(out);
}

/** roomscan's answer on the real pair and a line of notes for the table. */
struct Roomscan
{
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  bool converged = false;
  std::string notes;
};

Roomscan
runRoomscan(const XyzCloud::ConstPtr& source, const XyzCloud::ConstPtr& target, const Eigen::Isometry3d& guess,
            const PlaneRegistrationParams& params)
{
  PlaneRegistration<pcl::PointXYZ> reg;
  GridPlaneParams extraction;
  extraction.threads = 1;
  extraction.outline = OutlineType::hull;
  reg.setExtractionParams(extraction);
  reg.setRegistrationParams(params);
  reg.setInputSource(source);
  reg.setInputTarget(target);
  XyzCloud aligned;
  reg.align(aligned, guess.matrix().cast<float>());
  const PlaneRegistrationResult& r = reg.getResult();
  const PlaneRegistrationTiming& t = reg.getTiming();
  Roomscan out;
  out.pose.matrix() = reg.getFinalTransformation().cast<double>();
  out.converged = reg.hasConverged();
  char notes[512];
  std::snprintf(notes, sizeof notes,
                "%s; %d of %zu / %zu planes matched, %.0f %% of the plane area explained; matched-plane rms %.1f mm; "
                "%.1f ms (register %.2f ms)",
                out.converged ? "converged" : ("failed, the guess: " + r.reason).c_str(), r.inlier_pairs,
                reg.getSourcePlanes().size(), reg.getTargetPlanes().size(), 100.0 * r.explained, r.rms * 1000.0,
                t.extract_source + t.extract_target + t.register_planes, t.register_planes);
  out.notes = notes;
  return out;
}

} // namespace

int
runPclRooms(const std::string& data_dir, const std::string& out_dir)
{
  const std::string dir = data_dir + "/pcl_rooms";
  std::printf("\npcl_rooms (room_scan2 onto room_scan1, PCL's NDT tutorial pair): ");
  if (!std::filesystem::exists(dir + "/room_scan1.pcd") || !std::filesystem::exists(dir + "/room_scan2.pcd")) {
    std::printf("skipped, %s/room_scan1.pcd and room_scan2.pcd are absent\n", dir.c_str());
    return 0;
  }
  const XyzCloud::Ptr target = load(dir + "/room_scan1.pcd"), source = load(dir + "/room_scan2.pcd");
  if (!target || !source) {
    std::printf("cannot read the scans in %s\n", dir.c_str());
    return 1;
  }
  const Eigen::Isometry3d guess(Eigen::Translation3d(1.79387, 0.720047, 0.0) *
                                Eigen::AngleAxisd(0.6931, Eigen::Vector3d::UnitZ()));
  std::printf("%zu and %zu points; guess = 0.6931 rad about z, t = (1.79387, 0.720047, 0)\n\n", source->size(),
              target->size());

  const Roomscan ours = runRoomscan(source, target, guess, PlaneRegistrationParams());
  PeerParams tutorial; // the NDT tutorial's settings
  tutorial.voxel = 0.2;
  tutorial.ndt_approximate_source = true;
  tutorial.ndt_resolution = 1.0;
  tutorial.ndt_step = 0.1;
  tutorial.ndt_epsilon = 0.01;
  tutorial.ndt_iterations = 35;
  const PeerResult ndt = runPeer(2, source, target, guess, tutorial);
  const PeerResult gicp = runPeer(0, source, target, guess, PeerParams());

  char extra[256];
  std::printf("| method | translation [m] | rotation [deg] | axis | notes |\n|---|---|---|---|---|\n");
  printPose("roomscan", ours.pose, ours.notes.c_str());
  std::optional<Roomscan> relaxed; // when the defaults give up: what a lower explained share would have said
  if (!ours.converged) {
    PlaneRegistrationParams p;
    p.min_explained = 0.5;
    relaxed = runRoomscan(source, target, guess, p);
    printPose("roomscan, min_explained 0.5", relaxed->pose, relaxed->notes.c_str());
  }
  std::snprintf(extra, sizeof extra, "%s; %.0f ms", ndt.converged ? "converged" : "not converged", ndt.ms);
  printPose("pcl NDT (tutorial settings)", ndt.pose, extra);
  std::snprintf(extra, sizeof extra, "%s; %.0f ms", gicp.converged ? "converged" : "not converged", gicp.ms);
  printPose("pcl GICP (5 cm voxels)", gicp.pose, extra);
  const Roomscan& shown = ours.converged || !relaxed ? ours : *relaxed;
  std::printf("\n| pair | rotation | translation |\n|---|---|---|\n");
  const char* name = &shown == &ours ? "roomscan" : "roomscan (min_explained 0.5)";
  printDifference(name, "NDT", shown.pose, ndt.pose);
  printDifference(name, "GICP", shown.pose, gicp.pose);
  printDifference("NDT", "GICP", ndt.pose, gicp.pose);
  if (!out_dir.empty() && !shown.converged)
    std::printf("roomscan did not converge: the merged cloud is written with GICP's pose\n");
  const Eigen::Isometry3d& merged_pose = shown.converged ? shown.pose : gicp.pose;
  if (!out_dir.empty() && !writeMerged(*source, *target, merged_pose, out_dir)) {
    std::printf("cannot write into %s\n", out_dir.c_str());
    return 1;
  }
  return 0;
}

} // namespace bench
} // namespace roomscan
