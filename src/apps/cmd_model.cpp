// formsim model URDF [--json]: loads a URDF exactly as a run would and prints what formsim made of it.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

#include "command.hpp"
#include "formsim/sim/urdf_loader.hpp"

namespace formsim::apps {
namespace {

using Json = nlohmann::ordered_json;

const char* JointTypeName(sim::JointType t) {
  return t == sim::JointType::kContinuous ? "continuous" : t == sim::JointType::kRevolute ? "revolute" : "prismatic";
}
const char* SourceName(sim::LimitSource s) {
  return s == sim::LimitSource::kUrdf ? "urdf" : s == sim::LimitSource::kWorld ? "world" : "default";
}

Json ModelJson(const sim::RobotModel& m) {
  Json j;
  j["file"] = m.file;
  j["name"] = m.name;
  j["root_link"] = m.root_link;
  j["mass_total_kg"] = m.total_mass;
  j["links"] = m.links;
  Json joints = Json::array();
  for (const auto& jt : m.joints) {
    joints.push_back({{"name", jt.name},
                      {"type", JointTypeName(jt.type)},
                      {"parent", m.bodies[jt.parent_body].name},
                      {"child", m.bodies[jt.child_body].name},
                      {"axis", {jt.axis.x(), jt.axis.y(), jt.axis.z()}},
                      {"effort", jt.effort},
                      {"velocity", jt.velocity},
                      {"damping", jt.damping},
                      {"friction", jt.friction}});
  }
  j["joints"] = joints;
  Json bodies = Json::array();
  for (const auto& b : m.bodies)
    bodies.push_back({{"name", b.name}, {"links", b.links}, {"mass_kg", b.mass}, {"role", sim::RoleName(b.role)}});
  j["bodies"] = bodies;
  Json wheels = Json::array();
  for (const auto& w : m.drive.wheels)
    wheels.push_back({{"joint", w.joint_name},
                      {"side", w.side == sim::WheelSide::kLeft ? "left" : "right"},
                      {"radius_m", w.radius},
                      {"center_m", {w.center_in_root.x(), w.center_in_root.y(), w.center_in_root.z()}}});
  j["wheels"] = wheels;
  j["wheel_radius_m"] = m.drive.wheel_radius;
  j["track_m"] = m.drive.track;
  j["motor"] = {{"max_torque_nm", m.drive.max_torque},
                {"max_torque_source", SourceName(m.drive.torque_source)},
                {"max_speed_radps", m.drive.max_speed},
                {"max_speed_source", SourceName(m.drive.speed_source)}};
  const auto& t = m.drive.root_to_robot.translation();
  j["robot_frame_in_root_m"] = {t.x(), t.y(), t.z()};
  j["warnings"] = m.warnings;
  return j;
}

void PrintText(const sim::RobotModel& m) {
  std::printf("%s (robot '%s')\n", m.file.c_str(), m.name.c_str());
  std::printf("  root link     %s\n", m.root_link.c_str());
  std::printf("  links         %zu, merged into %zu bodies by fixed joints\n", m.links.size(), m.bodies.size());
  std::printf("  total mass    %.4f kg\n", m.total_mass);
  std::printf("  joints        %zu movable\n", m.joints.size());
  for (const auto& jt : m.joints)
    std::printf("    %-28s %-10s %s -> %s\n", jt.name.c_str(), JointTypeName(jt.type), m.bodies[jt.parent_body].name.c_str(),
                m.bodies[jt.child_body].name.c_str());
  std::printf("  drive wheels  %zu\n", m.drive.wheels.size());
  for (const auto& w : m.drive.wheels)
    std::printf("    %-28s %-5s radius %.4f m\n", w.joint_name.c_str(), w.side == sim::WheelSide::kLeft ? "left" : "right", w.radius);
  std::printf("  wheel radius  %.4f m%s\n", m.drive.wheel_radius, m.drive.radius_overridden ? " (override)" : "");
  std::printf("  track         %.4f m%s\n", m.drive.track, m.drive.track_overridden ? " (override)" : "");
  std::printf("  motor limits  %.4g N*m (%s), %.4g rad/s (%s)\n", m.drive.max_torque, SourceName(m.drive.torque_source),
              m.drive.max_speed, SourceName(m.drive.speed_source));
  for (const auto& b : m.bodies)
    if (b.role == sim::BodyRole::kCaster) std::printf("  caster        %s\n", b.name.c_str());
  if (!m.warnings.empty()) {
    std::printf("  warnings      %zu\n", m.warnings.size());
    for (const auto& w : m.warnings) std::printf("    %s\n", w.c_str());
  }
}

}  // namespace

void AddModelCommand(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("model", "Load a URDF exactly as a run would and print what formsim made of it");
  auto urdf = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto paths = std::make_shared<std::vector<std::string>>();
  cmd->add_option("URDF", *urdf, "URDF file")->required();
  cmd->add_flag("--json", *json, "Print JSON (root_link, mass_total_kg, wheels[joint, side, radius_m], track_m, ...)");
  cmd->add_option("--model-path", *paths, "Folder to resolve package:// and relative mesh URIs (repeatable; "
                                          "FORMSIM_MODEL_PATH is searched too)");
  cmd->footer("Exit codes: 0 loaded, 2 the URDF cannot be read or the robot cannot be driven.");
  cmd->callback([&ctx, urdf, json, paths] {
    sim::ModelOptions opt;
    opt.model_paths = *paths;
    const sim::RobotModel m = sim::LoadRobotModel(*urdf, opt);
    if (*json) std::cout << ModelJson(m).dump(2) << "\n";
    else PrintText(m);
    ctx.exit_code = kExitOk;
  });
}

}  // namespace formsim::apps
