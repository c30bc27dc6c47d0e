#pragma once
// Registry of estimators by `type:` (DESIGN.md: one explicit registry per module kind).
#include <memory>

#include "modules/core/params.hpp"
#include "modules/core/quadrotor.hpp"
#include "modules/estimators/estimator.hpp"

namespace agi {

/// Builds the estimator named by node["type"]; unknown types and keys are ConfigErrors.
std::unique_ptr<Estimator> makeEstimator(const ParamNode& node, const QuadrotorModel& model);

}  // namespace agi
