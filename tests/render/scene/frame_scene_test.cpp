// Tests of render/scene/frame_scene.cpp: what an animation frame shows and where (links,
// centres of mass, view, trail, reference, force arrow, caption) and storage reuse. No GL.

#include "render/scene/frame_scene.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "engine/model/kinematics.hpp"
#include "engine/sim/state_log.hpp"
#include "render/scene/frame_sequence.hpp"
#include "render/scene/palette.hpp"
#include "scene_support.hpp"

using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using namespace skelarm;
using namespace skelarm::render;
using namespace skelarm::render::test;

TEST_CASE("a frame draws each link as a capsule between its FK joints", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  const double half_pi = std::numbers::pi / 2;
  const StateLog log = make_log(arm, 0.2, [&](double) { return q2(0, half_pi); });
  RenderInput in = input_for(log);
  in.targets.push_back({Eigen::Vector2d(0.55, 1.21), 0.02, "goal", colors::purple});
  SceneOptions opt;
  const ApproxTextMetrics m;
  FrameSequence seq(in, opt, m);
  Scene scene;
  seq.build(0, scene);
  const ArmStyle style = seq.setup().style;

  std::vector<const Polyline*> links;
  for (const Polyline* p : items_of<Polyline>(scene))
    if (p->width_px == style.link_px && p->space == Space::world) links.push_back(p);
  REQUIRE(links.size() == 2);
  CHECK(links[0]->color == palette::cycle(0));
  CHECK(links[1]->color == palette::cycle(1));
  CHECK(links[0]->color != links[1]->color);
  REQUIRE(links[0]->points.size() == 2);
  CHECK_THAT(links[0]->points[0].x, WithinAbs(0.0, kFkTol));
  CHECK_THAT(links[0]->points[0].y, WithinAbs(0.0, kFkTol));
  CHECK_THAT(links[0]->points[1].x, WithinAbs(1.0, kFkTol));
  CHECK_THAT(links[0]->points[1].y, WithinAbs(0.0, kFkTol));
  CHECK_THAT(links[1]->points[1].x, WithinAbs(1.0, kFkTol));
  CHECK_THAT(links[1]->points[1].y, WithinAbs(0.8, kFkTol));

  SECTION("target ring radius is the tolerance in metres, with its label") {
    const auto rings = items_of<Ring>(scene);
    const auto ring = std::find_if(rings.begin(), rings.end(),
                                   [](const Ring* r) { return r->color == colors::purple; });
    REQUIRE(ring != rings.end());
    CHECK((*ring)->radius_world == 0.02);
    CHECK((*ring)->center == Vec2{0.55, 1.21});
    CHECK((*ring)->space == Space::world);
    bool label = false;
    for (const Text* t : items_of<Text>(scene))
      label = label || t->text == "goal";
    CHECK(label);
  }
  SECTION("joints are disks at the joint positions, no COM markers by default") {
    const auto disks = items_of<Disk>(scene);
    int at_joint2 = 0;
    for (const Disk* d : disks)
      if (std::abs(d->center.x - 1.0) < kFkTol && std::abs(d->center.y) < kFkTol) ++at_joint2;
    CHECK(at_joint2 == 1);
    Kinematics kin(arm);
    forward_kinematics(arm, kin, q2(0, half_pi));
    for (const Disk* d : disks)
      for (int i = 0; i < 2; ++i)
        CHECK_FALSE(d->center == Vec2{kin.com_pos(0, i), kin.com_pos(1, i)});
  }
  SECTION("the base sits at the origin") {
    const Vec2 o = seq.setup().view.to_pixel({0, 0});
    bool base = false;
    for (const Rect* r : items_of<Rect>(scene))
      base = base || (r->space == Space::pixel && r->min.x < o.x && r->max.x > o.x &&
                      std::abs(r->min.y - o.y) < kPixelTol);
    CHECK(base);
  }
}

