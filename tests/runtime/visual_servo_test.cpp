// The visual servo's error (28), Jacobian J and Lbar_omega (29) against finite differences of
// the simulated image motion; the weighted pseudo-inverse against its definition; W's design
// (joint-limit blocking, UAV-to-arm shift); the adaptive gains; the frame conversion; the
// joint position anchor.
#include "runtime/image_features.hpp"
#include "runtime/visual_servo.hpp"

#include "reference.h"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <random>

using namespace ars::runtime;

namespace {

const ars_kernels* K() { return ars_reference_kernels(); }

// A 20 cm square tilted 30 deg, 0.35 m below a hovering camera (the Fig. 4 geometry, nearly
// at the goal), as world points.
Eigen::Matrix3Xd target_points(const Eigen::Vector3d& center) {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.0, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  Eigen::Matrix3Xd P(3, 4);
  const double c[4][2] = {{0.1, 0.1}, {-0.1, 0.1}, {-0.1, -0.1}, {0.1, -0.1}};
  for (int i = 0; i < 4; ++i) P.col(i) = center + R * Eigen::Vector3d(c[i][0], c[i][1], 0);
  return P;
}

// What an ideal camera sees at state xi: the target's normalised points and depths.
TargetObservation observe(const Eigen::Matrix3Xd& target, const Eigen::VectorXd& xi) {
  Eigen::Vector3d p_WS;
  Eigen::Matrix3d R_WS;
  K()->camera_pose(xi.data(), p_WS.data(), R_WS.data());
  TargetObservation o(static_cast<int>(target.cols()));
  for (int i = 0; i < target.cols(); ++i) {
    const Eigen::Vector3d P = R_WS.transpose() * (target.col(i) - p_WS);
    o.s.col(i) = P.head<2>() / P.z();
    o.Z(i) = P.z();
  }
  return o;
}

// The world points where the part is at state xi (a target the part already covers).
Eigen::Matrix3Xd part_in_world(const Eigen::VectorXd& xi) {
  Eigen::Matrix3Xd P_S(3, 4);
  K()->part_points_camera(xi.data(), P_S.data());
  Eigen::Vector3d p_WS;
  Eigen::Matrix3d R_WS;
  K()->camera_pose(xi.data(), p_WS.data(), R_WS.data());
  return (R_WS * P_S).colwise() + p_WS;
}

// The error (28) at a state, from the kernels' part points and an ideal camera.
Eigen::VectorXd error_at(VisualServo& vs, const Eigen::Matrix3Xd& target,
                         const Eigen::VectorXd& xi) {
  vs.compute_error(observe(target, xi), xi.tail(5));
  return vs.state().e;
}

Eigen::VectorXd random_state(std::mt19937& rng, double spread) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::VectorXd xi(11);
  xi << 0.05 * u(rng), 0.05 * u(rng), 0.45 + 0.05 * u(rng), spread * u(rng), spread * u(rng),
      0.3 * u(rng), 0.3 * u(rng), -0.4 + 0.3 * u(rng), 0.6 + 0.3 * u(rng), -0.8 + 0.3 * u(rng),
      0.5 * u(rng);
  return xi;
}

}  // namespace

TEST_CASE("point interaction matrix matches the motion of a projected point",
          "[visual_servo][jacobian]") {
  // A point fixed in the world, a camera moving with (v, w) in its own frame.
  const Eigen::Vector3d P0(0.2, -0.1, 1.3);
  const Eigen::Vector3d v(0.3, -0.2, 0.5), w(0.4, -0.7, 0.2);
  const double h = 1e-6;
  // The camera after time t: R(t) = exp([w] t), origin c(t) = v t (first order, frame S(0)).
  auto point_at = [&](double t) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(w.norm() * t, w.normalized()).toRotationMatrix();
    return Eigen::Vector3d(R.transpose() * (P0 - v * t));
  };
  const Eigen::Vector2d s_dot_fd = (project(point_at(h)) - project(point_at(-h))) / (2 * h);
  Eigen::Matrix<double, 6, 1> vw;
  vw << v, w;
  const Eigen::Vector2d s_dot = point_interaction_matrix(project(P0), P0.z()) * vw;
  CHECK((s_dot - s_dot_fd).norm() < 1e-8);
}

