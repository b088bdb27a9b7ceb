// The step loop allocates nothing: forward and inverse dynamics, the mass matrix and the
// semi-implicit Euler step run on workspaces sized beforehand, with no heap allocation at all.
//
// This executable compiles the engine sources with EIGEN_RUNTIME_NO_MALLOC, and the tests wrap
// the calls in Eigen::internal::set_is_malloc_allowed(false) as Eigen intends. Be aware that
// Eigen's check is an eigen_assert: in a build with NDEBUG (Release) it compiles to nothing, so
// on its own it proves nothing there. The real evidence is the counting allocator below, which
// replaces malloc and friends for this whole executable (glibc only, not under ASan) and counts
// every heap allocation — Eigen's, the standard library's, operator new's — and separately those
// made while Eigen's flag forbids them. The first test shows that the counter sees allocations,
// including those made on Eigen's own allocation path.

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <catch2/catch.hpp>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "engine/control/reaching_controllers.hpp"
#include "engine/control/reference_shaping.hpp"
#include "engine/model/arm_model.hpp"
#include "engine/model/dynamics.hpp"
#include "engine/model/dynamics_derivatives.hpp"
#include "engine/model/kinematics.hpp"
#include "engine/sim/integrators.hpp"
#include "engine/sim/simulate.hpp"
#include "support/skip.hpp"

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "the no-allocation test must be built with EIGEN_RUNTIME_NO_MALLOC"
#endif

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
#define SKELARM_COUNTING_MALLOC 1
#else
#define SKELARM_COUNTING_MALLOC 0
#endif

namespace {

std::atomic<long> g_allocations{0};  // every allocation since start-up
std::atomic<long> g_forbidden{0};    // those made while Eigen's flag said no

[[maybe_unused]] void note_allocation() {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (!Eigen::internal::is_malloc_allowed()) g_forbidden.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

#if SKELARM_COUNTING_MALLOC
// glibc's own entry points, which its public malloc family forwards to.
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* ptr, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);

void* malloc(std::size_t size) noexcept {
  note_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  note_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* ptr, std::size_t size) noexcept {
  note_allocation();
  return __libc_realloc(ptr, size);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  note_allocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  note_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  note_allocation();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif

namespace skelarm::nomalloc {

bool counting_allocator_active() {
  return SKELARM_COUNTING_MALLOC != 0;
}
long allocations_so_far() {
  return g_allocations.load();
}
long forbidden_so_far() {
  return g_forbidden.load();
}

}  // namespace skelarm::nomalloc

namespace {

using skelarm::nomalloc::AllocationCounter;
using skelarm::nomalloc::keep;
using skelarm::nomalloc::NoMallocScope;

skelarm::ArmModel test_arm(int n, bool limits, const Eigen::Vector2d& gravity) {
  std::vector<skelarm::Link> links;
  for (int i = 0; i < n; ++i) {
    skelarm::Link l;
    l.length = 0.3 + 0.1 * i;
    l.mass = 1.0 + 0.2 * i;
    l.inertia = 0.01 * (i + 1);
    l.com = {0.4 * l.length, 0.01 * (i % 3)};
    if (limits) {
      l.q_min = -0.5;
      l.q_max = 0.5;
    }
    links.push_back(l);
  }
  return skelarm::ArmModel(0.05, std::move(links), gravity);
}

}  // namespace

TEST_CASE("the allocation counter sees allocations", "[nomalloc]") {
  if (!SKELARM_COUNTING_MALLOC) {
    WARN("counting allocator unavailable (not glibc, or under ASan): only Eigen's check is used");
    return;
  }
#ifdef NDEBUG
  WARN(
      "NDEBUG is defined: Eigen's own malloc assertion is compiled out; the counting allocator "
      "is what detects allocations here");
#endif
  static Eigen::VectorXd sink;  // escapes, so the allocation cannot be elided
  long plain = 0, eigen_path = 0, workspace = 0, forbidden = 0;
  {
    AllocationCounter c;
    void* p = std::malloc(64);
    keep(p);
    std::free(p);
    plain = c.allocations();
  }
  {
    AllocationCounter c;
    sink = Eigen::VectorXd::Ones(17);  // Eigen's aligned_malloc path
    eigen_path = c.allocations();
  }
  {
    AllocationCounter c;
    const skelarm::ArmModel arm = test_arm(4, false, Eigen::Vector2d::Zero());
    skelarm::StepWorkspace ws(arm);
    keep(ws);
    workspace = c.allocations();
  }
  {
    // With Eigen's flag down, an allocation that bypasses Eigen is still seen as forbidden.
    AllocationCounter c;
    Eigen::internal::set_is_malloc_allowed(false);
    void* p = std::malloc(32);
    keep(p);
    Eigen::internal::set_is_malloc_allowed(true);
    std::free(p);
    forbidden = c.forbidden();
  }
  CHECK(plain == 1);
  CHECK(eigen_path >= 1);
  CHECK(workspace >= 10);  // the model's vectors and every workspace buffer
  CHECK(forbidden == 1);
}

TEST_CASE("dynamics allocate nothing once the workspace exists", "[nomalloc]") {
  for (int n : {1, 2, 4, 7}) {
    for (const Eigen::Vector2d& g : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.0, -9.81)}) {
      const skelarm::ArmModel arm = test_arm(n, false, g);
      skelarm::Workspace ws(arm);
      const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(n, -0.4, 0.7);
      const Eigen::VectorXd dq = Eigen::VectorXd::LinSpaced(n, 1.0, -0.5);
      const Eigen::VectorXd ddq = Eigen::VectorXd::LinSpaced(n, -2.0, 3.0);
      Eigen::VectorXd tau = Eigen::VectorXd::Zero(n), out = Eigen::VectorXd::Zero(n);
      Eigen::Matrix2Xd jac(2, n), jac_dot(2, n);
      const std::array<skelarm::PointForce, 2> forces{
          skelarm::endpoint_force(arm, {1.0, -2.0}),
          skelarm::PointForce{.link = 0, .point = {0.1, 0.02}, .force = {-0.5, 0.3}}};
      double energy = 0;
      bool ok = true;
      long allocations = -1;
      {
        NoMallocScope scope;
        skelarm::inverse_dynamics(arm, ws, q, dq, ddq, {}, tau);
        skelarm::inverse_dynamics(arm, ws, q, dq, ddq, forces, tau);
        skelarm::mass_matrix(arm, ws, q);
        skelarm::bias(arm, ws, q, dq);
        skelarm::bias(arm, ws, q, dq, forces);
        ok = skelarm::try_forward_dynamics(arm, ws, q, dq, tau, {}, out) && ok;
        ok = skelarm::try_forward_dynamics(arm, ws, q, dq, tau, forces, out) && ok;
        skelarm::forward_dynamics(arm, ws, q, dq, tau, forces, out);
        energy += skelarm::kinetic_energy(arm, ws, q, dq);
        energy += skelarm::kinetic_energy_rate(arm, ws, q, dq, tau);
        skelarm::forward_kinematics(arm, ws.kin, q, dq, ddq);
        skelarm::endpoint_jacobian(ws.kin, jac);
        skelarm::endpoint_jacobian_dot(ws.kin, jac_dot);
        keep(out);
        keep(jac);
        keep(jac_dot);
        keep(energy);
        allocations = scope.allocations();
      }
      INFO("n = " << n << ", gravity " << g.y());
      REQUIRE(ok);
      REQUIRE(allocations == 0);
      // The calls really computed something (the forward dynamics of ID(q̈) with the forces).
      REQUIRE(out.isApprox(ddq, 1e-9));
    }
  }
}

