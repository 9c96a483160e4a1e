#include "evaluation/clustering.h"

#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace svr {
namespace {

// Points, labels and scikit-learn's answers, from tests/fixtures/golden/make_clustering_golden.py.
nlohmann::json golden() {
  std::ifstream in(std::string(SVR_TEST_FIXTURES_DIR) + "/golden/clustering.json");
  return nlohmann::json::parse(in);
}

Eigen::MatrixXd matrix(const nlohmann::json& rows) {
  Eigen::MatrixXd m(rows.size(), rows[0].size());
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t j = 0; j < rows[i].size(); ++j) m(long(i), long(j)) = rows[i][j];
  return m;
}

TEST(Silhouette, AgreesWithScikitLearn) {
  const nlohmann::json cases = golden()["cases"];
  ASSERT_EQ(cases.size(), 3u);
  for (const auto& c : cases) {
    const Eigen::MatrixXd points = matrix(c["points"]);
    const std::vector<int> labels = c["labels"];
    const std::vector<double> samples = silhouette_samples(points, labels);
    ASSERT_EQ(samples.size(), labels.size());
    for (size_t i = 0; i < samples.size(); ++i)
      EXPECT_NEAR(samples[i], c["silhouette_samples"][i].get<double>(), 1e-12) << "point " << i;
    EXPECT_NEAR(silhouette_score(points, labels), c["silhouette_score"].get<double>(), 1e-12);
  }
}

TEST(Silhouette, IsOneForPointsOnTheirLabelsCentresAndRefusesOneLabel) {
  Eigen::MatrixXd points(4, 2);
  points << 0, 0, 0, 0, 5, 5, 5, 5;
  EXPECT_DOUBLE_EQ(silhouette_score(points, {1, 1, 2, 2}), 1.0);
  EXPECT_THROW(silhouette_score(points, {1, 1, 1, 1}), InputError);
  EXPECT_THROW(silhouette_score(points, {1, 2, 3, 4}), InputError);
  EXPECT_THROW(silhouette_score(points, {1, 2}), InputError);
}

TEST(PrincipalComponents, AgreesWithScikitLearnUpToTheSignConvention) {
  for (const auto& c : golden()["cases"]) {
    const Eigen::MatrixXd expected = matrix(c["pca"]);
    const Eigen::MatrixXd projected = principal_components(matrix(c["points"]), 2);
    ASSERT_EQ(projected.rows(), expected.rows());
    EXPECT_LT((projected - expected).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(PrincipalComponents, PointsOnALineHaveNoSecondComponent) {
  Eigen::MatrixXd points(5, 3);
  for (int i = 0; i < 5; ++i) points.row(i) << 1 + 2 * i, 3 - i, 0.5 * i;
  const Eigen::MatrixXd projected = principal_components(points, 2);
  EXPECT_LT(projected.col(1).cwiseAbs().maxCoeff(), 1e-12);
  const double step = std::sqrt(4 + 1 + 0.25);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(std::abs(projected(i, 0)), std::abs((i - 2) * step), 1e-12);
}

}  // namespace
}  // namespace svr