TEST_CASE("J and Lbar_omega of (29) predict the simulated image motion",
          "[visual_servo][jacobian]") {
  VisualServo vs(K());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Matrix3Xd target = target_points({0.12, 0.0, 0.0});
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd xi = random_state(rng, 0.25);
    Eigen::VectorXd xi_dot(11);
    for (int i = 0; i < 11; ++i) xi_dot(i) = 0.5 * u(rng);
    // The finite difference of e along the motion xi(t) = xi + t xi_dot.
    const double h = 1e-6;
    const Eigen::VectorXd e_dot_fd =
        (error_at(vs, target, xi + h * xi_dot) - error_at(vs, target, xi - h * xi_dot)) / (2 * h);
    // The prediction: e_dot = J (q_dot, v_S, omega_Sz) - Lbar_omega (omega_Sx, omega_Sy).
    vs.compute_error(observe(target, xi), xi.tail(5));
    REQUIRE(vs.state().used_points == 4);
    Eigen::Matrix3d R_WB, T;
    K()->body_rotation(xi.data(), R_WB.data());
    K()->euler_rate_matrix(xi.data(), T.data());
    const Eigen::Matrix3d R_WS = R_WB * vs.R_BS();
    const Eigen::Vector3d omega_S = R_WS.transpose() * (T * xi_dot.segment<3>(3));
    Eigen::VectorXd xibar(9);
    xibar << xi_dot.tail(5), R_WS.transpose() * xi_dot.head<3>(), omega_S.z();
    const Eigen::VectorXd e_dot = vs.state().J * xibar - vs.state().Lbar_omega * omega_S.head<2>();
    INFO("trial " << trial << ": |predicted - finite difference| = " << (e_dot - e_dot_fd).norm()
                  << ", |e_dot| = " << e_dot_fd.norm());
    CHECK((e_dot - e_dot_fd).norm() < 1e-6 * (1 + e_dot_fd.norm()));
  }
}

TEST_CASE("the camera's offset from the body origin enters J (v + omega x r)",
          "[visual_servo][jacobian]") {
  // Without the lever-arm term the prediction would miss the image motion a pure yaw causes:
  // the camera 10 cm ahead of the body origin translates when the body yaws.
  VisualServo vs(K());
  REQUIRE(vs.p_BS().norm() > 0.05);
  const Eigen::Matrix3Xd target = target_points({0.12, 0.0, 0.0});
  Eigen::VectorXd xi(11);
  xi << 0, 0, 0.45, 0, 0, 0, 0, -0.4, 0.6, -0.8, 0;
  Eigen::VectorXd xi_dot = Eigen::VectorXd::Zero(11);
  xi_dot(5) = 0.5;  // yaw rate
  const double h = 1e-6;
  const Eigen::VectorXd e_dot_fd =
      (error_at(vs, target, xi + h * xi_dot) - error_at(vs, target, xi - h * xi_dot)) / (2 * h);
  vs.compute_error(observe(target, xi), xi.tail(5));
  // omega_S = R_SB (0, 0, 0.5) = (0, 0, -0.5) for R_BS = diag(-1, 1, -1).
  const Eigen::Vector3d omega_S = vs.R_BS().transpose() * Eigen::Vector3d(0, 0, 0.5);
  Eigen::VectorXd xibar = Eigen::VectorXd::Zero(9);
  xibar(8) = omega_S.z();
  const Eigen::VectorXd with_offset = vs.state().J * xibar;
  // The same column without the lever arm: -L_w(:, z) of the plain interaction matrix.
  Eigen::VectorXd without(8);
  for (int i = 0; i < 4; ++i)
    without.segment<2>(2 * i) =
        -point_interaction_matrix(vs.state().s_o.col(i), observe(target, xi).Z(i)).col(5) *
        omega_S.z();
  CHECK((with_offset - e_dot_fd).norm() < 1e-7);
  CHECK((without - e_dot_fd).norm() > 1e-2);
}

