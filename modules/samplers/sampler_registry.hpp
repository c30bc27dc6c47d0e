#pragma once
// Registry of samplers by `type:`.
#include <memory>

#include "modules/core/params.hpp"
#include "modules/samplers/sampler.hpp"

namespace agi {

std::unique_ptr<Sampler> makeSampler(const ParamNode& node);

}  // namespace agi
