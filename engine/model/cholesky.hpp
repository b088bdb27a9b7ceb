#pragma once
/// @file The one Cholesky factorisation of the engine, for the small symmetric positive
/// definite mass matrices of an arm (n <= ~10): a plain unblocked factorisation on
/// preallocated storage. For these sizes Eigen's dynamic-size LLT spends most of its time in
/// blocking and kernels sized for large matrices (it took ~60% of forward dynamics at n <= 7).

#include <Eigen/Core>

namespace skelarm {

/// H = L Lᵀ: the lower triangle of `factor` (n×n, preallocated) receives L; the strict upper
/// triangle is left as it was. Returns false when H is not positive definite (a pivot <= 0 or
/// NaN), leaving `factor` partly written. Never allocates.
bool cholesky_factor(const Eigen::MatrixXd& matrix, Eigen::MatrixXd& factor);

/// x ← H⁻¹ x in place, with L from cholesky_factor: L y = x, then Lᵀ x = y. Never allocates.
void cholesky_solve_in_place(const Eigen::MatrixXd& factor, Eigen::Ref<Eigen::VectorXd> x);

/// X ← H⁻¹ X in place, as cholesky_solve_in_place on each column.
void cholesky_solve_columns_in_place(const Eigen::MatrixXd& factor, Eigen::Ref<Eigen::MatrixXd> x);

}  // namespace skelarm