TEST_CASE("the weighted pseudo-inverse is W J^T (J W J^T)^-1 when well conditioned",
          "[visual_servo][pseudo_inverse]") {
  VisualServoOptions o;
  o.max_damping = 0;  // no damping: the definition itself
  VisualServo vs(K(), o);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.05, 1);
  const Eigen::Matrix3Xd target = target_points({0.3, 0.2, -1.0});  // far: not near the goal
  Eigen::VectorXd xi(11);
  xi << 0, 0, 0.5, 0.05, -0.03, 0.2, 0.1, -0.4, 0.6, -0.8, 0.3;
  vs.compute_error(observe(target, xi), xi.tail(5));
  Eigen::VectorXd W(9);
  for (int i = 0; i < 9; ++i) W(i) = u(rng);
  vs.weighted_pseudo_inverse(W);
  const Eigen::MatrixXd& J = vs.state().J;
  const Eigen::MatrixXd by_definition =
      W.asDiagonal() * J.transpose() * (J * W.asDiagonal() * J.transpose()).inverse();
  INFO("condition " << vs.state().condition);
  REQUIRE(vs.state().condition < 1e6);
  CHECK((vs.state().J_pinv - by_definition).norm() < 1e-8 * by_definition.norm());
  CHECK((J * vs.state().J_pinv - Eigen::MatrixXd::Identity(8, 8)).norm() < 1e-8);
}

TEST_CASE("near the goal J W J^T is singular and the damped inverse stays bounded",
          "[visual_servo][pseudo_inverse]") {
  // At e = 0 the two point sets coincide and e can only change in the 6 directions of a rigid
  // motion: J has rank 6 of 8. The explicit inverse of (38)'s J W J^T would blow up.
  VisualServo vs(K());
  Eigen::VectorXd xi(11);
  xi << 0, 0, 0.45, 0, 0, 0, 0, -0.4, 0.6, -0.8, 0;
  // The target where the part is: take the part's own points into the world.
  const Eigen::Matrix3Xd target = part_in_world(xi);
  vs.compute_error(observe(target, xi), xi.tail(5));
  CHECK(vs.state().error_norm < 1e-12);
  vs.weighted_pseudo_inverse(Eigen::VectorXd::Ones(9));
  const Eigen::VectorXd& sv = vs.state().singular_values;
  INFO("singular values " << sv.transpose());
  CHECK(sv(5) > 1e-3);          // six directions are well defined
  CHECK(sv(6) < 1e-9 * sv(0));  // the other two are not
  CHECK(vs.state().condition > 1e9);
  CHECK(vs.state().J_pinv.allFinite());
  CHECK(vs.state().J_pinv.norm() < 1e3);
}

TEST_CASE("adaptive gains: the paper's law and ViSP's exponential law", "[visual_servo][gain]") {
  AdaptiveGain g;  // lambda_M = 1, lambda_m = 0.01, beta = 0.1
  CHECK(g(0.0) == 1.0);
  CHECK(g(1e-4) == Approx(1.0).epsilon(1e-12));
  CHECK(g(0.1) == Approx(std::tanh(1.0)));
  CHECK(g(1.0) == Approx(std::tanh(0.1)));
  CHECK(g(100.0) == 0.01);  // lambda_M tanh(1e-3) = 1e-3 < lambda_m
  AdaptiveGain x;
  x.law = AdaptiveGain::Law::exponential;
  x.lambda_zero = 4, x.lambda_infinity = 0.4, x.slope_zero = 30;
  CHECK(x(0.0) == Approx(4.0));
  CHECK(x(1e3) == Approx(0.4));
  const double h = 1e-7;
  CHECK((x(h) - x(0.0)) / h == Approx(-30.0).epsilon(1e-4));
  AdaptiveGain bad;
  bad.lambda_min = 2;
  CHECK(bad.check().find("gain.lambda_min") == 0);
}

