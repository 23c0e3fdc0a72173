// The adaptive evaluator's two-sided pose-aware bounds (MotionBounds, motion_visibility.hpp).
//
// Setting: the straight joint-space motion q(tau) = (1 - tau) q_a + tau q_b, tau in [0, 1], of a
// serial chain with joints 0..n-1 from the base to the camera; joint i has the world axis a_i(tau)
// through o_i(tau) and the value v_i(tau), linear in tau, so that the integral of |v_i'| is
// delta_i = |v_i(1) - v_i(0)|.
//
// Sensor. The velocity of the sensor p is sum_i v_i' a_i x (p - o_i) (plus v_i' a_i for a prismatic
// joint), so its arc length is at most sum_i delta_i max_tau r_i(tau), r_i the distance of p from
// axis i. Seen from link i (the frame axis i is fixed in after joint i's motion), p moves only
// through the joints after i; their bound D_i (the same sum over them, computed first, last joint
// first) bounds p's path length L_i in that frame, and r_i changes no faster than p moves there.
// So at every tau, r_i(tau) <= r_i(0) + L_i[0, tau] and r_i(tau) <= r_i(1) + L_i[tau, 1]; the two
// path lengths add up to L_i <= D_i, so r_i(tau) <= min(r_i(0), r_i(1)) + D_i and
// r_i(tau) <= (r_i(0) + r_i(1) + D_i) / 2 (the smaller of two numbers is at most their mean).
// r_i <= reach_i (the worst-case distance from joint i's origin to the camera, Eq. 4.2) too.
// RobotModel::segment_bounds's pose-aware bound is the one-sided r_i(0) + D_i.
//
// Camera frame. The target t is fixed in the world; in the camera frame it is c = X_WS^-1 t, and
// c' = -R^T (p' + w x (t - p)), whose norm is the speed of the point of the camera's frame that is
// at t: sum_i v_i' a_i x (t - o_i) (plus v_i' a_i). Its arc length is at most
// sum_i delta_i max_tau s_i(tau), s_i the distance of t from axis i. Axis i is fixed in link i-1,
// where t moves only through the joints before i, at most by P_i, the same sum over joints
// 0..i-1 (computed first joint first); as above s_i(tau) <= min(s_i(0), s_i(1)) + P_i and
// s_i(tau) <= (s_i(0) + s_i(1) + P_i) / 2. A turn about an axis through the target does not move
// it in the camera frame, which RobotModel::camera_frame_bound (the sensor's arc plus the L1
// rotation times the target's distance) counts in full. On long motions P_i compounds along the
// chain, so the bound is the smaller of this sum and camera_frame_bound's form,
// |c'| <= |p'| + |w| |t - p|: S + W max |t - p|, with S the sensor bound above, W the sum of the
// revolute deltas (|w| <= sum |v_i'|) and |t - p(tau)| <= min(|t - p(0)|, |t - p(1)|) + S and
// <= (|t - p(0)| + |t - p(1)| + S) / 2 as above.

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "sightline/geometry/error.hpp"
#include "sightline/planning/motion_visibility.hpp"

