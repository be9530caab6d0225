// SPDX-License-Identifier: BSD-3-Clause
// roomscan eval: SegComp scores (Hoover et al. 1996) of a labelling against ground truth.
#include "command.h"

#include <roomscan/cloud_io.h>
#include <roomscan/exceptions.h>
#include <roomscan/segmentation/segcomp.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace roomscan::apps {

namespace {

struct EvalOptions
{
  std::string cloud;
  std::string labels;
  std::string gt;
  double tolerance = SegComp::Params{}.tolerance;
  bool json = false;
};

std::string
joinLabels(const std::vector<int>& labels)
{
  std::string s;
  for (int l : labels)
    s += (s.empty() ? "" : " ") + std::to_string(l);
  return s;
}

void
printText(const SegComp::Result& r)
{
  std::printf("segcomp (Hoover et al. 1996), tolerance %.2f\n", r.tolerance);
  std::printf("  ground-truth regions  %zu\n", r.ground_truth_regions);
  std::printf("  detected regions      %zu (+%zu don't care)\n", r.detected_regions, r.dont_care.size());
  std::printf("  correct               %zu\n", r.correct.size());
  std::printf("  over-segmented        %zu\n", r.over.size());
  for (const auto& o : r.over)
    std::printf("    gt %d -> %s\n", o.ground_truth, joinLabels(o.detected).c_str());
  std::printf("  under-segmented       %zu\n", r.under.size());
  for (const auto& u : r.under)
    std::printf("    gt %s -> %d\n", joinLabels(u.ground_truth).c_str(), u.detected);
  std::printf("  missed                %zu%s%s\n", r.missed.size(), r.missed.empty() ? "" : ": ",
              joinLabels(r.missed).c_str());
  std::printf("  noise                 %zu%s%s\n", r.noise.size(), r.noise.empty() ? "" : ": ",
              joinLabels(r.noise).c_str());
  std::printf("  precision %.4f  recall %.4f  F1 %.4f\n", r.precision, r.recall, r.f1);
  if (r.angle_pairs > 0)
    std::printf("  mean angle            %.3f deg over %zu correct pairs\n", r.mean_angle_deg, r.angle_pairs);
  else
    std::printf("  mean angle            none (no correct pair with two fitted normals)\n");
}

} // namespace

Runner
addEval(CLI::App& sub)
{
  auto o = std::make_shared<EvalOptions>();
  sub
    .add_option("cloud", o->cloud,
                "Cloud file the labels refer to (PCD, PLY or text; its x, y, z give the plane normals)")
    ->required();
  sub.add_option("--labels", o->labels, "Predicted labels: one integer per point in file order, -1 for none")
    ->required();
  sub.add_option("--gt", o->gt, "Ground-truth labels, same form; -1 marks points on no significant plane")->required();
  sub.add_option("--tolerance", o->tolerance, "Overlap tolerance T, 0.5 < T <= 1")->capture_default_str();
  sub.add_flag("--json", o->json, "Print the scores as JSON instead of a table");
  return [o] {
    SegComp::Params params;
    params.tolerance = o->tolerance;
    params.validate(); // before touching any file: a bad value is a usage error
    // The counts are checked against the cloud's header before its points are read (a large cloud takes long).
    pcl::PCLPointCloud2 header;
    loadCloudHeader(o->cloud, header);
    const std::size_t points = static_cast<std::size_t>(header.width) * header.height;
    const std::vector<int> predicted = loadLabels(o->labels);
    const std::vector<int> gt = loadLabels(o->gt);
    for (const auto& [path, labels] : {std::pair{o->labels, &predicted}, std::pair{o->gt, &gt}})
      if (labels->size() != points)
        throw DataError("'" + path + "' has " + std::to_string(labels->size()) + " labels but '" + o->cloud + "' has " +
                        std::to_string(points) + " points; need one label per point");
    pcl::PointCloud<pcl::PointXYZ> cloud;
    if (header.data.empty())
      loadXYZ(o->cloud, cloud);
    else
      blobToXYZ(header, cloud); // (a text cloud: loadCloudHeader() has read its points already)
    const SegComp::Result r = SegComp(params).compare(cloud, predicted, gt);
    if (o->json)
      std::printf("%s\n", toJson(r).dump(2).c_str());
    else
      printText(r);
    return 0;
  };
}

} // namespace roomscan::apps