TEST_CASE("W: the UAV's weights fall and the arm's rise as the error shrinks",
          "[visual_servo][weights]") {
  VisualServo vs(K());
  Measurement m(5);
  m.q << 0, -0.4, 0.6, -0.8, 0;
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(11);
  xi.tail(5) = m.q;
  // Targets further and further away along the camera's view: the error grows.
  double previous_uav = 0, previous_arm = 2;
  for (double d : {0.02, 0.1, 0.3, 1.0, 3.0}) {
    Eigen::Matrix3Xd target = part_in_world(xi);
    target.row(0).array() += d;
    vs.update(observe(target, xi), m);
    const double uav = vs.state().W.tail(4).mean(), arm = vs.state().W.head(5).maxCoeff();
    INFO("offset " << d << " m: |e| = " << vs.state().error_norm << ", W_uav " << uav << ", W_arm "
                   << arm);
    CHECK(uav > previous_uav);
    CHECK(arm < previous_arm);
    previous_uav = uav, previous_arm = arm;
  }
  CHECK(previous_uav > 0.9);
}

TEST_CASE("W blocks a joint the primary task drives into its limit", "[visual_servo][weights]") {
  // The target is where the part would be with q2 0.3 rad beyond its upper limit: the primary
  // task drives q2 hard towards the limit. The UAV is held (its inputs scaled to 0), so the
  // arm alone serves the task; integrating the joint-rate commands, q2 never crosses the limit,
  // and without the limit factors of W it does.
  for (bool limits : {true, false}) {
    VisualServoOptions o;
    o.weights.joint_limits = limits;
    o.max_speed = 0;  // unbounded: only W can stop the joint
    o.weights.input_scale = Eigen::VectorXd::Ones(9);
    o.weights.input_scale.tail(4).setZero();
    VisualServo vs(K(), o);
    Eigen::VectorXd xi = Eigen::VectorXd::Zero(11);
    xi(2) = 0.45;
    xi.tail(5) << 0, vs.upper()(1) + 0.3, 0.3, -0.9, 0;
    const Eigen::Matrix3Xd target = part_in_world(xi);
    Measurement m(5);
    m.q << 0, 0.5, 0.3, -0.9, 0;  // q2 0.55 rad below its upper limit pi/3
    double q2_max = -10;
    for (int k = 0; k < 2500; ++k) {  // 100 s at 25 Hz
      xi.tail(5) = m.q;
      const Reference& r = vs.update(observe(target, xi), m);
      REQUIRE(r.v_W.norm() == 0);
      m.q += 0.04 * r.q_dot;
      q2_max = std::max(q2_max, m.q(1));
    }
    INFO("joint limits " << limits << ": max q2 " << q2_max << ", limit " << vs.upper()(1)
                         << ", final |e| " << vs.state().error_norm);
    if (limits) {
      CHECK(q2_max < vs.upper()(1));
      CHECK(vs.state().limit_factor(1) < 0.05);  // blocked
    } else {
      CHECK(q2_max > vs.upper()(1) + 0.2);
    }
  }
}

