#include "evaluation/clustering.h"

#include <Eigen/SVD>
#include <algorithm>
#include <limits>
#include <set>

#include "core/error.h"

namespace svr {

std::vector<double> silhouette_samples(const Eigen::MatrixXd& points, const std::vector<int>& labels) {
  const Eigen::Index n = points.rows();
  if (labels.size() != size_t(n)) throw InputError("silhouette: one label per point is needed");
  const std::set<int> distinct(labels.begin(), labels.end());
  if (distinct.size() < 2 || distinct.size() >= size_t(n))
    throw InputError("silhouette: needs from 2 to " + std::to_string(n - 1) + " labels for " + std::to_string(n) +
                     " points, got " + std::to_string(distinct.size()));
  const std::vector<int> names(distinct.begin(), distinct.end());
  std::vector<double> out(size_t(n), 0.0);
  for (Eigen::Index i = 0; i < n; ++i) {
    std::vector<double> sums(names.size(), 0.0), counts(names.size(), 0.0);
    for (Eigen::Index j = 0; j < n; ++j) {
      if (j == i) continue;
      const size_t k = size_t(std::lower_bound(names.begin(), names.end(), labels[size_t(j)]) - names.begin());
      sums[k] += (points.row(i) - points.row(j)).norm();
      counts[k] += 1;
    }
    const size_t own = size_t(std::lower_bound(names.begin(), names.end(), labels[size_t(i)]) - names.begin());
    if (counts[own] == 0) continue;  // alone in its label: 0
    const double a = sums[own] / counts[own];
    double b = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < names.size(); ++k)
      if (k != own && counts[k] > 0) b = std::min(b, sums[k] / counts[k]);
    const double larger = std::max(a, b);
    out[size_t(i)] = larger > 0 ? (b - a) / larger : 0.0;
  }
  return out;
}

double silhouette_score(const Eigen::MatrixXd& points, const std::vector<int>& labels) {
  const std::vector<double> samples = silhouette_samples(points, labels);
  double sum = 0;
  for (double s : samples) sum += s;
  return sum / double(samples.size());
}

Eigen::MatrixXd principal_components(const Eigen::MatrixXd& points, int components) {
  if (points.rows() < 1 || components < 1 || components > points.cols())
    throw InputError("principal components: need points and 1 to " + std::to_string(points.cols()) + " components");
  const Eigen::MatrixXd centred = points.rowwise() - points.colwise().mean();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeThinV);
  Eigen::MatrixXd axes = svd.matrixV().leftCols(std::min<Eigen::Index>(components, svd.matrixV().cols()));
  for (Eigen::Index c = 0; c < axes.cols(); ++c) {
    Eigen::Index largest = 0;
    axes.col(c).cwiseAbs().maxCoeff(&largest);
    if (axes(largest, c) < 0) axes.col(c) *= -1;
  }
  Eigen::MatrixXd projected = Eigen::MatrixXd::Zero(points.rows(), components);
  projected.leftCols(axes.cols()) = centred * axes;
  return projected;
}

}  // namespace svr
