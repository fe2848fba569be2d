// The physical limits (sim/physical_limits.hpp): the rotor allocation against the rotors'
// forces and torques summed by hand, the saturation, the joint stops against the energy and
// momentum they must not create, the actuators' joint limits, and the summaries' counts on
// runs built to violate the limits and on one that does not.
#include "helpers.hpp"
#include "reference.h"
#include "sim/metrics.hpp"
#include "sim/physical_limits.hpp"
#include "sim/plant.hpp"
#include "sim/simulation.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <random>

using namespace ars::sim;
using ars::sim::testing::error_of;

namespace {

// The thrust and body torque of rotor thrusts f, summed from each rotor's force f_i z_B at
// p_i (p_i x f_i z_B) and its drag torque -s_i c f_i z_B: what the allocation must reproduce.
Eigen::Vector4d wrench_by_hand(const RotorLayout& l, const Eigen::VectorXd& f) {
  Eigen::Vector4d w = Eigen::Vector4d::Zero();
  for (int i = 0; i < l.rotors(); ++i) {
    const Eigen::Vector3d force = f(i) * Eigen::Vector3d::UnitZ();
    w(0) += f(i);
    w.tail<3>() += l.positions.col(i).cross(force) -
                   l.spins(i) * l.drag_to_thrust * f(i) * Eigen::Vector3d::UnitZ();
  }
  return w;
}

}  // namespace

TEST_CASE("the shipped rotor layouts: positions, spins, a balanced yaw", "[limits][rotors]") {
  const RotorLayout x = named_rotor_layout("quad_x");
  REQUIRE(x.rotors() == 4);
  // Front right first, counter-clockwise: the rotors at -45, 45, 135, 225 deg from x_B.
  const double a = 0.225 / std::sqrt(2.0);
  CHECK(x.positions.col(0).isApprox(Eigen::Vector3d(a, -a, 0.03), 1e-12));
  CHECK(x.positions.col(1).isApprox(Eigen::Vector3d(a, a, 0.03), 1e-12));
  CHECK(x.positions.col(2).isApprox(Eigen::Vector3d(-a, a, 0.03), 1e-12));
  const RotorLayout plus = named_rotor_layout("quad_plus");
  CHECK(plus.positions.col(0).isApprox(Eigen::Vector3d(0.225, 0, 0.03), 1e-12));
  CHECK(plus.positions.col(1).isApprox(Eigen::Vector3d(0, 0.225, 0.03), 1e-12));
  const RotorLayout hexa = named_rotor_layout("hexa");
  REQUIRE(hexa.rotors() == 6);
  for (const RotorLayout* l : {&x, &plus, &hexa}) {
    CHECK(l->spins.sum() == 0);  // as many each way: equal thrusts give no yaw
    const Eigen::VectorXd equal = Eigen::VectorXd::Constant(l->rotors(), 5.0);
    CHECK(wrench_by_hand(*l, equal).tail<3>().norm() < 1e-12);
  }
  CHECK_THROWS_WITH(named_rotor_layout("octo"),
                    "rotor layout: expected one of quad_x, quad_plus, hexa, found 'octo'");
}

TEST_CASE("unsaturated, the allocation reproduces u_bar exactly for X, + and the hexarotor",
          "[limits][rotors]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> thrust(0.5, 8.0);
  for (const char* name : {"quad_x", "quad_plus", "hexa"}) {
    INFO(name);
    const RotorLayout l = named_rotor_layout(name);
    const RotorAllocation alloc(l);
    // The allocation matrix against the rotors' forces summed by hand.
    for (int i = 0; i < l.rotors(); ++i) {
      const Eigen::VectorXd e = Eigen::VectorXd::Unit(l.rotors(), i);
      CHECK(alloc.matrix().col(i).isApprox(wrench_by_hand(l, e), 1e-14));
    }
    for (int trial = 0; trial < 50; ++trial) {
      Eigen::VectorXd f0(l.rotors());
      for (int i = 0; i < l.rotors(); ++i) f0(i) = thrust(rng);
      const Eigen::Vector4d w = wrench_by_hand(l, f0);  // a wrench the rotors can give
      Eigen::VectorXd f(l.rotors()), f_sat(l.rotors());
      alloc.demand(w, f);
      CHECK((wrench_by_hand(l, f) - w).norm() < 1e-12 * w.norm());
      if (l.rotors() == 4) CHECK((f - f0).norm() < 1e-11);  // square: the one solution
      // Of every solution the least-norm one: f is orthogonal to A's null space, so adding a
      // null vector only lengthens it.
      if (l.rotors() == 6) {
        const Eigen::FullPivLU<Eigen::MatrixXd> lu(alloc.matrix());
        const Eigen::MatrixXd null = lu.kernel();
        CHECK(null.cols() == 2);
        CHECK((null.transpose() * f).norm() < 1e-11);
      }
      if ((f.array() >= 0).all() && (f.array() <= l.max_thrust).all()) {
        Eigen::Vector4d applied;
        CHECK(alloc.saturate(f, f_sat, applied) == 0);
        CHECK((applied - w).norm() < 1e-12 * w.norm());
      }
    }
  }
}