TEST_CASE("show_com adds a marker at each link's FK centre of mass", "[scene]") {
  const ArmModel arm(0.1, {Link{1.0, 1.0, 0.1, {0.5, 0.1}}, Link{0.8, 0.8, 0.05, {0.3, -0.05}}});
  const StateLog log = make_log(arm, 0.1, [](double) { return q2(0.3, -0.7); });
  RenderInput in = input_for(log);
  SceneOptions opt;
  opt.show_com = true;
  FrameSequence seq(in, opt, kMetrics);
  Scene scene;
  seq.build(0, scene);
  Kinematics kin(arm);
  forward_kinematics(arm, kin, q2(0.3, -0.7));
  for (int i = 0; i < 2; ++i) {
    int black = 0, white = 0;
    for (const Disk* d : items_of<Disk>(scene)) {
      if (std::abs(d->center.x - kin.com_pos(0, i)) > kFkTol ||
          std::abs(d->center.y - kin.com_pos(1, i)) > kFkTol)
        continue;
      black += d->color == colors::black;
      white += d->color == colors::white;
    }
    INFO("link " << i);
    CHECK(black == 1);
    CHECK(white == 1);
  }
  // the base segment from the origin to joint 1
  bool base_segment = false;
  for (const Polyline* p : items_of<Polyline>(scene))
    base_segment = base_segment || (p->points.size() == 2 && p->points[0] == Vec2{0, 0} &&
                                    p->points[1] == Vec2{0.1, 0});
  CHECK(base_segment);
}

TEST_CASE("the frame view contains every pose, the reference and the targets", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  const StateLog log =
      make_log(arm, 2.0, [](double t) { return q2(-0.5 + 1.5 * t, 0.3 - 0.8 * t); });
  RenderInput in = input_for(log);
  in.reference = line_reference(log, arm);
  in.targets.push_back({Eigen::Vector2d(0.55, 1.21), 0.02, "", colors::purple});
  in.targets.push_back({Eigen::Vector2d(-1.9, 0.2), 0.05, "", colors::purple});
  SceneOptions opt;
  const ApproxTextMetrics m;
  FrameSequence seq(in, opt, m);
  const View v = seq.setup().view;
  const double margin = seq.setup().style.margin_px;
  const double top = caption_band_px(seq.setup().style, m) + margin;
  const auto inside = [&](Vec2 w) {
    const Vec2 p = v.to_pixel(w);
    return p.x >= margin - kPixelTol && p.x <= opt.width - margin + kPixelTol &&
           p.y >= top - kPixelTol && p.y <= opt.height - margin + kPixelTol;
  };
  Kinematics kin(arm);
  for (std::size_t k = 0; k < log.frames(); ++k) {
    forward_kinematics(arm, kin, log.at(log.index("q"), k));
    for (int j = 0; j <= 2; ++j)
      CHECK(inside({kin.joint_pos(0, j), kin.joint_pos(1, j)}));
  }
  for (const Eigen::Vector2d& p : in.reference)
    CHECK(inside({p.x(), p.y()}));
  for (const TargetMark& t : in.targets)
    for (const Vec2 d : {Vec2{1, 0}, Vec2{-1, 0}, Vec2{0, 1}, Vec2{0, -1}})
      CHECK(inside({t.pos.x() + d.x * t.tolerance, t.pos.y() + d.y * t.tolerance}));
  CHECK(inside({0, 0}));
  // one view for the whole run
  Scene a, b;
  seq.build(0, a);
  seq.build(40, b);
  CHECK(a.view == b.view);
}

