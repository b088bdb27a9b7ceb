#include "engine/io/robot_file.hpp"

#include <stdexcept>
#include <utility>

#include "engine/io/detail/robot_reader.hpp"

namespace skelarm::io {
namespace detail {
namespace {

using Rule = NumberRule;

/// ArmModel's messages start with "link N: "; the location already says which link.
std::string without_link_prefix(const std::string& message) {
  if (message.rfind("link ", 0) == 0) {
    const auto colon = message.find(": ");
    if (colon != std::string::npos) return message.substr(colon + 2);
  }
  return message;
}

std::string pair_text(double a, double b) {
  std::string out = "[";
  out += format_number(a);
  out += ", ";
  out += format_number(b);
  return out += ']';
}

/// One [[skeleton.link]] table, in file units. Does not finish().
LinkSpec read_link(TableReader& t) {
  LinkSpec link;
  link.length = t.number("length", Rule::positive());
  link.mass = t.number("mass", Rule::non_negative());
  link.inertia = t.number("inertia", Rule::non_negative());

  // com = [x, y], or rgx / rgy (each defaulting to 0) — not both forms.
  const std::optional<Eigen::Vector2d> com = t.optional_vec2("com");
  const bool has_rgx = t.has("rgx"), has_rgy = t.has("rgy");
  if (com && (has_rgx || has_rgy))
    t.fail(has_rgx ? "rgx" : "rgy",
           "com = [x, y] and rgx/rgy are two forms of the same setting; give only one");
  link.com = com ? *com : Eigen::Vector2d(t.number_or("rgx", 0.0), t.number_or("rgy", 0.0));

  // limits = [min, max], or qmin / qmax (default -180 / 180); degrees either way.
  const std::optional<ValueReader> limits = t.optional_value("limits");
  const bool has_qmin = t.has("qmin"), has_qmax = t.has("qmax");
  if (limits && (has_qmin || has_qmax))
    t.fail(has_qmin ? "qmin" : "qmax",
           "limits = [min, max] and qmin/qmax are two forms of the same setting; give only one");
  double lo = -180.0, hi = 180.0;
  if (limits) {
    const std::vector<double> v = limits->numbers(2, Rule::any(), "[min, max]");
    lo = v[0];
    hi = v[1];
    if (!(lo <= hi)) limits->fail("expected min <= max, got " + pair_text(lo, hi));
  } else {
    lo = t.number_or("qmin", lo);
    hi = t.number_or("qmax", hi);
    if (!(lo <= hi))
      t.fail(has_qmax ? "qmax" : "qmin", "expected qmin <= qmax, got qmin = " + format_number(lo) +
                                             " and qmax = " + format_number(hi));
  }
  link.limit_min_deg = lo;
  link.limit_max_deg = hi;
  link.q0_deg = t.optional_number("q0");
  return link;
}

/// The arm of `skeleton` (radians, no gravity); throws std::invalid_argument.
ArmModel arm_of(const SkeletonSpec& skeleton) {
  Scenario s;
  s.skeleton = skeleton;
  return build_arm(s);
}

/// base_length and [[link]] of `t` (the [skeleton] table or, legacy, the root).
SkeletonSpec read_links(TableReader& t) {
  SkeletonSpec skeleton;
  skeleton.base_length = t.number_or("base_length", 0.0, Rule::non_negative());
  std::vector<TableReader> tables = t.array_of_tables("link", 1);
  for (TableReader& lt : tables) {
    LinkSpec link = read_link(lt);
    // Anything else ArmModel rejects, reported at this link.
    try {
      (void)arm_of(SkeletonSpec{0.0, {link}});
    } catch (const std::invalid_argument& e) {
      lt.fail(without_link_prefix(e.what()));
    }
    lt.finish();
    skeleton.links.push_back(std::move(link));
  }
  try {
    (void)arm_of(skeleton);
  } catch (const std::invalid_argument& e) {
    t.fail(e.what());
  }
  return skeleton;
}

}  // namespace

SkeletonSpec read_skeleton(TableReader& root) {
  const bool skeleton = root.has("skeleton");
  const bool legacy_link = root.has("link"), legacy_base = root.has("base_length");
  if (skeleton && (legacy_link || legacy_base))
    root.fail(legacy_link ? "link" : "base_length",
              "top-level base_length/[[link]] (the legacy flat layout) cannot be mixed with "
              "[skeleton]; move it into [skeleton]");
  if (skeleton) {
    TableReader t = root.table("skeleton");
    SkeletonSpec spec = read_links(t);
    t.finish();
    return spec;
  }
  if (legacy_link || legacy_base) return read_links(root);
  root.fail("skeleton",
            "missing required key; expected a [skeleton] table with [[skeleton.link]] entries "
            "(or the legacy flat layout: top-level [[link]] entries)");
}

RobotFile read_robot(TableReader& root) {
  const SkeletonSpec spec = read_skeleton(root);
  std::vector<double> q0_deg;
  for (const LinkSpec& l : spec.links)
    q0_deg.push_back(l.q0_deg.value_or(0.0));
  return RobotFile{arm_of(spec), std::move(q0_deg)};
}

}  // namespace detail

Eigen::VectorXd deg2rad(const std::vector<double>& deg) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(deg.size()));
  for (std::size_t i = 0; i < deg.size(); ++i)
    out[static_cast<Eigen::Index>(i)] = deg2rad(deg[i]);
  return out;
}

namespace {

RobotFile read_robot_only(detail::TableReader root) {
  RobotFile robot = detail::read_robot(root);
  // The other sections belong to the scenario loader, which checks them.
  root.ignore_rest();
  return robot;
}

}  // namespace

RobotFile load_robot_file(const std::filesystem::path& file) {
  return read_robot_only(detail::TableReader::load(file));
}

RobotFile parse_robot_file(std::string_view toml_text, const std::string& source_name) {
  return read_robot_only(detail::TableReader::parse(toml_text, source_name));
}

ArmModel load_robot(const std::filesystem::path& file) {
  return load_robot_file(file).arm;
}

ArmModel parse_robot(std::string_view toml_text, const std::string& source_name) {
  return parse_robot_file(toml_text, source_name).arm;
}

}  // namespace skelarm::io