TEST_CASE("inverse dynamics derivatives allocate nothing", "[nomalloc]") {
  for (int n : {1, 2, 4, 7}) {
    const skelarm::ArmModel arm = test_arm(n, false, Eigen::Vector2d(0.0, -9.81));
    skelarm::DerivativeWorkspace dws(arm);
    const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(n, -0.4, 0.7);
    const Eigen::VectorXd dq = Eigen::VectorXd::LinSpaced(n, 1.0, -0.5);
    const Eigen::VectorXd ddq = Eigen::VectorXd::LinSpaced(n, -2.0, 3.0);
    Eigen::MatrixXd dtau_dq = Eigen::MatrixXd::Zero(n, n), dtau_dv = Eigen::MatrixXd::Zero(n, n);
    const std::array<skelarm::PointForce, 1> push{skelarm::endpoint_force(arm, {1.0, -2.0})};
    long allocations = -1;
    {
      NoMallocScope scope;
      skelarm::inverse_dynamics_derivatives(arm, dws, q, dq, ddq, {}, dtau_dq, dtau_dv);
      skelarm::inverse_dynamics_derivatives(arm, dws, q, dq, ddq, push, dtau_dq, dtau_dv);
      keep(dtau_dq);
      keep(dtau_dv);
      allocations = scope.allocations();
    }
    INFO("n = " << n);
    REQUIRE(allocations == 0);
    REQUIRE(dtau_dq.allFinite());
    REQUIRE(dtau_dq.cwiseAbs().maxCoeff() > 0.0);  // gravity and the push depend on q
  }
}

TEST_CASE("the semi-implicit Euler step allocates nothing", "[nomalloc]") {
  for (int n : {2, 4, 7}) {
    const skelarm::ArmModel arm = test_arm(n, true, Eigen::Vector2d(0.0, -9.81));
    skelarm::StepWorkspace ws(arm);
    skelarm::RobotState state{Eigen::VectorXd::Constant(n, 0.45),
                              Eigen::VectorXd::Constant(n, 2.0)};
    const Eigen::VectorXd tau = Eigen::VectorXd::Constant(n, 0.5);
    const std::array<skelarm::PointForce, 1> push{skelarm::endpoint_force(arm, {2.0, 1.0})};
    int failures = 0;
    long allocations = -1;
    {
      NoMallocScope scope;
      for (int k = 0; k < 50; ++k) {
        // Alternate with and without the force; the 0.45 start hits the 0.5 stops.
        const bool pushed = k % 2 == 0;
        const std::span<const skelarm::PointForce> external =
            pushed ? std::span<const skelarm::PointForce>(push)
                   : std::span<const skelarm::PointForce>();
        if (!skelarm::semi_implicit_euler_step(arm, ws, state, tau, 1e-3, true, external))
          ++failures;
        if (!skelarm::semi_implicit_euler_step(arm, ws, state, tau, 1e-3, false)) ++failures;
      }
      keep(state);
      allocations = scope.allocations();
    }
    INFO("n = " << n);
    REQUIRE(failures == 0);
    REQUIRE(allocations == 0);
    REQUIRE(state.q.allFinite());
  }
}

