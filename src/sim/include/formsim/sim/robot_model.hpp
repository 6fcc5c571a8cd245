// RobotModel: what formsim made of a URDF, as immutable plain data (no Bullet, no urdfdom types).
// Built once by LoadRobotModel(); shared const by the physics world, `formsim model` and the renderer's scene.
// Frames: URDF link frames; "body" = a group of links joined by fixed joints, in the frame of its top link.
#pragma once
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace formsim::sim {

enum class ShapeType { kBox, kCylinder, kSphere, kConvexHull };

// A primitive or convex-hull shape in its own frame. Cylinders have their axis along local z (URDF).
struct Shape {
  ShapeType type = ShapeType::kBox;
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();  // full size [m] (box)
  double radius = 0.0;                                 // [m] (cylinder, sphere)
  double length = 0.0;                                 // [m] (cylinder)
  std::vector<Eigen::Vector3d> points;                 // hull vertices [m], scale applied (convex hull)
  std::string source;                                  // mesh file it came from, if any
};

// What a link or shape is for: drawing colours and default contact materials follow from it.
// Casters are links (other than drive wheels) whose collision geometry reaches within kCasterClearanceM
// of the ground when the robot stands on its wheels.
enum class BodyRole { kChassis, kWheel, kCaster, kOther };
inline constexpr double kCasterClearanceM = 0.01;
inline const char* RoleName(BodyRole r) {
  return r == BodyRole::kChassis ? "chassis" : r == BodyRole::kWheel ? "wheel" : r == BodyRole::kCaster ? "caster" : "other";
}

// A shape placed in a body frame, with its collision or drawing role.
struct PlacedShape {
  Shape shape;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // shape frame in the body frame
  std::string link;                                        // URDF link it belongs to
  BodyRole role = BodyRole::kOther;                        // role of that link
};

// Lowest z [m] of shape `s` placed by `pose` (shape frame -> target frame), exact for every shape type.
double LowestPointZ(const Shape& s, const Eigen::Isometry3d& pose);

enum class JointType { kRevolute, kContinuous, kPrismatic };

// A movable joint between two bodies (fixed joints are merged away).
struct Joint {
  std::string name;
  JointType type = JointType::kContinuous;
  int parent_body = 0;
  int child_body = 0;
  Eigen::Isometry3d parent_to_joint = Eigen::Isometry3d::Identity();  // child body frame at q = 0, in parent body frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();                    // unit axis in the child body frame
  double lower = 0.0, upper = 0.0;  // position limits [rad or m] (revolute, prismatic)
  double effort = 0.0;              // URDF <limit effort> [N·m or N]; 0 = not given
  double velocity = 0.0;            // URDF <limit velocity> [rad/s or m/s]; 0 = not given
  double damping = 0.0;             // URDF <dynamics damping> [N·m·s/rad]
  double friction = 0.0;            // URDF <dynamics friction> [N·m]
};

struct Body {
  std::string name;                 // its top link's name
  std::vector<std::string> links;   // URDF links merged into it
  int parent_joint = -1;            // index into RobotModel::joints; -1 for the root body
  double mass = 0.0;                // [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      // centre of mass in the body frame [m]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM, body-frame axes [kg·m²]
  std::vector<PlacedShape> collisions;                // in the body frame
  BodyRole role = BodyRole::kOther;
};

struct VisualShape {
  PlacedShape placed;                           // pose in the ROOT link frame at q = 0
  BodyRole role = BodyRole::kOther;
  Eigen::Vector4d rgba{0.5, 0.5, 0.5, 1.0};     // URDF material colour, grey when none
};

enum class WheelSide { kLeft, kRight };

struct Wheel {
  int joint = -1;          // index into RobotModel::joints
  std::string joint_name;
  WheelSide side = WheelSide::kLeft;
  double radius = 0.0;     // [m]
  double axis_sign = 1.0;  // +1 if a positive joint speed drives the robot forward
  Eigen::Vector3d center_in_root = Eigen::Vector3d::Zero();  // wheel centre in the root link frame [m]
};

// Where a motor limit came from, for reporting.
enum class LimitSource { kUrdf, kWorld, kDefault };

struct DriveModel {
  std::vector<Wheel> wheels;  // left wheels first, then right, each in joint-name order
  double wheel_radius = 0.0;  // [m], mean of the wheels (or override)
  double track = 0.0;         // distance between the left and right wheel centres [m] (or override)
  double max_torque = 0.0;    // per wheel [N·m]
  double max_speed = 0.0;     // per wheel [rad/s]
  double motor_lag = 0.0;     // first-order motor time constant [s]; 0 = none
  double max_acceleration = 0.0;  // limit on the motor's speed target slew [rad/s^2]; 0 = none
  LimitSource torque_source = LimitSource::kDefault;
  LimitSource speed_source = LimitSource::kDefault;
  bool radius_overridden = false, track_overridden = false;
  // The robot frame (what poses refer to): origin at the axle midpoint on the ground, axes of the root link.
  Eigen::Isometry3d root_to_robot = Eigen::Isometry3d::Identity();
};

struct RobotModel {
  std::string name;          // <robot name>
  std::string file;          // URDF path as given
  std::string root_link;
  std::vector<std::string> links;  // every URDF link, in name order
  std::vector<Body> bodies;        // [0] is the root body; parents before children
  std::vector<Joint> joints;       // movable joints, joints[b.parent_joint].child_body == b
  std::vector<VisualShape> visuals;
  double total_mass = 0.0;         // [kg]
  DriveModel drive;
  std::vector<std::string> warnings;  // formatted "file: warning: ..." lines
  // Transform of each body frame in the root frame at q = 0.
  std::vector<Eigen::Isometry3d> body_in_root;
};

}  // namespace formsim::sim
