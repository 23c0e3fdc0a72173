// internal::ransac_plane against its oracle, PCL's SACSegmentation with the same settings: the
// same inliers, point for point, on seeded random clouds (planes with noise and outliers, index
// subsets, thresholds from a millimetre to 10 cm) and on a recorded scan (skipped when
// ../shared/data is absent).
#include <gtest/gtest.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/io/pcd_io.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <cmath>
#include <random>
#include <vector>

#include "perception_test_support.hpp"
#include "segmentation_internal.hpp"

namespace sightline::perception {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

pcl::Indices sac_segmentation(const Cloud::ConstPtr& cloud, const pcl::Indices& indices,
                              double threshold, int iterations) {
  pcl::SACSegmentation<pcl::PointXYZ> sac;
  sac.setModelType(pcl::SACMODEL_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(threshold);
  sac.setMaxIterations(iterations);
  sac.setInputCloud(cloud);
  sac.setIndices(pcl::IndicesPtr(new pcl::Indices(indices)));
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coefficients;
  sac.segment(inliers, coefficients);
  return inliers.indices;
}

TEST(PlaneRansac, SameInliersAsSacSegmentationOnRandomClouds) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  std::size_t compared = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const std::size_t n = std::vector<std::size_t>{20, 300, 5000, 40000}[trial % 4];
    const float noise = std::vector<float>{0.0005f, 0.005f, 0.03f}[trial % 3];
    const double outliers = 0.1 * (trial % 7);
    Eigen::Vector3f normal(unit(rng), unit(rng), unit(rng));
    normal.normalize();
    const Eigen::Vector3f u = normal.unitOrthogonal(), v = normal.cross(u);
    Cloud::Ptr cloud(new Cloud);
    for (std::size_t i = 0; i < n; ++i) {
      Eigen::Vector3f p = 2.0f * unit(rng) * u + 2.0f * unit(rng) * v + noise * gauss(rng) * normal;
      if (unit(rng) < 2.0 * outliers - 1.0) p = Eigen::Vector3f(unit(rng), unit(rng), unit(rng));
      cloud->push_back(pcl::PointXYZ(p.x() + 1.0f, p.y(), p.z() + 2.0f));
    }
    pcl::Indices indices;  // every other point, or all of them
    for (std::size_t i = 0; i < n; i += 1 + trial % 2) indices.push_back(static_cast<int>(i));
    const double threshold = std::vector<double>{0.001, 0.012, 0.1}[(trial / 3) % 3];
    const int iterations = trial % 5 == 0 ? 1000 : 200;
    const auto expected = sac_segmentation(cloud, indices, threshold, iterations);
    EXPECT_EQ(internal::ransac_plane(cloud, indices, threshold, iterations), expected)
        << "trial " << trial << ": " << n << " points, noise " << noise << ", threshold "
        << threshold;
    compared += expected.size();
  }
  EXPECT_GT(compared, 100000u);
}

TEST(PlaneRansac, SameInliersAsSacSegmentationOnARecordedScan) {
  const auto dir = test::shared_scans_dir();
  if (!dir) GTEST_SKIP() << "../shared/data is absent";
  Cloud::Ptr cloud(new Cloud);
  ASSERT_EQ(pcl::io::loadPCDFile((*dir / "capture0003.pcd").string(), *cloud), 0);
  // The valid pixels of bands of rows: a wall, the floor, furniture, at the depth noise's 3 sigma.
  for (const auto& [first_row, rows] : {std::pair{0, 160}, {160, 160}, {320, 160}, {0, 480}}) {
    pcl::Indices band;
    for (std::size_t r = first_row; r < static_cast<std::size_t>(first_row + rows); ++r) {
      for (std::size_t c = 0; c < cloud->width; ++c) {
        const auto i = r * cloud->width + c;
        if (std::isfinite((*cloud)[i].z)) band.push_back(static_cast<int>(i));
      }
    }
    ASSERT_GT(band.size(), 10000u);
    const auto expected = sac_segmentation(cloud, band, 0.015, 200);
    EXPECT_GT(expected.size(), 1000u);
    EXPECT_EQ(internal::ransac_plane(cloud, band, 0.015, 200), expected) << "rows " << first_row;
  }
}

}  // namespace
}  // namespace sightline::perception