TEST_CASE("the trail follows the log samples up to the frame time; the reference is dashed",
          "[scene]") {
  const ArmModel arm = default_two_link_arm();
  // q1 at 1 rad/s: the tip moves several pixels per frame at 30 fps
  const StateLog log = make_log(arm, 2.0, [](double t) { return q2(t, 0.4); });
  RenderInput in = input_for(log);
  in.reference = line_reference(log, arm);
  SceneOptions opt;
  FrameSequence seq(in, opt, kMetrics);
  Scene scene;
  const auto trail_of = [](const Scene& sc) -> const Polyline* {
    const Polyline* trail = nullptr;
    for (const Polyline* p : items_of<Polyline>(sc))
      if (p->color == palette::path && p->space == Space::world) trail = p;
    return trail;
  };
  for (std::size_t j = 0; j < 20; ++j) {
    seq.build(j, scene);
    const Polyline* trail = trail_of(scene);
    INFO("frame " << j);
    if (j == 0) {
      CHECK(trail == nullptr);  // a single point draws no line
      continue;
    }
    REQUIRE(trail != nullptr);
    // many more points than frames: the log's samples, thinned to half a pixel
    CHECK(trail->points.size() > 4 * (j + 1));
    // it starts at the first logged endpoint
    const Eigen::Vector2d p0 = endpoint_position(arm, q2(0.0, 0.4));
    CHECK_THAT(trail->points.front().x, WithinAbs(p0.x(), kFkTol));
  }
  SECTION("at 2 fps the trail is still the smooth arc of the log") {
    // The tip moves on a circle. Between frames 0.5 rad apart a chord misses the arc by ~7 px
    // at its middle; the trail from the log's samples stays on it within 0.05 px.
    SceneOptions slow;
    slow.fps = 2.0;
    FrameSequence seq2(in, slow, kMetrics);
    const double radius = endpoint_position(arm, q2(0.0, 0.4)).norm();
    const double px = seq2.setup().view.scale;
    Scene sc;
    for (std::size_t j = 1; j < seq2.times().size(); ++j) {
      seq2.build(j, sc);
      const Polyline* trail = trail_of(sc);
      REQUIRE(trail != nullptr);
      CHECK(trail->points.size() > 10 * j);
      for (std::size_t k = 0; k + 1 < trail->points.size(); ++k) {
        const Vec2 a = trail->points[k], b = trail->points[k + 1];
        CHECK(std::abs(std::hypot(a.x, a.y) - radius) * px < 1e-6);
        CHECK(std::abs(std::hypot((a.x + b.x) / 2, (a.y + b.y) / 2) - radius) * px < 0.05);
      }
    }
  }
  const std::vector<double>& ft = seq.times();
  // the newest trail point is the current endpoint
  for (const Polyline* p : items_of<Polyline>(scene))
    if (p->color == palette::path && p->space == Space::world) {
      const Eigen::Vector2d tip = endpoint_position(arm, q2(ft[19], 0.4));
      CHECK_THAT(p->points.back().x, WithinAbs(tip.x(), kFkTol));
      CHECK_THAT(p->points.back().y, WithinAbs(tip.y(), kFkTol));
    }
  // building out of order rebuilds the same trail
  Scene again;
  seq.build(19, again);
  CHECK(again.items == scene.items);

  const auto lines = items_of<Polyline>(scene);
  const auto ref = std::find_if(lines.begin(), lines.end(), [](const Polyline* p) {
    return p->color == palette::reference && p->dash_px > 0;
  });
  REQUIRE(ref != lines.end());
  CHECK((*ref)->gap_px > 0);
  CHECK((*ref)->points.front() == Vec2{in.reference.front().x(), in.reference.front().y()});
  CHECK((*ref)->points.back() == Vec2{0.55, 1.21});

  SECTION("trail off") {
    opt.trail = false;
    FrameSequence quiet(in, opt, kMetrics);
    quiet.build(10, scene);
    for (const Polyline* p : items_of<Polyline>(scene))
      CHECK_FALSE(p->color == palette::path);
  }
}

