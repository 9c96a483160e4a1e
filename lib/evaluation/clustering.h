// How well labelled points separate: the silhouette coefficient (Rousseeuw 1987), and a
// 2-D principal-component projection to look at them. Points are rows.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace svr {

// Per point i with label l: a = mean Euclidean distance to the other points of l, b = the
// smallest mean distance to the points of another label, s = (b - a) / max(a, b); s = 0 for
// a point alone in its label (scikit-learn's convention). Needs at least two labels
// present and fewer distinct labels than points (InputError otherwise).
std::vector<double> silhouette_samples(const Eigen::MatrixXd& points, const std::vector<int>& labels);
// The mean of silhouette_samples: from -1 to 1, higher is better separated.
double silhouette_score(const Eigen::MatrixXd& points, const std::vector<int>& labels);

// The points centred and projected on their first `components` principal axes (rows x
// components), each axis's sign fixed so that its largest loading is positive.
Eigen::MatrixXd principal_components(const Eigen::MatrixXd& points, int components);

}  // namespace svr
