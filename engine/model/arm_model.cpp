#include "engine/model/arm_model.hpp"
#include "engine/base/text.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace skelarm {
namespace {

void require(bool ok, int link, const char* what, double value, const char* expected) {
  if (ok) return;
  throw std::invalid_argument("link " + std::to_string(link + 1) + ": " + what + " must be " +
                              expected + ", got " + format_number(value));
}

}  // namespace

ArmModel::ArmModel(double base_length, std::vector<Link> links, const Eigen::Vector2d& gravity)
    : base_length_(base_length), links_(std::move(links)), gravity_(gravity) {
  if (links_.empty()) throw std::invalid_argument("arm: at least one link is required, got 0");
  if (!std::isfinite(base_length_))
    throw std::invalid_argument("arm: base_length must be finite, got " +
                                format_number(base_length_));
  if (!gravity_.allFinite()) throw std::invalid_argument("arm: gravity must be finite");
  q_min_.resize(dof());
  q_max_.resize(dof());
  for (int i = 0; i < dof(); ++i) {
    const Link& l = links_[static_cast<std::size_t>(i)];
    require(std::isfinite(l.length) && l.length > 0, i, "length", l.length, "> 0");
    require(std::isfinite(l.mass) && l.mass >= 0, i, "mass", l.mass, ">= 0");
    require(std::isfinite(l.inertia) && l.inertia >= 0, i, "inertia", l.inertia, ">= 0");
    if (!l.com.allFinite())
      throw std::invalid_argument("link " + std::to_string(i + 1) + ": com must be finite, got [" +
                                  format_number(l.com.x()) + ", " + format_number(l.com.y()) + "]");
    require(!std::isnan(l.q_min), i, "q_min", l.q_min, "a number");
    require(!std::isnan(l.q_max), i, "q_max", l.q_max, "a number");
    if (!(l.q_min <= l.q_max))
      throw std::invalid_argument("link " + std::to_string(i + 1) +
                                  ": limits must satisfy min <= max, got [" +
                                  format_number(l.q_min) + ", " + format_number(l.q_max) + "]");
    q_min_[i] = l.q_min;
    q_max_[i] = l.q_max;
  }
}

double ArmModel::reach() const {
  double r = 0;
  for (const Link& l : links_)
    r += l.length;
  return r;
}

ArmModel ArmModel::with_gravity(const Eigen::Vector2d& gravity) const {
  return ArmModel(base_length_, links_, gravity);
}

ArmModel ArmModel::scaled(double mass_scale, double inertia_scale) const {
  if (!(mass_scale >= 0) || !(inertia_scale >= 0) || !std::isfinite(mass_scale) ||
      !std::isfinite(inertia_scale))
    throw std::invalid_argument("arm: mass_scale and inertia_scale must be finite and >= 0, got " +
                                format_number(mass_scale) + " and " + format_number(inertia_scale));
  std::vector<Link> links = links_;
  for (Link& l : links) {
    l.mass *= mass_scale;
    l.inertia *= inertia_scale;
  }
  return ArmModel(base_length_, std::move(links), gravity_);
}

bool ArmModel::operator==(const ArmModel& other) const {
  return base_length_ == other.base_length_ && links_ == other.links_ && gravity_ == other.gravity_;
}

std::string to_string(const ArmModel& model) {
  std::ostringstream os;
  os.precision(17);
  os << "ArmModel{base_length=" << model.base_length() << ", gravity=[" << model.gravity().x()
     << ", " << model.gravity().y() << "], links=[";
  for (int i = 0; i < model.dof(); ++i) {
    const Link& l = model.link(i);
    os << (i ? ", " : "") << "{length=" << l.length << ", mass=" << l.mass
       << ", inertia=" << l.inertia << ", com=[" << l.com.x() << ", " << l.com.y() << "], limits=["
       << l.q_min << ", " << l.q_max << "]}";
  }
  os << "]}";
  return os.str();
}

ArmModel default_two_link_arm() {
  return ArmModel(0.0, {Link{.length = 1.0, .mass = 1.0, .inertia = 0.1, .com = {0.5, 0.0}},
                        Link{.length = 0.8, .mass = 0.8, .inertia = 0.05, .com = {0.4, 0.0}}});
}

void check_size(const char* what, Eigen::Index got, int expected) {
  if (got == expected) return;
  throw std::invalid_argument(std::string(what) + " has " + std::to_string(got) +
                              " values but the arm has " + std::to_string(expected) + " joints");
}

}  // namespace skelarm
