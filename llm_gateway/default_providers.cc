#include "llm_gateway/default_providers.h"

#include <memory>

#include "llm_gateway/providers/openai.h"
#include "llm_gateway/providers/replay.h"

namespace uavfarm::gateway {

ProviderRegistry DefaultProviderRegistry() {
  ProviderRegistry registry;
  registry.Register("openai", [](const v1::ModelProfile& profile, const ProviderContext& c)
                                  -> absl::StatusOr<std::unique_ptr<Provider>> {
    return std::unique_ptr<Provider>(new OpenAiProvider(profile, c.api_key));
  });
  registry.Register("replay", [](const v1::ModelProfile&, const ProviderContext&)
                                  -> absl::StatusOr<std::unique_ptr<Provider>> {
    return std::unique_ptr<Provider>(new ReplayProvider());
  });
  return registry;
}

}  // namespace uavfarm::gateway