TEST_CASE("the servo's output in the controller's frames", "[visual_servo][frames]") {
  VisualServo vs(K());
  Measurement m(5);
  m.q << 0, -0.4, 0.6, -0.8, 0;
  m.phi << 0.05, -0.04, 0.7;
  m.omega_B << 0.1, -0.2, 0.3;
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(11);
  xi.segment<3>(3) = m.phi;
  xi.tail(5) = m.q;
  const Eigen::Matrix3Xd target = target_points({0.5, -0.3, -1.5});
  const Reference& r = vs.update(observe(target, xi), m);
  const VisualServoState& s = vs.state();
  Eigen::Matrix3d R_WB;
  K()->body_rotation(xi.data(), R_WB.data());
  const Eigen::Matrix3d R_WS = R_WB * vs.R_BS();
  CHECK((r.v_W - R_WS * s.xibar_dot_star.segment<3>(5)).norm() < 1e-12);
  CHECK((r.q_dot - s.xibar_dot_star.head(5)).norm() == 0);
  // The yaw-rate reference about W's z: of omega_S* = (measured omega_x, omega_y; omega_z*).
  const Eigen::Vector3d omega_S = vs.R_BS().transpose() * m.omega_B;
  CHECK((s.omega_bar - omega_S.head<2>()).norm() < 1e-15);
  const Eigen::Vector3d omega_S_star(omega_S.x(), omega_S.y(), s.xibar_dot_star(8));
  CHECK(r.omega_z_W == Approx((R_WS * omega_S_star).z()));
}

TEST_CASE("a target with too few visible points stops the servo and says so",
          "[visual_servo][visibility]") {
  VisualServo vs(K());
  Measurement m(5);
  m.q << 0, -0.4, 0.6, -0.8, 0;
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(11);
  xi.tail(5) = m.q;
  TargetObservation o = observe(target_points({0.3, 0.1, -1.0}), xi);
  o.visible << 1, 0, 1, 1;
  vs.update(o, m);
  CHECK(vs.state().used_points == 3);
  CHECK_FALSE(vs.state().target_lost);
  CHECK(vs.state().e.segment<2>(2) == Eigen::Vector2d::Zero());
  CHECK(vs.state().J.middleRows(2, 2).norm() == 0);
  o.visible << 1, 0, 0, 1;
  const Reference& r = vs.update(o, m);
  CHECK(vs.state().target_lost);
  CHECK(r.v_W.norm() == 0);
  CHECK(r.q_dot.norm() == 0);
}

TEST_CASE("the secondary task of (30) moves in the null space of J only",
          "[visual_servo][null_space]") {
  // Exact weighted inverse (no damping, no bounds): adding the rest-posture task changes the
  // command by (I - J+ J) xibar_dot_N, which J maps to zero, so the error dynamics are the same.
  auto make = [](double k) {
    VisualServoOptions o;
    o.far_damping = 0, o.max_damping = 0;
    o.max_speed = 0, o.max_yaw_rate = 0, o.joint_rate_limits = false;
    o.secondary_gain = k;
    o.rest_posture = Eigen::VectorXd::Zero(5);
    return VisualServo(K(), o);
  };
  VisualServo plain = make(0), with_task = make(2.0);
  Measurement m(5);
  m.q << 0.3, -0.4, 0.6, -0.8, 0.5;  // far from the rest posture
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(11);
  xi(2) = 0.5;
  xi.tail(5) = m.q;
  const TargetObservation o = observe(target_points({0.3, 0.2, -1.0}), xi);
  plain.update(o, m);
  with_task.update(o, m);
  const Eigen::VectorXd delta = with_task.state().xibar_dot_star - plain.state().xibar_dot_star;
  INFO("|delta| = " << delta.norm() << ", |J delta| = " << (plain.state().J * delta).norm());
  CHECK(delta.norm() > 1e-3);
  CHECK((plain.state().J * delta).norm() < 1e-9 * (1 + delta.norm()));
}