TEST_CASE("saturated, each rotor is held to [0, max] and what is applied follows from them",
          "[limits][rotors]") {
  for (const char* name : {"quad_x", "quad_plus", "hexa"}) {
    INFO(name);
    const RotorLayout l = named_rotor_layout(name);
    const RotorAllocation alloc(l);
    Eigen::VectorXd f(l.rotors()), f_sat(l.rotors());
    Eigen::Vector4d applied;
    // More thrust than the rotors have: every rotor at its maximum.
    alloc.demand(Eigen::Vector4d(l.rotors() * l.max_thrust + 10, 0, 0, 0), f);
    CHECK(alloc.saturate(f, f_sat, applied) == l.rotors());
    CHECK((f_sat.array() == l.max_thrust).all());
    CHECK(applied(0) == Approx(l.rotors() * l.max_thrust));
    CHECK(applied.tail<3>().norm() < 1e-12);
    // A large yaw torque at a small thrust: some demands negative, held at 0.
    alloc.demand(Eigen::Vector4d(8, 0, 0, 0.5), f);
    REQUIRE(f.minCoeff() < 0);
    const int saturated = alloc.saturate(f, f_sat, applied);
    CHECK(saturated >= 1);
    CHECK(f_sat.minCoeff() >= 0);
    CHECK(f_sat.maxCoeff() <= l.max_thrust);
    for (int i = 0; i < l.rotors(); ++i)
      CHECK(f_sat(i) == (f(i) < 0 ? 0.0 : std::min(f(i), l.max_thrust)));
    CHECK((applied - wrench_by_hand(l, f_sat)).norm() < 1e-12);
    CHECK(applied(3) < 0.5);  // less yaw than asked
  }
}

TEST_CASE("a layout that cannot give every torque is refused", "[limits][rotors]") {
  RotorLayout line;
  line.name = "custom";
  line.positions.resize(3, 4);
  line.positions << 0.1, 0.2, -0.1, -0.2, 0, 0, 0, 0, 0, 0, 0, 0;  // on the x axis: no roll
  line.spins.resize(4);
  line.spins << 1, -1, 1, -1;
  line.max_thrust = 8, line.drag_to_thrust = 0.016;
  CHECK_THROWS_WITH(RotorAllocation(line),
                    Catch::Matchers::Contains("expected rotors that give every thrust and body "
                                              "torque (A of full row rank 4), found rank 3"));
}

