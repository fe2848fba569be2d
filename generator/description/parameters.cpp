#include "description/parameters.hpp"

namespace ars::gen {

int num_parameters(const Model& model) {
  return kParamsPerBody * (1 + static_cast<int>(model.links.size())) + 2;
}
const std::vector<std::string>& body_parameter_fields() {
  static const std::vector<std::string> fields = {"m",   "mcx", "mcy", "mcz", "Ixx",
                                                  "Ixy", "Ixz", "Iyy", "Iyz", "Izz"};
  return fields;
}

ParameterLayout parameter_layout(const Model& model) {
  ParameterLayout l;
  l.num_bodies = 1 + static_cast<int>(model.links.size());
  l.body_first = 0;
  l.body_stride = kParamsPerBody;
  l.payload_mass = payload_parameter_index(model);
  l.gravity = gravity_parameter_index(model);
  return l;
}

int body_parameter_index(const Model& model, int body) {
  const ParameterLayout l = parameter_layout(model);
  return l.body_first + body * l.body_stride;
}

int payload_parameter_index(const Model& model) { return num_parameters(model) - 2; }
int gravity_parameter_index(const Model& model) { return num_parameters(model) - 1; }

void body_parameters(const Inertia& inertia, double* block) {
  const double m = inertia.mass;
  const Eigen::Vector3d& c = inertia.com;
  // Parallel axis theorem: inertia about the body-frame origin.
  const Eigen::Matrix3d I_o =
      inertia.I_com + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  block[0] = m;
  block[1] = m * c.x();
  block[2] = m * c.y();
  block[3] = m * c.z();
  block[4] = I_o(0, 0);
  block[5] = I_o(0, 1);
  block[6] = I_o(0, 2);
  block[7] = I_o(1, 1);
  block[8] = I_o(1, 2);
  block[9] = I_o(2, 2);
}

std::vector<double> default_parameters(const Model& model) {
  std::vector<double> theta(num_parameters(model));
  body_parameters(model.base.inertia, theta.data() + body_parameter_index(model, 0));
  for (size_t i = 0; i < model.links.size(); ++i)
    body_parameters(model.links[i].inertia,
                    theta.data() + body_parameter_index(model, static_cast<int>(i) + 1));
  theta[payload_parameter_index(model)] = model.payload_mass;
  theta[gravity_parameter_index(model)] = model.gravity;
  return theta;
}

std::vector<std::string> parameter_names(const Model& model) {
  std::vector<std::string> names;
  auto add_body = [&](const std::string& body) {
    for (const std::string& field : body_parameter_fields()) names.push_back(body + "." + field);
  };
  add_body(model.base.name);
  for (const Body& link : model.links) add_body(link.name);
  names.push_back("payload.m");
  names.push_back("gravity");
  return names;
}

}  // namespace ars::gen
