#include "engine/model/cholesky.hpp"

#include <cassert>
#include <cmath>

namespace skelarm {

bool cholesky_factor(const Eigen::MatrixXd& matrix, Eigen::MatrixXd& factor) {
  const Eigen::Index n = matrix.rows();
  assert(matrix.cols() == n && factor.rows() == n && factor.cols() == n);
  const Eigen::MatrixXd& H = matrix;
  Eigen::MatrixXd& L = factor;
  for (Eigen::Index j = 0; j < n; ++j) {
    // L_jj = sqrt(H_jj − Σ_k<j L_jk²)
    double d = H(j, j);
    for (Eigen::Index k = 0; k < j; ++k)
      d -= L(j, k) * L(j, k);
    // Not positive (or NaN): H is singular or indefinite, as Eigen's LLT reports it.
    if (!(d > 0)) return false;
    const double ljj = std::sqrt(d);
    L(j, j) = ljj;
    // L_ij = (H_ij − Σ_k<j L_ik L_jk) / L_jj
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double v = H(i, j);
      for (Eigen::Index k = 0; k < j; ++k)
        v -= L(i, k) * L(j, k);
      L(i, j) = v / ljj;
    }
  }
  return true;
}

void cholesky_solve_in_place(const Eigen::MatrixXd& factor, Eigen::Ref<Eigen::VectorXd> x) {
  const Eigen::MatrixXd& L = factor;
  const Eigen::Index n = L.rows();
  assert(x.size() == n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double v = x[i];
    for (Eigen::Index k = 0; k < i; ++k)
      v -= L(i, k) * x[k];
    x[i] = v / L(i, i);
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    double v = x[i];
    for (Eigen::Index k = i + 1; k < n; ++k)
      v -= L(k, i) * x[k];
    x[i] = v / L(i, i);
  }
}

void cholesky_solve_columns_in_place(const Eigen::MatrixXd& factor, Eigen::Ref<Eigen::MatrixXd> x) {
  for (Eigen::Index c = 0; c < x.cols(); ++c)
    cholesky_solve_in_place(factor, x.col(c));
}

}  // namespace skelarm