TEST_CASE("refresh() re-evaluates only the gyro term between frames", "[visual_servo][frames]") {
  VisualServo vs(K());
  Measurement m(5);
  m.q << 0, -0.4, 0.6, -0.8, 0;
  m.omega_B << 0.02, -0.03, 0.01;
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(11);
  xi(2) = 0.5;
  xi.tail(5) = m.q;
  const Reference first = vs.update(observe(target_points({0.3, 0.2, -1.0}), xi), m);
  // The same gyro: the same references.
  const Reference same = vs.refresh(m);
  CHECK((same.v_W - first.v_W).norm() < 1e-15);
  CHECK((same.q_dot - first.q_dot).norm() < 1e-15);
  // Another gyro: the command moves by c J+ Lbar_omega (omega_bar' - omega_bar).
  const Eigen::VectorXd before = vs.state().xibar_dot_star;
  const Eigen::Vector2d w0 = vs.state().omega_bar;
  m.omega_B << -0.05, 0.04, 0.01;
  vs.refresh(m);
  const Eigen::Vector2d w1 = vs.state().omega_bar;
  const Eigen::VectorXd expected =
      before + vs.state().compensation * vs.state().J_pinv * vs.state().Lbar_omega * (w1 - w0);
  REQUIRE(vs.state().saturation == 1);
  CHECK((vs.state().xibar_dot_star - expected).norm() < 1e-12);
  CHECK((w1 - w0).norm() > 0.05);
}

TEST_CASE("the joint position anchor adds k (q_ref - q), q_ref the integral of q_dot*",
          "[visual_servo][anchor]") {
  auto make = [](double k) {
    VisualServoOptions o;
    o.position_anchor = k;
    return VisualServo(K(), o);
  };
  Measurement m(5);
  m.q << 0, -0.4, 0.6, -0.8, 0;
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(11);
  xi(2) = 0.5;
  xi.tail(5) = m.q;
  const TargetObservation o = observe(target_points({0.3, 0.2, -1.0}), xi);
  Eigen::VectorXd q0(5);
  q0 << 0.1, -0.3, 0.5, -0.7, 0.2;  // the posture to hold, off the measured one
  const double dt = 1e-3;

  // Off (the paper's law): the references pass through unchanged, q_ref does not move.
  VisualServo off = make(0);
  off.reset_anchor(q0);
  const Reference plain = off.update(o, m);
  const Reference& same = off.anchor(m, dt);
  CHECK((same.q_dot - plain.q_dot).norm() == 0);
  CHECK((same.v_W - plain.v_W).norm() == 0);
  CHECK(same.omega_z_W == plain.omega_z_W);
  CHECK(off.joint_reference() == q0);

  // On: the joints' rates get k (q_ref - q); the UAV's references are untouched; q_ref then
  // advances by dt q_dot* (the servo's rates, not the anchored ones).
  const double k = 5;
  VisualServo on = make(k);
  on.reset_anchor(q0);
  const Reference r = on.update(o, m);
  CHECK((r.q_dot - plain.q_dot).norm() < 1e-15);
  REQUIRE(r.q_dot.norm() > 1e-3);
  const Reference& a = on.anchor(m, dt);
  CHECK((a.q_dot - (r.q_dot + k * (q0 - m.q))).norm() < 1e-14);
  CHECK((a.v_W - r.v_W).norm() == 0);
  CHECK(a.omega_z_W == r.omega_z_W);
  CHECK((on.joint_reference() - (q0 + dt * r.q_dot)).norm() < 1e-15);
  // A second step uses the advanced q_ref.
  const Eigen::VectorXd q_ref1 = on.joint_reference();
  CHECK((on.anchor(m, dt).q_dot - (r.q_dot + k * (q_ref1 - m.q))).norm() < 1e-14);

  // q_ref stops at the joints' limits.
  Eigen::VectorXd at_limit = q0;
  at_limit(1) = on.upper()(1);
  on.reset_anchor(at_limit);
  const double rate = on.reference().q_dot(1);
  for (int i = 0; i < 100; ++i) on.anchor(m, 10.0);
  // Unclamped, 1000 s at this rate would leave the joint's range (in either direction).
  REQUIRE(std::abs(rate) * 1000 > on.upper()(1) - on.lower()(1));
  CHECK(on.joint_reference()(1) == (rate > 0 ? on.upper()(1) : on.lower()(1)));

  // A negative gain is refused with a one-line message.
  VisualServoOptions bad;
  bad.position_anchor = -1;
  CHECK(bad.check() == "position_anchor: expected >= 0 1/s (0: off), found -1");
}