namespace sightline::planning {
namespace {

Eigen::Isometry3d fixed_motion(const Link& link) {
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  if (link.motion == Link::Motion::revolute) {
    M.linear() = Eigen::AngleAxisd(link.offset, link.axis_J).toRotationMatrix();
  } else if (link.motion == Link::Motion::prismatic) {
    M.translation() = link.offset * link.axis_J;
  }
  return M;
}

// Bound on the integral over [0, 1] of a speed that is x at 0, y at 1 and changes no faster than
// k: the integral of min(x + k s, y + k (1 - s)).
// (Plus 1e-9 of it and 1e-12 m for rounding: with k = 0 it is the arc itself.)
double taylor_arc(double x, double y, double k) {
  double arc = 0.0;
  const double s = k > 0.0 ? (y - x + k) / (2.0 * k) : 0.5;  // where the two lines meet
  if (!(k > 0.0)) {
    arc = std::max(x, y);
  } else if (s <= 0.0) {
    arc = y + 0.5 * k;
  } else if (s >= 1.0) {
    arc = x + 0.5 * k;
  } else {
    arc = x * s + 0.5 * k * s * s + y * (1.0 - s) + 0.5 * k * (1.0 - s) * (1.0 - s);
  }
  return arc * (1.0 + 1e-9) + 1e-12;
}

// Distance of x from the line through o along the unit vector a.
double axis_distance(const Eigen::Vector3d& x, const Eigen::Vector3d& o, const Eigen::Vector3d& a) {
  const Eigen::Vector3d r = x - o;
  return (r - r.dot(a) * a).norm();
}

}  // namespace

// The chain as RobotModel::build_chain folds it: movable joints on the path from the base to the
// sensor link, fixed transforms folded into the next joint's X_prev_J.
MotionBounds::MotionBounds(const RobotModel& robot) {
  const auto& links = robot.links();
  std::vector<std::size_t> path;
  for (int k = robot.link_index(robot.mount().sensor_link); k > 0;
       k = links[static_cast<std::size_t>(k)].parent) {
    path.push_back(static_cast<std::size_t>(k));
  }
  std::reverse(path.begin(), path.end());
  auto extension = [&robot](const Link& link) {
    if (link.motion != Link::Motion::prismatic || link.dof < 0) return 0.0;
    const Joint& j = robot.joints()[static_cast<std::size_t>(link.dof)];
    return std::abs(link.multiplier) * std::max(std::abs(j.lower), std::abs(j.upper)) +
           std::abs(link.offset);
  };
  Eigen::Isometry3d F = Eigen::Isometry3d::Identity();
  for (const std::size_t k : path) {
    const Link& link = links[k];
    F = F * link.X_PJ;
    if (link.motion == Link::Motion::fixed || link.dof < 0) {
      F = F * fixed_motion(link);
      continue;
    }
    ChainJoint c;
    c.X_prev_J = F;
    c.axis_J = link.axis_J;
    c.prismatic = link.motion == Link::Motion::prismatic;
    c.dof = link.dof;
    c.multiplier = link.multiplier;
    c.offset = link.offset;
    c.reach = extension(link);
    chain_.push_back(c);
    F = Eigen::Isometry3d::Identity();
  }
  if (chain_.size() > RobotModel::kMaxDof) {
    throw InputError("motion bounds: " + std::to_string(chain_.size()) +
                     " moving joints between the base and the sensor; at most " +
                     std::to_string(RobotModel::kMaxDof) + " are supported");
  }
  X_last_C_ = F * robot.mount().X_LC;
  double distal = X_last_C_.translation().norm();
  for (std::size_t i = chain_.size(); i-- > 0;) {
    chain_[i].reach += distal;
    distal = chain_[i].reach + chain_[i].X_prev_J.translation().norm();
  }
}

// Joint 0's origin is fixed in W, and chain_[0].reach bounds the camera's distance from it over
// every configuration (Eq. 4.2's reach, prismatic extensions included).
Eigen::AlignedBox3d MotionBounds::reach_box() const {
  if (chain_.empty()) return Eigen::AlignedBox3d(X_last_C_.translation());
  const Eigen::Vector3d o = chain_[0].X_prev_J.translation();
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(chain_[0].reach * (1.0 + 1e-9) + 1e-9);
  return {o - r, o + r};
}

void MotionBounds::frames(const Eigen::Ref<const Eigen::VectorXd>& q, Frames& out) const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < chain_.size(); ++i) {
    const ChainJoint& c = chain_[i];
    X = X * c.X_prev_J;
    out.origin[i] = X.translation();
    out.axis[i] = X.linear() * c.axis_J;
    out.value[i] = c.multiplier * q[c.dof] + c.offset;
    // X times the joint's motion without forming the joint's matrix: a translation along the world
    // axis, or (Rodrigues) the columns R_j turned about it, cos R_j + sin (a x R_j) +
    // (1 - cos) (a . R_j) a, with a = R k and a . R_j = k_j.
    if (c.prismatic) {
      X.translation() += out.value[i] * out.axis[i];
    } else {
      const double cv = std::cos(out.value[i]), sv = std::sin(out.value[i]);
      const Eigen::Vector3d& a = out.axis[i];
      Eigen::Matrix3d R = X.linear();
      for (int j = 0; j < 3; ++j) {
        const Eigen::Vector3d r = R.col(j);
        R.col(j) = cv * r + sv * a.cross(r) + ((1.0 - cv) * c.axis_J[j]) * a;
      }
      X.linear() = R;
    }
  }
  out.X_WS = X * X_last_C_;
}

