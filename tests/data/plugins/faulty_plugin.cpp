// FaultyController (faulty_controller.hpp) as a plug-in: params fault (a Fault number), robot (its index)
// and step (the control step on which it breaks the contract). tests/integration/controller_boundary_test.sh.
#include <stdexcept>

#include "faulty_controller.hpp"
#include "formsim/control/plugin_api.hpp"

namespace {

class FaultyPlugin final : public formsim::control::RobotController {
 public:
  FaultyPlugin(const formsim::control::RobotTask& task, const formsim::control::PluginParams& params)
      : inner_(task, Get(params, "fault"), static_cast<int>(Number(params, "robot")),
               static_cast<long long>(Number(params, "step"))) {}
  int MaxRounds() const override { return inner_.MaxRounds(); }
  bool Begin(const formsim::control::ControlInput& in, formsim::control::Message& out) override { return inner_.Begin(in, out); }
  formsim::control::RoundOutput Round(int r, std::span<const formsim::control::Heard> heard,
                                      formsim::control::Message& out) override {
    return inner_.Round(r, heard, out);
  }
  formsim::control::Command Decide() override { return inner_.Decide(); }
  formsim::control::Figures Report() const override { return inner_.Report(); }

 private:
  static double Number(const formsim::control::PluginParams& p, const char* key) {
    const auto it = p.find(key);
    if (it == p.end()) throw std::invalid_argument(std::string("missing parameter '") + key + "'");
    return it->second;
  }
  static formsim::test_support::Fault Get(const formsim::control::PluginParams& p, const char* key) {
    const double f = Number(p, key);
    if (f < 0 || f >= static_cast<double>(formsim::test_support::Fault::kCount))
      throw std::invalid_argument("fault must be a Fault number");
    return static_cast<formsim::test_support::Fault>(static_cast<int>(f));
  }
  formsim::test_support::FaultyController inner_;
};

}  // namespace

FORMSIM_REGISTER_CONTROLLER(FaultyPlugin)