TEST_CASE("the scenario's physical_limits: defaults, names, numbers and bad input",
          "[limits][scenario]") {
  const std::string minimal = "name: t\nduration: 1\nreferences: {}\n";
  const Scenario d = parse_scenario(minimal, "x.yaml");
  CHECK_FALSE(d.physical.enforce);
  CHECK(d.physical.rotors.name == "quad_x");
  const Scenario h = parse_scenario(
      minimal + "physical_limits: {enforce: true, rotors: {layout: hexa, max_thrust: 6}}\n",
      "x.yaml");
  CHECK(h.physical.enforce);
  CHECK(h.physical.rotors.rotors() == 6);
  CHECK(h.physical.rotors.max_thrust == 6);
  const Scenario c = parse_scenario(
      minimal +
          "physical_limits:\n  rotors:\n    positions: [[0.2, 0, 0], [0, 0.2, 0], [-0.2, 0, 0], "
          "[0, -0.2, 0]]\n    spins: [1, -1, 1, -1]\n",
      "x.yaml");
  CHECK(c.physical.rotors.name == "custom");
  CHECK(c.physical.rotors.positions.col(1).isApprox(Eigen::Vector3d(0, 0.2, 0)));
  CHECK(error_of(minimal + "physical_limits: {rotors: octo}\n") ==
        "x.yaml:4: physical_limits.rotors: expected a rotor layout (quad_x, quad_plus, hexa), "
        "found 'octo'");
  CHECK(error_of(minimal + "physical_limits: {rotors: {layout: quad_x, max_thrust: -1}}\n") ==
        "x.yaml:4: physical_limits.rotors.max_thrust: expected a value > 0 N, found -1");
  CHECK(error_of(minimal + "physical_limits: {enforce: yes please}\n") ==
        "x.yaml:4: physical_limits.enforce: expected true or false, found 'yes please'");
  CHECK(error_of(minimal +
                 "physical_limits:\n  rotors: {positions: [[0.2, 0, 0], [0, 0.2, 0], [-0.2, 0, "
                 "0], [0, -0.2, 0]], spins: [1, -1, 1, 2]}\n") ==
        "x.yaml:5: physical_limits.rotors: expected each spin +1 or -1, found 2");
}

namespace {

// The energy T + U of the plant's state.
double energy(const Plant& p) {
  double TU[2];
  p.integrated()->energy(p.theta().data(), p.state_xi().data(), p.state_nu().data(), TU);
  return TU[0] + TU[1];
}

}  // namespace

TEST_CASE("a joint stop: the joint never passes it, and no energy is created in free flight",
          "[limits][plant]") {
  const ars_kernels* k = ars_reference_kernels();
  const JointLimits limits(k);
  for (bool quaternion : {false, true}) {
    INFO("quaternion plant " << quaternion);
    Eigen::VectorXd theta(k->num_params);
    k->default_parameters(theta.data());
    theta(k->params.gravity) = 0;  // free flight: the energy is conserved without the stops
    Plant plant(k, theta, quaternion ? ars::sim::find_model("reference_quat") : nullptr);
    plant.set_joint_stops(limits.lower, limits.upper);
    Eigen::VectorXd xi = Eigen::VectorXd::Zero(11), xi_dot = xi;
    xi.tail(5) << 0, -0.5, 0.8, 0.9, 0;
    // The elbow and the wrist thrown towards their upper stops (60 deg), the base moving too.
    xi_dot.head(6) << 0.3, -0.2, 0.1, 0.2, -0.1, 0.3;
    xi_dot.tail(5) << 0.5, 0.4, 2.0, 2.5, -1.0;
    plant.set_state(xi, xi_dot);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(11);
    const double e0 = energy(plant);
    double e_max = e0;
    for (int step = 0; step < 2000; ++step) {
      REQUIRE(plant.step(zero, 1e-3));
      const Eigen::VectorXd q = plant.xi().tail(5);
      CHECK((q.array() <= limits.upper.array()).all());
      CHECK((q.array() >= limits.lower.array()).all());
      e_max = std::max(e_max, energy(plant));
    }
    CHECK(plant.stop_impacts() > 0);
    CHECK(plant.stop_energy_loss() > 0.01 * e0);
    CHECK(e_max <= e0 * (1 + 1e-6));
    // What the impacts removed is what the plant lost (the position clamps' share aside).
    CHECK(e0 - energy(plant) == Approx(plant.stop_energy_loss()).epsilon(1e-2));
  }
}