namespace {

/// Each endpoint (reaching) controller on `arm`, for a run of `steps` steps of dt.
std::vector<std::unique_ptr<skelarm::EndpointController>> reaching_controllers(
    const skelarm::ArmModel& arm, double dt, long steps) {
  const Eigen::Vector2d target(0.2, 0.6);
  const skelarm::ReachingTiming timing{.dt = dt, .steps = steps};
  std::vector<std::unique_ptr<skelarm::EndpointController>> out;
  out.push_back(std::make_unique<skelarm::VirtualSpringDamper>(
      arm, target, skelarm::VirtualSpringDamperSettings{.c_joint = 0.5}));
  out.push_back(std::make_unique<skelarm::TimeVaryingStiffness>(
      arm, target, skelarm::TimeVaryingStiffnessSettings{.c_joint = 0.5}));
  out.push_back(std::make_unique<skelarm::OnlineShaping>(arm, target,
                                                         skelarm::OnlineShapingSettings{}, timing));
  out.push_back(std::make_unique<skelarm::PositionDependentShaping>(
      arm, target, skelarm::PositionDependentShapingSettings{}, timing));
  out.push_back(std::make_unique<skelarm::AdaptiveShaping>(
      arm, target, skelarm::AdaptiveShapingSettings{}, timing));
  return out;
}

/// The allocations of one simulate_controlled run of `steps` steps with controller `index`.
long run_allocations(const skelarm::ArmModel& arm, std::size_t index, long steps,
                     std::string& name) {
  constexpr double dt = 0.002;
  auto controllers = reaching_controllers(arm, dt, steps);
  skelarm::EndpointController& c = *controllers[index];
  name = c.name();
  skelarm::ControlledOptions o;
  o.duration = static_cast<double>(steps) * dt;
  o.dt = dt;
  const skelarm::RobotState start{Eigen::VectorXd::Constant(arm.dof(), 0.3),
                                  Eigen::VectorXd::Zero(arm.dof())};
  AllocationCounter counter;
  const skelarm::ControlledRun run = skelarm::simulate_controlled(arm, start, c, o);
  const long allocations = counter.allocations();
  REQUIRE(run.status == skelarm::RunStatus::ok);
  REQUIRE(run.log.frames() == static_cast<std::size_t>(steps) + 1);
  keep(run);
  return allocations;
}

}  // namespace

TEST_CASE("the reaching controllers' steps allocate nothing", "[nomalloc][reaching]") {
  if (!SKELARM_COUNTING_MALLOC) {
    SKELARM_SKIP("the counting allocator needs glibc without ASan");
    return;
  }
  for (int n : {2, 4}) {
    const skelarm::ArmModel arm = test_arm(n, false, Eigen::Vector2d::Zero());
    SECTION("update and control, " + std::to_string(n) + " joints") {
      auto controllers = reaching_controllers(arm, 0.002, 1000);
      for (auto& c : controllers) {
        INFO(c->name() << ", n = " << n);
        skelarm::RobotState state{Eigen::VectorXd::Constant(n, 0.3),
                                  Eigen::VectorXd::Constant(n, 0.1)};
        Eigen::VectorXd tau = Eigen::VectorXd::Zero(n);
        c->reset(0.0, state);
        long allocations = -1;
        {
          NoMallocScope scope;
          for (int k = 0; k < 200; ++k) {
            const double t = 0.002 * k;
            c->update(t, state);
            c->control(t, state, tau);
            state.q += 1e-4 * Eigen::VectorXd::Ones(n);  // a new pose each step
          }
          keep(tau);
          allocations = scope.allocations();
        }
        CHECK(allocations == 0);
        CHECK(tau.allFinite());
        CHECK(tau.cwiseAbs().maxCoeff() > 0.0);
      }
    }
    SECTION("simulate_controlled: as many allocations for 2000 steps as for 200, " +
            std::to_string(n) + " joints") {
      for (std::size_t i = 0; i < 5; ++i) {
        std::string name;
        const long short_run = run_allocations(arm, i, 200, name);
        const long long_run = run_allocations(arm, i, 2000, name);
        INFO(name << ", n = " << n << ": " << short_run << " and " << long_run << " allocations");
        CHECK(long_run == short_run);
        CHECK(short_run > 0);  // setting up the log allocates: the counter sees it
      }
    }
  }
}
