// Tests of engine/arm_model.cpp: validation (and its messages), derived models, printing.

#include "engine/model/arm_model.hpp"

#include <catch2/catch.hpp>
#include <limits>
#include <stdexcept>
#include <vector>

using Catch::Matchers::Message;
using Catch::Matchers::WithinAbs;
using skelarm::ArmModel;
using skelarm::Link;

namespace {

// Sums of a few link lengths: exact up to one rounding per addition.
constexpr double kSumTol = 1e-15;

std::vector<Link> two_links() {
  Link a;
  a.length = 1.0;
  a.mass = 2.0;
  a.inertia = 0.1;
  a.com = {0.5, 0.01};
  a.q_min = -1.0;
  a.q_max = 1.5;
  Link b;
  b.length = 0.75;
  b.mass = 0.5;
  b.inertia = 0.02;
  b.com = {0.3, 0.0};
  return {a, b};
}

}  // namespace

TEST_CASE("ArmModel keeps the links, limits and gravity it was built with", "[arm_model]") {
  const ArmModel arm(0.25, two_links(), Eigen::Vector2d(0.0, -9.81));
  REQUIRE(arm.dof() == 2);
  REQUIRE(arm.base_length() == 0.25);
  REQUIRE(arm.links() == two_links());
  REQUIRE(arm.link(1) == two_links()[1]);
  REQUIRE(arm.gravity() == Eigen::Vector2d(0.0, -9.81));
  REQUIRE(arm.q_min() == Eigen::Vector2d(-1.0, -std::numbers::pi));
  REQUIRE(arm.q_max() == Eigen::Vector2d(1.5, std::numbers::pi));
  REQUIRE_THAT(arm.reach(), WithinAbs(1.75, kSumTol));
}

TEST_CASE("ArmModel gravity defaults to zero (horizontal plane)", "[arm_model]") {
  const ArmModel arm(0.0, two_links());
  REQUIRE(arm.gravity() == Eigen::Vector2d::Zero());
}

TEST_CASE("ArmModel::with_gravity changes gravity only", "[arm_model]") {
  const ArmModel flat(0.1, two_links());
  const ArmModel down = flat.with_gravity({0.0, -9.81});
  REQUIRE(down.gravity() == Eigen::Vector2d(0.0, -9.81));
  REQUIRE(down.links() == flat.links());
  REQUIRE(down.base_length() == flat.base_length());
  REQUIRE_FALSE(down == flat);
  REQUIRE(down.with_gravity(Eigen::Vector2d::Zero()) == flat);
}

TEST_CASE("ArmModel::scaled scales every mass and inertia", "[arm_model]") {
  const ArmModel arm(0.0, two_links());
  const ArmModel heavy = arm.scaled(2.0, 0.5);
  for (int i = 0; i < arm.dof(); ++i) {
    // Multiplication by 2 and 0.5 is exact in binary floating point.
    REQUIRE(heavy.link(i).mass == 2.0 * arm.link(i).mass);
    REQUIRE(heavy.link(i).inertia == 0.5 * arm.link(i).inertia);
    REQUIRE(heavy.link(i).length == arm.link(i).length);
    REQUIRE(heavy.link(i).com == arm.link(i).com);
  }
  REQUIRE(arm.scaled(1.0, 1.0) == arm);
  REQUIRE_THROWS_MATCHES(
      arm.scaled(-1.0, 1.0), std::invalid_argument,
      Message("arm: mass_scale and inertia_scale must be finite and >= 0, got -1 and 1"));
  REQUIRE_THROWS_AS(arm.scaled(1.0, std::numeric_limits<double>::quiet_NaN()),
                    std::invalid_argument);
}