TEST_CASE("a camera mounting offset: the part's pseudo-image and J in the believed camera frame",
          "[visual_servo][kinematic_error]") {
  VisualServoOptions o;
  o.camera_position_offset = Eigen::Vector3d(0.01, -0.02, 0.015);
  o.camera_rpy_offset = Eigen::Vector3d(0.03, -0.02, 0.05);
  VisualServo exact(K()), offset(K(), o);
  // The believed mounting: p_BS + dp, R_BS Rz Ry Rx.
  const Eigen::Matrix3d R_o = (Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(-0.02, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
  CHECK(offset.p_BS().isApprox(exact.p_BS() + o.camera_position_offset, 1e-15));
  CHECK(offset.R_BS().isApprox(exact.R_BS() * R_o, 1e-14));
  std::mt19937 rng(11);
  const Eigen::Matrix3Xd target = target_points({0.12, 0.0, 0.0});
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd xi = random_state(rng, 0.2);
    offset.compute_error(observe(target, xi), xi.tail(5));
    // The part's points in the world (true kernels), seen from the believed camera.
    Eigen::Matrix3d R_WB;
    K()->body_rotation(xi.data(), R_WB.data());
    const Eigen::Vector3d p_WS = xi.head<3>() + R_WB * offset.p_BS();
    const Eigen::Matrix3d R_WS = R_WB * offset.R_BS();
    const Eigen::Matrix3Xd P_W = part_in_world(xi);
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d expected = R_WS.transpose() * (P_W.col(i) - p_WS);
      CHECK((offset.state().P_r.col(i) - expected).norm() < 1e-12);
    }
    // J's joint columns against finite differences of e over the joints alone (the target's
    // image does not move).
    Eigen::VectorXd q_dot(5);
    for (int j = 0; j < 5; ++j) q_dot(j) = std::uniform_real_distribution<double>(-1, 1)(rng);
    const double h = 1e-6;
    const TargetObservation seen = observe(target, xi);
    offset.compute_error(seen, xi.tail(5) + h * q_dot);
    const Eigen::VectorXd e_plus = offset.state().e;
    offset.compute_error(seen, xi.tail(5) - h * q_dot);
    const Eigen::VectorXd e_minus = offset.state().e;
    offset.compute_error(seen, xi.tail(5));
    const Eigen::VectorXd fd = (e_plus - e_minus) / (2 * h);
    const Eigen::VectorXd predicted = offset.state().J.leftCols(5) * q_dot;
    CHECK((predicted - fd).norm() < 1e-6 * (1 + fd.norm()));
  }
}

TEST_CASE("W does not jump when a joint near its limit reverses", "[visual_servo][weights]") {
  // q2 near its upper limit; the target slides in small steps from where the part would be with
  // q2 further up to where it would be with q2 further down, so the servo's q2 command reverses
  // once. With the hard switch of Chan and Dubey (direction_horizon 0) q2's weight jumps between
  // 1 / (1 + |dH/dq|) and 1 at the reversal; graded (100 s), by less than a tenth of that in
  // any one update.
  auto largest_step = [](double horizon, double filter) {
    VisualServoOptions o;
    o.weights.direction_horizon = horizon;
    o.weights.direction_filter = filter;
    VisualServo vs(K(), o);
    Eigen::VectorXd xi = Eigen::VectorXd::Zero(11);
    xi(2) = 0.45;
    Measurement m(5);
    m.q << 0, vs.upper()(1) - 0.2, 0.3, -0.9, 0;
    xi.tail(5) = m.q;
    double largest = 0, previous = -1, rate_first = 0, rate_last = 0;
    for (int k = 0; k <= 400; ++k) {
      const double offset = 0.02 - 0.04 * k / 400.0;  // rad of q2, +0.02 -> -0.02
      Eigen::VectorXd at = xi;
      at(7) += offset;
      const Eigen::Matrix3Xd target = part_in_world(at);
      vs.update(observe(target, xi), m);
      const double w = vs.state().limit_factor(1);
      if (previous >= 0) largest = std::max(largest, std::abs(w - previous));
      previous = w;
      (k == 0 ? rate_first : rate_last) = vs.state().xibar_dot_star(1);
    }
    // The command did reverse: towards the limit first, away from it at the end.
    CHECK(rate_first > 0);
    CHECK(rate_last < 0);
    return largest;
  };
  const double hard = largest_step(0, 1), graded = largest_step(100, 1),
               defaults = largest_step(100, 0.2);
  INFO("largest change of q2's limit factor per update: hard switch " << hard << ", graded "
                                                                      << graded << ", graded and "
                                                                      << "filtered " << defaults);
  CHECK(hard > 0.3);
  CHECK(graded < 0.1);
  CHECK(defaults < 0.1);
}

