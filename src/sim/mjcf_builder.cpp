// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/sim/mjcf_builder.h"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace omav_inspection {
namespace {

constexpr double kHullRadius_m = 0.12;      // [m] assumption: central hull (electronics, batteries)
constexpr double kHullHalfHeight_m = 0.05;  // [m] assumption
constexpr double kArmRadius_m = 0.012;      // [m] assumption: carbon tube of the tool arm
constexpr double kLegRadius_m = 0.01;       // [m] assumption: landing-gear tube
constexpr double kFootRadius_m = 0.2;       // [m] assumption: feet on a circle of this radius about z_b
constexpr double kVehicleFriction = 0.1;    // [-] unused in practice: the scene geoms have priority

// Full-precision number formatting for MJCF attributes.
class Xml {
 public:
  Xml() { s_ << std::setprecision(17); }
  Xml& operator<<(const char* t) {
    s_ << t;
    return *this;
  }
  Xml& operator<<(const std::string& t) {
    s_ << t;
    return *this;
  }
  Xml& operator<<(double v) {
    s_ << v;
    return *this;
  }
  Xml& operator<<(char c) {
    s_ << c;
    return *this;
  }
  Xml& operator<<(int v) {
    s_ << v;
    return *this;
  }
  Xml& operator<<(const Vector3& v) {
    s_ << v.x() << ' ' << v.y() << ' ' << v.z();
    return *this;
  }
  Xml& operator<<(const Quaternion& q) {  // MuJoCo order: w x y z
    s_ << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z();
    return *this;
  }
  std::string str() const { return s_.str(); }