TEST_CASE("the disturbance arrow appears only under a force and points along it", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  const Eigen::Vector2d force(3.0, -4.0);
  const StateLog log = make_log(
      arm, 2.0, [](double t) { return q2(0.5 + 0.1 * t, 0.7); },
      // on from 0.99 s to 1.49 s of log time: the frames at 1.0 … 1.467 s (30 fps) hold it,
      // whichever side of 1.0 the accumulated log time of frame 500 falls
      [&](double t) { return t >= 0.99 && t < 1.49 ? force : Eigen::Vector2d::Zero(); });
  RenderInput in = input_for(log);
  SceneOptions opt;
  FrameSequence seq(in, opt, kMetrics);
  Scene scene;
  for (std::size_t j = 0; j < seq.times().size(); ++j) {
    seq.build(j, scene);
    const double t = seq.times()[j];
    const auto arrows = items_of<Arrow>(scene);
    INFO("t = " << t);
    if (t < 0.99 || t >= 1.49) {
      CHECK(arrows.empty());
      continue;
    }
    REQUIRE(arrows.size() == 1);
    const Eigen::Vector2d tip = endpoint_position(arm, seq.q());
    CHECK_THAT(arrows[0]->from.x, WithinAbs(tip.x(), kFkTol));
    CHECK_THAT(arrows[0]->from.y, WithinAbs(tip.y(), kFkTol));
    const Eigen::Vector2d d(arrows[0]->to.x - arrows[0]->from.x,
                            arrows[0]->to.y - arrows[0]->from.y);
    CHECK(d.dot(force) > 0.0);
    CHECK_THAT(d.x() * force.y() - d.y() * force.x(), WithinAbs(0.0, 1e-12));
    // the largest force is drawn force_px long
    CHECK_THAT(d.norm() * seq.setup().view.scale, WithinAbs(seq.setup().style.force_px, 1e-9));
  }
}

TEST_CASE("the caption shows time, controller and endpoint error", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  const StateLog log = make_log(arm, 2.0, [](double t) { return q2(0.6 + 0.05 * t, 1.0); });
  RenderInput in = input_for(log);
  in.reference = line_reference(log, arm);
  SceneOptions opt;
  FrameSequence seq(in, opt, kMetrics);
  Scene scene;
  seq.build(45, scene);  // t = 1.5 s at 30 fps
  const double t = seq.times()[45];
  CHECK_THAT(t, WithinAbs(1.5, 1e-12));
  // error computed here from the definitions: |FK(q(t)) − p_r(t)|
  const Eigen::Vector2d p = endpoint_position(arm, q2(0.6 + 0.05 * t, 1.0));
  const Eigen::Vector2d p0 = endpoint_position(arm, q2(0.6, 1.0));
  const Eigen::Vector2d pr = p0 + (t / log.time().back()) * (Eigen::Vector2d(0.55, 1.21) - p0);
  char want[64];
  std::snprintf(want, sizeof want, "endpoint error %.3f mm", (p - pr).norm() * 1e3);
  std::string caption;
  for (const Text* x : items_of<Text>(scene))
    if (x->text.rfind("t = ", 0) == 0) caption = x->text;
  CHECK_THAT(caption, Contains("t = 1.500 s") && Contains("computed_torque") && Contains(want));
  CHECK(frame_caption(1.2345, "mpc", 0.00123) == "t = 1.234 s   mpc   endpoint error 1.230 mm");
  CHECK(frame_caption(0.0, "pd", 2.5) == "t = 0.000 s   pd   endpoint error 2.500 m");
  CHECK(frame_caption(0.0, "pd", std::nullopt) == "t = 0.000 s   pd");

  SECTION("without a reference the error is the distance to the target") {
    in.reference.clear();
    in.targets.push_back({Eigen::Vector2d(0.55, 1.21), 0.02, "", colors::purple});
    FrameSequence s2(in, opt, kMetrics);
    s2.build(45, scene);
    REQUIRE(s2.error());
    CHECK_THAT(*s2.error(), WithinAbs((p - Eigen::Vector2d(0.55, 1.21)).norm(), kFkTol));
  }
}