TEST_CASE("the stop's impact: the joint's rate goes to zero, no other momentum changes",
          "[limits][plant]") {
  const ars_kernels* k = ars_reference_kernels();
  const JointLimits limits(k);
  Eigen::VectorXd theta(k->num_params);
  k->default_parameters(theta.data());
  Plant stopped(k, theta), unstopped(k, theta);
  stopped.set_joint_stops(limits.lower, limits.upper);
  // The wrist pitch 1e-6 rad short of its upper stop, moving at 2 rad/s: one step takes it
  // there.
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(11), xi_dot = xi;
  xi(2) = 2;
  xi.tail(5) << 0.2, -0.4, 0.6, limits.upper(3) - 1e-6, 0.1;
  xi_dot.head(6) << 0.2, 0.1, -0.1, 0.1, 0.2, -0.3;
  xi_dot.tail(5) << 0.1, -0.3, 0.2, 2.0, 0.5;
  stopped.set_state(xi, xi_dot);
  unstopped.set_state(xi, xi_dot);
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(11);
  REQUIRE(stopped.step(u, 1e-3));
  REQUIRE(unstopped.step(u, 1e-3));
  CHECK(stopped.stop_impacts() == 1);
  REQUIRE(unstopped.xi()(9) > limits.upper(3));  // without the stop it passes
  CHECK(stopped.xi()(9) == limits.upper(3));
  CHECK(stopped.xi_dot()(9) == 0);
  // The impulse is along q4 alone: at the clamped configuration, B (nu_stopped - nu_free) is
  // zero but in q4's row (the base's linear and angular momentum, the other joints' momenta).
  Eigen::MatrixXd B(11, 11);
  k->mass_matrix(theta.data(), stopped.xi().data(), B.data());
  const Eigen::VectorXd impulse = B * (stopped.xi_dot() - unstopped.xi_dot());
  for (int i = 0; i < 11; ++i)
    if (i != 9) CHECK(std::abs(impulse(i)) < 1e-12);
  CHECK(impulse(9) < 0);  // it pushes the joint back
  // The kinetic energy it removed.
  const double T_free = 0.5 * unstopped.xi_dot().dot(B * unstopped.xi_dot());
  const double T_stopped = 0.5 * stopped.xi_dot().dot(B * stopped.xi_dot());
  CHECK(T_free - T_stopped == Approx(stopped.stop_energy_loss()).epsilon(1e-9));
  CHECK(stopped.stop_energy_loss() > 0);
}

TEST_CASE("the actuators: effort limits, no drive beyond the velocity limit, rotors saturated",
          "[limits][actuators]") {
  const ars_kernels* k = ars_reference_kernels();
  Actuators act(k, named_rotor_layout("quad_x"));
  const JointLimits& L = act.joints();
  CHECK(L.effort(0) == 2.0);  // models/reference.yaml's
  CHECK(L.effort(4) == 0.3);
  CHECK(L.velocity(2) == 3.0);
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(11), xi_dot = xi;
  xi(3) = 0.1, xi(4) = -0.2, xi(5) = 0.7;  // tilted: the Euler torques are not body torques
  Eigen::Matrix3d R;
  k->body_rotation(xi.data(), R.data());
  Eigen::VectorXd u(11);
  u.head(3) = 20 * R.col(2);
  u.segment(3, 3) << 0.05, -0.04, 0.02;
  u.tail(5) << 5, -5, 0.1, 0.5, -0.1;
  xi_dot.tail(5) << 0, 0, 3.5, -3.5, 0;  // q3 beyond its velocity limit, q4 likewise
  const Eigen::VectorXd& a = act.apply(u, xi, xi_dot);
  CHECK(a(6) == 2.0);   // clipped to +effort
  CHECK(a(7) == -2.0);  // and -effort
  CHECK(a(8) == 0);     // drives q3 faster beyond its limit: none
  CHECK(a(9) == 0.5);   // brakes q4: passes
  CHECK(a(10) == -0.1);
  CHECK(a.head(6).isApprox(u.head(6), 1e-12));  // the rotors are within their range here
  CHECK((act.rotor_thrust() - act.rotor_demand()).norm() == 0);
  // The rotors' thrust and the body torque they apply, against the Euler-angle torques: the
  // power tau_B . omega_B = Gamma . phi_dot for any rates.
  const Eigen::Vector4d w = body_wrench(u, R, xi(3), xi(4));
  CHECK(w(0) == Approx(20));
  const Eigen::Vector3d phi_dot(0.3, -0.5, 0.2);
  Eigen::Matrix3d T;
  k->euler_rate_matrix(xi.data(), T.data());
  const Eigen::Vector3d omega_B = R.transpose() * T * phi_dot;
  CHECK(w.tail<3>().dot(omega_B) == Approx(u.segment(3, 3).dot(phi_dot)).epsilon(1e-12));
  // Too much thrust: the rotors' maximum, along the body's z axis.
  u.head(3) = 60 * R.col(2);
  const Eigen::VectorXd& b = act.apply(u, xi, xi_dot);
  CHECK(b.head(3).norm() < 4 * 8.5 + 1e-9);
  CHECK((act.rotor_thrust().array() <= 8.5).all());
  CHECK(act.rotor_thrust().sum() == Approx(b.head(3).dot(R.col(2))));
}

