#pragma once
/// @file Task-space and joint-space references: the interfaces the controllers read, and the
/// sampled forms (linear interpolation held at the ends, as numpy.interp).

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace skelarm {

/// Endpoint reference sample p_r, ṗ_r, p̈_r (m, m/s, m/s²).
struct TaskSample {
  Eigen::Vector2d p{Eigen::Vector2d::Zero()};
  Eigen::Vector2d dp{Eigen::Vector2d::Zero()};
  Eigen::Vector2d ddp{Eigen::Vector2d::Zero()};
};

/// A task-space reference p_r(t). Implementations are immutable and thread-safe to sample.
class TaskReference {
 public:
  virtual ~TaskReference() = default;
  /// Sample at time t (s); before 0 and after the end the reference holds (implementation-defined
  /// for periodic curves, which keep moving).
  virtual TaskSample sample(double t) const = 0;
};

/// A joint-space reference q_r(t), q̇_r(t), q̈_r(t). sample() must not allocate.
class JointReference {
 public:
  virtual ~JointReference() = default;
  virtual int dof() const = 0;
  /// Write q_r, q̇_r, q̈_r at time t (s) into the given vectors of size dof().
  virtual void sample(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> dq,
                      Eigen::Ref<Eigen::VectorXd> ddq) const = 0;
};

/// Samples of a signal: times (strictly increasing) and one row per time.
struct SampledSignal {
  std::vector<double> times;
  Eigen::MatrixXd values;  ///< rows = samples, cols = components
};

/// numpy.interp per column: linear between samples, held at the first/last value outside.
/// Writes one value per column of `samples.values` into `out`. Never allocates. Throws
/// std::invalid_argument when `out` has the wrong size or the signal is empty or inconsistent.
void interpolate(const SampledSignal& samples, double t, Eigen::Ref<Eigen::VectorXd> out);

/// numpy.gradient along rows with sample spacing from `times`: second-order central differences
/// inside (non-uniform spacing formula), first-order one-sided at both ends. As numpy, equal
/// spacing uses (f_{i+1} − f_{i−1})/(2h). Throws std::invalid_argument for fewer than 2 samples,
/// a size mismatch or times that are not finite and strictly increasing.
Eigen::MatrixXd numpy_gradient(const Eigen::MatrixXd& values, const std::vector<double>& times);

/// The mean spacing of sample times (s), numpy.mean(numpy.diff(times)): the sample period of a
/// uniformly sampled recording. 0 for fewer than 2 times.
double mean_sample_spacing(const std::vector<double>& times);

/// Throws std::invalid_argument unless every time is finite and each is greater than the one
/// before ("<who>: times must increase strictly, got times[2] = 0.1 after times[1] = 0.2").
void check_sample_times(const char* who, const std::vector<double>& times);

/// Joint reference stored as samples of q, q̇, q̈, each read by linear interpolation.
class SampledJointReference final : public JointReference {
 public:
  /// Throws std::invalid_argument on mismatched sizes, fewer than one sample or times that do
  /// not increase strictly.
  SampledJointReference(std::vector<double> times, Eigen::MatrixXd q, Eigen::MatrixXd dq,
                        Eigen::MatrixXd ddq);
  /// q̇ and q̈ from q by numpy_gradient.
  static SampledJointReference from_positions(std::vector<double> times, Eigen::MatrixXd q);

  int dof() const override { return static_cast<int>(q_.values.cols()); }
  void sample(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> dq,
              Eigen::Ref<Eigen::VectorXd> ddq) const override;

  const std::vector<double>& times() const { return q_.times; }
  const Eigen::MatrixXd& q() const { return q_.values; }
  const Eigen::MatrixXd& dq() const { return dq_.values; }
  const Eigen::MatrixXd& ddq() const { return ddq_.values; }

 private:
  SampledSignal q_, dq_, ddq_;
};

/// Task reference stored as samples of p, ṗ, p̈, each read by linear interpolation.
class SampledTaskReference final : public TaskReference {
 public:
  SampledTaskReference(std::vector<double> times, Eigen::MatrixX2d p, Eigen::MatrixX2d dp,
                       Eigen::MatrixX2d ddp);
  /// ṗ and p̈ from p by numpy_gradient.
  static SampledTaskReference from_positions(std::vector<double> times, Eigen::MatrixX2d p);
  TaskSample sample(double t) const override;
  const std::vector<double>& times() const { return p_.times; }

 private:
  SampledSignal p_, dp_, ddp_;
};

}  // namespace skelarm