 private:
  std::ostringstream s_;
};

void writeOptions(Xml& x, const VehicleModel& vehicle, const PlantParams& params) {
  x << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n";
  // Euler with mj_step1/mj_step2 so the applied forces see the current kinematics; elliptic friction cones.
  x << "  <option timestep=\"" << params.physics_dt_s << "\" gravity=\"0 0 " << -vehicle.gravity_m_s2
    << "\" integrator=\"Euler\" cone=\"elliptic\" impratio=\"1\" density=\"0\" viscosity=\"0\"/>\n";
  x << "  <size nconmax=\"200\" njmax=\"1000\"/>\n";
}

void writeContactDefaults(Xml& x, const PlantParams& params) {
  x << "  <default>\n";
  x << "    <geom condim=\"3\" solref=\"" << params.contact_time_constant_s << ' ' << params.contact_damping_ratio
    << "\" solimp=\"0.95 0.99 0.001 0.5 2\" margin=\"0\"/>\n";
  x << "  </default>\n";
}

void writeVehicle(Xml& x, const VehicleModel& v, const PlantParams& p) {
  const double mass = v.mass_kg * (1.0 + p.mass_error);
  const Vector3 inertia = v.inertia_kg_m2 * (1.0 + p.inertia_error);
  x << "    <body name=\"" << kVehicleBodyName << "\" pos=\"0 0 0\">\n";
  x << "      <freejoint name=\"root\"/>\n";
  // Diagonal inertia about the true COM, axes parallel to base_link.
  x << "      <inertial pos=\"" << p.com_offset_m << "\" mass=\"" << mass << "\" diaginertia=\"" << inertia << "\"/>\n";
  const char* fr = "\" friction=\"";
  x << "      <geom name=\"hull\" type=\"cylinder\" size=\"" << kHullRadius_m << ' ' << kHullHalfHeight_m << fr
    << kVehicleFriction << " 0.005 0.0001\" rgba=\"0.3 0.3 0.3 1\"/>\n";
  // A disc of radius r at axial offset a from the tilt axis stays inside the sphere of radius sqrt(r^2 + a^2).
  const double rotor_sphere = std::hypot(v.rotor_radius_m, v.rotor_axial_offset_m);
  for (int g = 0; g < kNumGroups; ++g) {
    x << "      <geom name=\"rotor_group_" << g << "\" type=\"sphere\" size=\"" << rotor_sphere << "\" pos=\""
      << v.groupPosition_B(g) << fr << kVehicleFriction << " 0.005 0.0001\" rgba=\"0.2 0.4 0.8 0.3\"/>\n";
    x << "      <site name=\"group_" << g << "\" pos=\"" << v.groupPosition_B(g) << "\" size=\"0.01\"/>\n";
  }
  // Landing gear: three legs from the hull's underside to feet between the rotor groups (azimuths 0, 120, 240
  // deg put a foot under the tool arm's root, clear of the groups at 30, 90, ...); a capsule's lowest point is
  // its end minus its radius, so the feet stand kLandingGearHeight_m below O_b.
  for (int leg = 0; leg < 3; ++leg) {
    const double azimuth = leg * 2.0 * M_PI / 3.0;
    const Vector3 dir(std::cos(azimuth), std::sin(azimuth), 0.0);
    const Vector3 top = 0.5 * kHullRadius_m * dir - Vector3(0, 0, kHullHalfHeight_m);
    const Vector3 foot = kFootRadius_m * dir - Vector3(0, 0, kLandingGearHeight_m - kLegRadius_m);
    x << "      <geom name=\"leg_" << leg << "\" type=\"capsule\" size=\"" << kLegRadius_m << "\" fromto=\"" << top
      << ' ' << foot << fr << kVehicleFriction << " 0.005 0.0001\" rgba=\"0.3 0.3 0.3 1\"/>\n";
  }
  // Arm: from O_b to just before the tip sphere.
  const Vector3 z_t = v.R_BT().col(2);
  const Vector3 arm_end = (v.tool_length_m - v.tool_tip_radius_m - 0.005) * z_t;
  x << "      <geom name=\"tool_arm\" type=\"capsule\" size=\"" << kArmRadius_m << "\" fromto=\"" << Vector3::Zero()
    << ' ' << arm_end << fr << kVehicleFriction << " 0.005 0.0001\" rgba=\"0.1 0.1 0.1 1\"/>\n";
  x << "      <geom name=\"" << kToolTipGeomName << "\" type=\"sphere\" size=\"" << v.tool_tip_radius_m << "\" pos=\""
    << v.toolTip_B() << fr << kVehicleFriction << " 0.005 0.0001\" rgba=\"0.9 0.1 0.1 1\"/>\n";
  x << "      <site name=\"tof\" pos=\"" << v.tofPosition_B() << "\" quat=\"" << Quaternion(v.R_BT())
    << "\" size=\"0.01\"/>\n";
  x << "    </body>\n";
}

void writeScene(Xml& x, const Scene& scene) {
  // priority 1: the scene geom's friction, condim and solref decide each contact with the vehicle.
  if (scene.ground) {
    x << "    <geom name=\"ground\" type=\"plane\" size=\"0 0 1\" priority=\"1\" friction=\"" << scene.ground_friction
      << " 0.005 0.0001\" rgba=\"0.6 0.6 0.6 1\"/>\n";
  }
  for (const SceneSurface& s : scene.surfaces) {
    if (s.name == "hull" || s.name == "tool_arm" || s.name == kToolTipGeomName || s.name.rfind("rotor_group_", 0) == 0)
      throw std::invalid_argument("scene '" + scene.name + "': surface name '" + s.name + "' is a vehicle geom's");
    const bool box = s.type == SceneSurface::Type::kBox;
    x << "    <geom name=\"" << s.name << "\" type=\"" << (box ? "box" : "cylinder") << "\" pos=\"" << s.position_W_m
      << "\" quat=\"" << Quaternion(s.R_WS()).normalized() << "\" size=\"";
    if (box) {
      x << s.size_m;
    } else {
      x << s.size_m.x() << ' ' << s.size_m.y();
    }
    // condim 1: MuJoCo resolves only the normal force; the plant applies the surface's Coulomb friction itself
    // (PlantSim::computeSurfaceFriction): MuJoCo's friction cone turned a light sliding contact into impacts
    x << "\" priority=\"1\" condim=\"1\" friction=\"" << s.friction << " 0.005 0.0001\" rgba=\"0.8 0.8 0.75 1\"/>\n";
  }
}

}  // namespace

std::string buildMjcf(const VehicleModel& vehicle, const PlantParams& params, const Scene& scene) {
  Xml x;
  x << "<mujoco model=\"omav_plant_" << scene.name << "\">\n";
  writeOptions(x, vehicle, params);
  writeContactDefaults(x, params);
  x << "  <worldbody>\n";
  writeScene(x, scene);
  writeVehicle(x, vehicle, params);
  x << "  </worldbody>\n";
  x << "</mujoco>\n";
  return x.str();
}

}  // namespace omav_inspection