TEST_CASE("steady-state frames reuse the scene's storage", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  const StateLog log = make_log(arm, 2.0, [](double t) { return q2(t, 0.4); });
  RenderInput in = input_for(log);
  in.reference = line_reference(log, arm);
  FrameSequence seq(in, SceneOptions{}, kMetrics);
  Scene scene;
  seq.build(0, scene);
  seq.build(1, scene);
  const Polyline* ref = std::get_if<Polyline>(&scene.items[0]);
  REQUIRE(ref != nullptr);
  const Vec2* data = ref->points.data();
  seq.build(2, scene);
  CHECK(std::get_if<Polyline>(&scene.items[0])->points.data() == data);
}

namespace {

// Distance (px) from point p to segment a–b.
double distance_to_segment(Vec2 p, Vec2 a, Vec2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  const double u =
      len2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(p.x - (a.x + u * dx), p.y - (a.y + u * dy));
}

// Whether the pixel box comes within `clearance` px of segment a–b: the segment's distance to
// the box is the least over a fine grid of the box's points (0.25 px).
bool box_near_segment(const LabelBox& box, Vec2 a, Vec2 b, double clearance) {
  for (double x = box.min.x; x <= box.max.x; x += 0.25)
    for (double y = box.min.y; y <= box.max.y; y += 0.25)
      if (distance_to_segment({x, y}, a, b) < clearance) return true;
  return false;
}

}  // namespace

TEST_CASE("the disturbance label stays off the links", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  // The arm bent up, the force pointing from the tip back along link 2 towards the elbow: the
  // place beyond the arrow's end lies on that link.
  const Eigen::VectorXd q = q2(0.3, 1.2);
  Kinematics kin(arm);
  forward_kinematics(arm, kin, q);
  const Eigen::Vector2d along = (kin.joint_pos.col(1) - kin.joint_pos.col(2)).normalized();
  const StateLog log = make_log(
      arm, 0.5, [&](double) { return q; }, [&](double) { return Eigen::Vector2d(5.0 * along); });
  RenderInput in = input_for(log);
  SceneOptions opt;
  FrameSequence seq(in, opt, kMetrics);
  Scene scene;
  seq.build(3, scene);
  const FrameSetup& setup = seq.setup();
  const double size = 0.9 * setup.style.font_px;
  const double clearance = setup.style.link_px / 2;
  const auto links_near = [&](const LabelBox& box) {
    for (int j = 0; j < arm.dof(); ++j)
      if (box_near_segment(box, setup.view.to_pixel(to_vec2(kin.joint_pos.col(j))),
                           setup.view.to_pixel(to_vec2(kin.joint_pos.col(j + 1))), clearance))
        return true;
    return false;
  };
  const Text* label = nullptr;
  for (const Text* t : items_of<Text>(scene))
    if (t->color == palette::force) label = t;
  REQUIRE(label != nullptr);
  CHECK(label->text == "5.00 N");
  const double w = kMetrics.width(label->text, size), h = kMetrics.line_height(size);
  const LabelBox box = label_box({label->anchor, label->halign, label->valign}, w, h);
  CHECK_FALSE(links_near(box));
  // the naive place, beyond the arrow's end along the arrow, does touch link 2
  const auto arrows = items_of<Arrow>(scene);
  REQUIRE(arrows.size() == 1);
  const Vec2 end = setup.view.to_pixel(arrows[0]->to);
  const Vec2 tip = setup.view.to_pixel(arrows[0]->from);
  const double len = std::hypot(end.x - tip.x, end.y - tip.y);
  const Vec2 d{(end.x - tip.x) / len, (end.y - tip.y) / len};
  const double gap = setup.style.force_label_gap_px;
  const LabelBox naive = label_box(label_towards({end.x + gap * d.x, end.y + gap * d.y}, d), w, h);
  CHECK(links_near(naive));
  // and the label is still beside the arrow's end
  CHECK(std::hypot((box.min.x + box.max.x) / 2 - end.x, (box.min.y + box.max.y) / 2 - end.y) <
        gap + w + h);
}
