// Differentiation on the expression graph. Both modes create their results as nodes of the
// same hash-consed graph, so a derivative shares every subexpression it has in common with
// the function and with other derivatives, and structural zeros propagate (a node that does
// not depend on the seeded variables has a zero derivative without any node being made).
#pragma once

#include "symbolic/graph.hpp"

#include <unordered_map>
#include <vector>

namespace ars::gen::sym {

// Forward mode: the directional derivative of each output, where the leaf variable v moves
// with velocity seeds.at(v) (leaves absent from seeds are held constant).
std::vector<Id> forward_derivative(Graph& g, const std::vector<Id>& outputs,
                                   const std::unordered_map<Id, Id>& seeds);

// Reverse mode (adjoint): the gradient of the scalar `output` with respect to each of `wrt`
// (leaf variables), in one sweep from the output back to the leaves (Baur-Strassen: a small
// constant times the cost of the function, whatever the number of variables).
std::vector<Id> gradient(Graph& g, Id output, const std::vector<Id>& wrt);

// Reverse mode from intermediate nodes whose adjoints are known in closed form: returns
// sum_s seeds[s].second * d(seeds[s].first)/d(wrt). For f = F(y(x)) with y the seeded nodes
// and dF/dy given, this is df/dx without differentiating through F.
std::vector<Id> gradient(Graph& g, const std::vector<std::pair<Id, Id>>& seeds,
                         const std::vector<Id>& wrt);

}  // namespace ars::gen::sym
