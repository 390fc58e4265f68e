// The providers the gateway library holds itself: "openai" (any OpenAI-compatible endpoint) and
// "replay" (the cache, never a model). A provider of its own library (the synthetic error model,
// llm_gateway/providers/synthetic) is registered by the program that assembles the gateway
// (RegisterSyntheticProvider), explicitly: a static registrar in a static library would be
// dropped by the linker when nothing else references its object.
#ifndef UAVFARM_LLM_GATEWAY_DEFAULT_PROVIDERS_H_
#define UAVFARM_LLM_GATEWAY_DEFAULT_PROVIDERS_H_

#include "llm_gateway/providers/provider.h"

namespace uavfarm::gateway {

// A registry holding "openai" and "replay".
ProviderRegistry DefaultProviderRegistry();

}  // namespace uavfarm::gateway

#endif  // UAVFARM_LLM_GATEWAY_DEFAULT_PROVIDERS_H_
