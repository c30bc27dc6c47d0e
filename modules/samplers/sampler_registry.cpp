#include "modules/samplers/sampler_registry.hpp"

#include "modules/core/registry.hpp"
#include "modules/samplers/time_sampler.hpp"

namespace agi {
namespace {

using Entry = RegistryEntry<Sampler>;

std::unique_ptr<Sampler> makeTime(const ParamNode& /*no parameters*/) { return std::make_unique<TimeSampler>(); }

const std::array<Entry, 1> kSamplers{{
    {"time", "progress = time since the reference started", &makeTime},
}};

}  // namespace

std::unique_ptr<Sampler> makeSampler(const ParamNode& node) { return makeFromRegistry<Sampler>(kSamplers, node); }

}  // namespace agi