double MotionBounds::sensor_arc(const Frames& a, const Frames& b) const {
  const Eigen::Vector3d pa = a.X_WS.translation(), pb = b.X_WS.translation();
  const std::size_t n = chain_.size();
  // Backwards: T_i (`distal` after joint i), the bound of joints i..n-1, and the velocities
  // v(0), v(1) of the sensor (d/dtau) at the two ends.
  std::array<double, RobotModel::kMaxDof> after{};  // T_i
  Eigen::Vector3d va = Eigen::Vector3d::Zero(), vb = Eigen::Vector3d::Zero();
  double distal = 0.0;  // D_i: the bound of the joints after i
  for (std::size_t i = n; i-- > 0;) {
    const double signed_delta = b.value[i] - a.value[i];
    const double delta = std::abs(signed_delta);
    if (chain_[i].prismatic) {
      distal += delta;
      va += signed_delta * a.axis[i];
      vb += signed_delta * b.axis[i];
      after[i] = distal;
      continue;
    }
    const double ra = axis_distance(pa, a.origin[i], a.axis[i]);
    const double rb = axis_distance(pb, b.origin[i], b.axis[i]);
    distal +=
        delta * std::min({chain_[i].reach, 0.5 * (ra + rb + distal), std::min(ra, rb) + distal});
    va += signed_delta * a.axis[i].cross(pa - a.origin[i]);
    vb += signed_delta * b.axis[i].cross(pb - b.origin[i]);
    after[i] = distal;
  }
  // The speed's rate of change (second order): K = sum_i delta_i (2 W_i R_i + T_i) (revolute),
  // delta_i W_i (prismatic), W_i the rotation of the joints before i, R_i >= |p - o_i|.
  double k = 0.0, rotation = 0.0;  // rotation: W_i
  for (std::size_t i = 0; i < n; ++i) {
    const double delta = std::abs(b.value[i] - a.value[i]);
    if (chain_[i].prismatic) {
      k += delta * rotation;
      continue;
    }
    const double oa = (pa - a.origin[i]).norm(), ob = (pb - b.origin[i]).norm();
    const double reach =
        std::min({chain_[i].reach, std::min(oa, ob) + after[i], 0.5 * (oa + ob + after[i])});
    k += delta * (2.0 * rotation * reach + after[i]);
    rotation += delta;
  }
  return std::min(distal, taylor_arc(va.norm(), vb.norm(), k));
}

Eigen::Vector3d MotionBounds::sensor_velocity(const Frames& at, const Frames& a,
                                              const Frames& b) const {
  const Eigen::Vector3d p = at.X_WS.translation();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < chain_.size(); ++i) {
    const double delta = b.value[i] - a.value[i];
    v += chain_[i].prismatic ? Eigen::Vector3d(delta * at.axis[i])
                             : Eigen::Vector3d(delta * at.axis[i].cross(p - at.origin[i]));
  }
  return v;
}

double MotionBounds::camera_frame_arc(const Frames& a, const Frames& b,
                                      const Eigen::Vector3d& target_W) const {
  return camera_frame_arc(a, b, target_W, sensor_arc(a, b));
}

double MotionBounds::camera_frame_arc(const Frames& a, const Frames& b,
                                      const Eigen::Vector3d& target_W, double sensor) const {
  double proximal = 0.0;  // P_i: the bound of the joints before i
  // Second order: u = sum_i dv_i a_i x (t - o_i) (+ dv_i a_i) at the ends, and
  // |u'| <= K = sum_i delta_i (W_i Q_i + V_i) (revolute), delta_i W_i (prismatic), with W_i the
  // rotation and V_i >= |o_i'| = sum_{j<i} delta_j reach_j (+ delta_j) the speed bound of joint
  // i's origin (|o_i - o_j| <= reach_j), Q_i >= |t - o_i| from both ends plus V_i.
  Eigen::Vector3d ua = Eigen::Vector3d::Zero(), ub = Eigen::Vector3d::Zero();
  double k = 0.0, rotation = 0.0, origin_speed = 0.0;  // W_i, V_i
  for (std::size_t i = 0; i < chain_.size(); ++i) {
    const double signed_delta = b.value[i] - a.value[i];
    const double delta = std::abs(signed_delta);
    if (chain_[i].prismatic) {
      proximal += delta;
      ua += signed_delta * a.axis[i];
      ub += signed_delta * b.axis[i];
      k += delta * rotation;
      origin_speed += delta;
      continue;
    }
    const double sa = axis_distance(target_W, a.origin[i], a.axis[i]);
    const double sb = axis_distance(target_W, b.origin[i], b.axis[i]);
    proximal += delta * std::min(0.5 * (sa + sb + proximal), std::min(sa, sb) + proximal);
    ua += signed_delta * a.axis[i].cross(target_W - a.origin[i]);
    ub += signed_delta * b.axis[i].cross(target_W - b.origin[i]);
    const double qa = (target_W - a.origin[i]).norm(), qb = (target_W - b.origin[i]).norm();
    const double reach = std::min(std::min(qa, qb) + origin_speed, 0.5 * (qa + qb + origin_speed));
    k += delta * (rotation * reach + origin_speed);
    rotation += delta;
    origin_speed += delta * chain_[i].reach;
  }
  proximal = std::min(proximal, taylor_arc(ua.norm(), ub.norm(), k));
  // On long motions P compounds over the chain; the other bound, |c'| <= |p'| + |w| |t - p|,
  // with the sensor's arc S, the L1 rotation W and |t - p| bounded from both ends as above.
  const double da = (target_W - a.X_WS.translation()).norm();
  const double db = (target_W - b.X_WS.translation()).norm();
  return std::min(
      proximal, sensor + rotation * std::min(std::min(da, db) + sensor, 0.5 * (da + db + sensor)));
}

}  // namespace sightline::planning
