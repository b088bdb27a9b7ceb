#pragma once
/// @file Task-space to joint-space reference conversion: warm-started IK per sample, and
/// resolved-rate (damped pseudoinverse) velocity integration with task-space feedback.

#include <Eigen/Core>
#include <vector>

#include "engine/model/arm_model.hpp"
#include "engine/model/ik.hpp"
#include "engine/model/kinematics.hpp"
#include "engine/plan/reference.hpp"

namespace skelarm {

/// Sample times of a converted reference (s): numpy.linspace(0, duration, round(duration /
/// sample_dt) + 1) bit for bit, i.e. t_k = k·(duration / steps) with the last one exactly
/// `duration`; round() rounds half to even like Python's. Throws std::invalid_argument unless
/// duration and sample_dt are finite and > 0 and give between 1 and 10⁷ intervals.
std::vector<double> reference_sample_times(double duration, double sample_dt);

/// How well the IK conversion went.
struct IkReferenceHealth {
  int samples{0};          ///< IK solves (one per sample time)
  int not_converged{0};    ///< solves whose status was not IkStatus::converged
  double max_residual{0};  ///< largest |p_r(t_k) − p(q_r(t_k))| (m)
  int retried{0};          ///< solves that needed more than one attempt (IkResult::attempts > 1)

  bool operator==(const IkReferenceHealth&) const = default;
};

/// A joint reference from IK together with the health of its solves.
struct IkJointReference {
  SampledJointReference reference;
  IkReferenceHealth health;
};

/// q_r(t_k) = IK(p_r(t_k); seed q_r(t_{k−1})), the first seeded from q_start (rad), at the
/// reference_sample_times(duration, sample_dt) (s); q̇_r and q̈_r by numpy_gradient. The joint
/// limits hold because IK clips to them. Throws std::invalid_argument on a q_start of the wrong
/// size, bad times (see reference_sample_times) or invalid IK options.
IkJointReference ik_joint_reference(const ArmModel& model, const TaskReference& task,
                                    const VecRef& q_start, double duration, double sample_dt,
                                    const IkOptions& options = {});

/// Resolved-rate conversion: q̇_r = Jᵀ(JJᵀ + μI₂)⁻¹(ṗ_r + k_task(p_r − p(q_r))) at each sample
/// time t_k, integrated by explicit Euler q_r(t_{k+1}) = q_r(t_k) + (t_{k+1} − t_k) q̇_r(t_k)
/// from q_r(0) = q_start (rad). The stored q̇_r is the rate law itself at each sample (so it is
/// consistent with the Euler steps); q̈_r is numpy_gradient of q̇_r. Joint limits are not
/// enforced: the result is a velocity-level reference. damping μ (m², > 0) regularises the
/// singular poses, k_task (1/s, >= 0) corrects the drift from the task path.
/// Throws std::invalid_argument on bad sizes, times or parameters.
SampledJointReference resolved_rate_joint_reference(const ArmModel& model,
                                                    const TaskReference& task,
                                                    const VecRef& q_start, double duration,
                                                    double sample_dt, double damping = 1e-3,
                                                    double k_task = 0);

}  // namespace skelarm