namespace {

// The wrist roll q5 driven at 5 rad/s for 2 s: beyond its 3 rad/s limit, and past its
// +-160 deg stop after about 0.56 s.
Scenario violating(bool enforce) {
  Scenario s = ars::sim::testing::hover(2);
  s.references.q_dot[4] = {5, 0, 0, 0};
  s.physical.enforce = enforce;
  return s;
}

}  // namespace

TEST_CASE("summaries count the limit violations of a run built to violate them, none otherwise",
          "[limits][summary]") {
  {
    Simulation sim(ars::sim::testing::hover(2));  // hover, the arm still: nothing near a limit
    sim.run();
    const LimitsMetrics l = compute_summary(sim).limits;
    CHECK_FALSE(l.enforced);
    CHECK_FALSE(l.violated);
    CHECK(l.joints_beyond_position == 0);
    CHECK(l.joints_beyond_velocity == 0);
    CHECK(l.rotors_saturated_s == 0);
    for (const JointLimitMetrics& j : l.joints) {
      CHECK(j.beyond_position_s == 0);
      CHECK(j.peak_rate_ratio < 0.2);
      CHECK(j.at_effort_s == 0);
    }
    REQUIRE(l.rotors.size() == 4);
    // At hover each rotor carries about a quarter of the weight (2.04 kg).
    for (const RotorMetrics& r : l.rotors) {
      CHECK(r.saturated_s == 0);
      CHECK(r.max_demand == Approx(2.04 * 9.81 / 4).epsilon(0.1));
    }
  }
  {
    Simulation sim(violating(false));
    sim.run();
    const Summary s = compute_summary(sim);
    const LimitsMetrics& l = s.limits;
    CHECK(l.violated);
    CHECK(l.joints_beyond_position == 1);
    const JointLimitMetrics& q5 = l.joints[4];
    CHECK(q5.name == "q5");
    // From about 0.56 s + its acceleration on, to the end (2 s).
    CHECK(q5.beyond_position_s == Approx(2 - 0.56).margin(0.15));
    CHECK(q5.max_beyond_rad > 4 * 1.5 - 2.8);
    CHECK(q5.peak_rate_ratio > 1.5);
    CHECK(q5.beyond_velocity_s > 1.5);
    CHECK(l.joints[0].beyond_position_s == 0);
    // The same run with the limits applied: the stop holds, the rate stays near its limit.
    Simulation limited(violating(true));
    limited.run();
    const LimitsMetrics& m = compute_summary(limited).limits;
    CHECK(m.enforced);
    CHECK(m.joints[4].beyond_position_s == 0);
    CHECK(m.joints[4].peak_rate_ratio < 1.1);
    CHECK(m.stop_impacts > 0);
    CHECK(limited.log().has("rotor_thrust"));
    CHECK_FALSE(sim.log().has("rotor_thrust"));  // the unlimited log keeps its columns
  }
  {
    // 2.5 kg grasped at 0.5 s: 4.5 kg needs 44 N, the four rotors give 34 N.
    Scenario s = ars::sim::testing::hover(2);
    s.events.push_back({0.5, 2.5});
    Simulation sim(s);
    sim.run();
    const LimitsMetrics l = compute_summary(sim).limits;
    CHECK(l.rotors_saturated_s > 0.5);
    CHECK(l.rotors_saturated_s <= 1.5 + 1e-9);  // only after the grasp
    for (const RotorMetrics& r : l.rotors) CHECK(r.saturated_s > 0.5);
  }
}
