// Broken on purpose: the API version matches, but the plugin was compiled against headers of
// another layout, as if BuildContext had one pointer more. Its registration sends those sizes,
// as the registration line of such a build would.
#include <array>

#include "core/framework/registry.h"

namespace {

class OtherLayout final : public counterpoise::PayloadEstimator {
 public:
  struct Config {
    template <class A>
    void Visit(A&) {}
  };
  explicit OtherLayout(const Config&) {}
  std::unique_ptr<counterpoise::ComponentState> AllocateState(const counterpoise::RunContext&) const override {
    return std::make_unique<counterpoise::ComponentState>();
  }
  counterpoise::PayloadEstimate Update(const counterpoise::EstimatorInput&,
                                       counterpoise::ComponentState&) const override {
    return {};
  }
};

std::array<counterpoise::AbiSize, counterpoise::kAbiTypeCount> OtherSizes() {
  std::array<counterpoise::AbiSize, counterpoise::kAbiTypeCount> sizes{};
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    sizes[i] = counterpoise::kAbiTypes[i];
    if (std::string(sizes[i].name) == "BuildContext") sizes[i].size += sizeof(void*);
  }
  return sizes;
}

const bool registered = [] {
  static const auto sizes = OtherSizes();
  counterpoise::detail::RegisterComponent<counterpoise::PayloadEstimator>(
      COUNTERPOISE_PLUGIN_API_VERSION, sizes.data(), sizes.size(),
      counterpoise::detail::MakeEntry<counterpoise::PayloadEstimator, OtherLayout>(
          "test_other_layout", "test plugin: headers of another layout"));
  return true;
}();

}  // namespace