TEST_CASE("ArmModel validation names the link, the parameter and the value", "[arm_model]") {
  std::vector<Link> links = two_links();
  SECTION("length <= 0") {
    links[1].length = 0.0;
    REQUIRE_THROWS_MATCHES(ArmModel(0.0, links), std::invalid_argument,
                           Message("link 2: length must be > 0, got 0"));
    links[1].length = -0.5;
    REQUIRE_THROWS_MATCHES(ArmModel(0.0, links), std::invalid_argument,
                           Message("link 2: length must be > 0, got -0.5"));
  }
  SECTION("mass < 0") {
    links[0].mass = -1.25;
    REQUIRE_THROWS_MATCHES(ArmModel(0.0, links), std::invalid_argument,
                           Message("link 1: mass must be >= 0, got -1.25"));
  }
  SECTION("inertia < 0") {
    links[1].inertia = -0.001;
    REQUIRE_THROWS_MATCHES(ArmModel(0.0, links), std::invalid_argument,
                           Message("link 2: inertia must be >= 0, got -0.001"));
  }
  SECTION("min > max") {
    links[0].q_min = 1.0;
    links[0].q_max = -0.5;
    REQUIRE_THROWS_MATCHES(ArmModel(0.0, links), std::invalid_argument,
                           Message("link 1: limits must satisfy min <= max, got [1, -0.5]"));
  }
  SECTION("no links") {
    REQUIRE_THROWS_MATCHES(ArmModel(0.0, {}), std::invalid_argument,
                           Message("arm: at least one link is required, got 0"));
  }
  SECTION("non-finite values") {
    REQUIRE_THROWS_AS(ArmModel(std::numeric_limits<double>::infinity(), links),
                      std::invalid_argument);
    REQUIRE_THROWS_AS(ArmModel(0.0, links, {0.0, std::numeric_limits<double>::quiet_NaN()}),
                      std::invalid_argument);
    links[1].com.y() = std::numeric_limits<double>::infinity();
    REQUIRE_THROWS_MATCHES(ArmModel(0.0, links), std::invalid_argument,
                           Message("link 2: com must be finite, got [0.3, inf]"));
    links[1].com.y() = 0.0;
    links[0].mass = std::numeric_limits<double>::quiet_NaN();
    REQUIRE_THROWS_MATCHES(ArmModel(0.0, links), std::invalid_argument,
                           Message("link 1: mass must be >= 0, got nan"));
  }
  SECTION("zero mass and inertia and equal limits are valid") {
    links[1].mass = 0.0;
    links[1].inertia = 0.0;
    links[1].q_min = links[1].q_max = 0.3;
    REQUIRE_NOTHROW(ArmModel(0.0, links));
  }
}

TEST_CASE("to_string prints every parameter at full precision", "[arm_model]") {
  std::vector<Link> links = two_links();
  links[0].length = 0.1;  // not exactly representable: needs 17 significant digits
  const ArmModel arm(0.0, {links[0]});
  REQUIRE(skelarm::to_string(arm) ==
          "ArmModel{base_length=0, gravity=[0, 0], links=[{length=0.10000000000000001, mass=2, "
          "inertia=0.10000000000000001, com=[0.5, 0.01], limits=[-1, 1.5]}]}");
}

TEST_CASE("default_two_link_arm is the reference simple_robot", "[arm_model]") {
  const ArmModel arm = skelarm::default_two_link_arm();
  REQUIRE(arm.dof() == 2);
  REQUIRE(arm.base_length() == 0.0);
  REQUIRE(arm.link(0) == Link{1.0, 1.0, 0.1, {0.5, 0.0}});
  REQUIRE(arm.link(1) == Link{0.8, 0.8, 0.05, {0.4, 0.0}});
  REQUIRE(arm.gravity() == Eigen::Vector2d::Zero());
}

TEST_CASE("check_size names what, the count and the joints", "[arm_model]") {
  REQUIRE_NOTHROW(skelarm::check_size("q", 2, 2));
  REQUIRE_THROWS_MATCHES(skelarm::check_size("kp", 3, 2), std::invalid_argument,
                         Message("kp has 3 values but the arm has 2 joints"));
}