TEST_CASE("W's graded direction: blocks at the limit, 1 moving away, the option checked",
          "[visual_servo][weights]") {
  VisualServoOptions o;
  o.weights.direction_horizon = -1;
  CHECK_THAT(o.check(), Catch::Contains("weights.direction_horizon: expected >= 0 s, found -1"));
  o.weights.direction_horizon = 100;
  CHECK(o.check().empty());
  o.weights.direction_filter = 0;
  CHECK_THAT(o.check(), Catch::Contains("weights.direction_filter: expected in (0, 1], found 0"));
  o.weights.direction_filter = 0.2;
  // Far from the target the primary task moves q2; q2 just beyond its shrunk upper limit and
  // commanded up is blocked (0), commanded down is free (1), whatever the horizon.
  for (double horizon : {0.0, 100.0})
    for (double push : {0.1, -0.1}) {
      o.weights.direction_horizon = horizon;
      VisualServo vs(K(), o);
      Measurement m(5);
      m.q << 0, vs.upper()(1) - 0.05, 0.3, -0.9, 0;  // inside the 5 deg margin
      Eigen::VectorXd xi = Eigen::VectorXd::Zero(11);
      xi(2) = 0.45;
      xi.tail(5) = m.q;
      Eigen::VectorXd at = xi;
      at(7) += push;
      vs.update(observe(part_in_world(at), xi), m);
      INFO("horizon " << horizon << ", push " << push << ": q2's limit factor "
                      << vs.state().limit_factor(1));
      if (push > 0)
        CHECK(vs.state().limit_factor(1) == 0);
      else
        CHECK(vs.state().limit_factor(1) == 1);
    }
}

TEST_CASE("W's direction filter: a rate that flips sign every frame moves t by its share only",
          "[visual_servo][weights]") {
  // q2 0.2 rad inside its shrunk upper limit, commanded alternately up and down each frame
  // (a noisy rate): unfiltered its factor swings each frame; filtered (0.2) the swing per frame
  // is at most 0.2 of the unfiltered one once the filter has settled.
  auto swing = [](double filter) {
    VisualServoOptions o;
    o.weights.direction_filter = filter;
    VisualServo vs(K(), o);
    Measurement m(5);
    m.q << 0, vs.upper()(1) - 0.3, 0.3, -0.9, 0;
    Eigen::VectorXd xi = Eigen::VectorXd::Zero(11);
    xi(2) = 0.45;
    xi.tail(5) = m.q;
    double largest = 0, previous = -1;
    for (int k = 0; k < 60; ++k) {
      Eigen::VectorXd at = xi;
      at(7) += k % 2 ? -0.05 : 0.05;
      vs.update(observe(part_in_world(at), xi), m);
      const double f = vs.state().limit_factor(1);
      if (k >= 30) largest = std::max(largest, std::abs(f - previous));
      previous = f;
    }
    return largest;
  };
  const double unfiltered = swing(1), filtered = swing(0.2);
  INFO("largest swing of q2's limit factor per frame: unfiltered " << unfiltered << ", filtered "
                                                                   << filtered);
  CHECK(unfiltered > 0.3);
  CHECK(filtered < 0.25 * unfiltered);
}
