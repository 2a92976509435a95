#include "check_robot_command.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "galileo/core/error.hpp"
#include "galileo/legged/robot_check.hpp"

namespace galileo::app {

int run_check_robot(const CheckRobotArgs& args) {
  using legged::ContactSpec;
  std::vector<ContactSpec> specs;
  if (!args.feet.empty() && !(args.radius >= 0)) throw Error("--radius must be at least 0 (m)");
  for (const std::string& f : args.feet) specs.push_back(ContactSpec::point(f, args.radius));
  if (!args.soles.empty() && !(args.half_length > 0 && args.half_width > 0))
    throw Error("--soles need a positive --half-length and --half-width (m)");
  for (const std::string& f : args.soles)
    specs.push_back(ContactSpec::flat(f, args.half_length, args.half_width));
  const legged::RobotModel robot = legged::RobotModel::load(args.model, specs);
  legged::RobotCheckOptions options;
  options.closed_loop = true;
  const std::vector<legged::RobotCheck> checks = legged::check_robot(robot, options);
  int failed = 0, warned = 0;
  for (const auto& c : checks) {
    failed += c.result == legged::RobotCheck::Result::kFail;
    warned += c.result == legged::RobotCheck::Result::kWarn;
  }
  if (args.json) {
    nlohmann::json out = {{"model", args.model},
                          {"robot", robot.name},
                          {"joints", robot.num_joints()},
                          {"contacts", robot.contacts.size()},
                          {"failed", failed},
                          {"warnings", warned},
                          {"checks", nlohmann::json::array()}};
    for (const auto& c : checks)
      out["checks"].push_back(
          {{"name", c.name}, {"result", legged::to_string(c.result)}, {"detail", c.detail}});
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf("%s: robot '%s', %d joints, %zu contacts\n", args.model.c_str(), robot.name.c_str(),
                robot.num_joints(), robot.contacts.size());
    for (const auto& c : checks)
      std::printf("  %s  %-32s %s\n", legged::to_string(c.result), c.name.c_str(),
                  c.detail.c_str());
    std::printf("%d failed, %d warnings\n", failed, warned);
  }
  return failed > 0 ? 1 : 0;
}

}  // namespace galileo::app
