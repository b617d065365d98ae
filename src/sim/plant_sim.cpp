// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/sim/plant_sim.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "omav_inspection/sim/mjcf_builder.h"
#include "omav_inspection/sim/seeded_stream.h"

namespace omav_inspection {
namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr const char* kXmlName = "omav_plant.xml";
constexpr std::uint64_t kRopeTremorStream = 0x726f706521212121ull;  // SeededStream purpose: rope tremor
constexpr double kDeg = 3.14159265358979323846 / 180.0;             // [rad/deg]
constexpr double kMinTremorSeparation = 0.125;  // [-] of the tremor band: closest two tremor frequencies
// Surface friction: the share of a contact point's slip velocity one step of friction may take out. Below 1 the
// friction never overshoots (a stick is a decaying slip, no reversal); Coulomb's mu N caps it while sliding.
constexpr double kFrictionSlipRemoval = 0.8;  // [-] per physics step

// Compiles the MJCF string through MuJoCo's virtual file system (no temporary file).
mjModel* compileXml(const std::string& xml) {
  auto vfs = std::make_unique<mjVFS>();  // ~2 MB of file tables: heap, not stack
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), kXmlName, static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("plant sim: cannot create the MJCF file in the MuJoCo VFS");
  const int index = mj_findFileVFS(vfs.get(), kXmlName);
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML(kXmlName, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (!m) throw std::invalid_argument(std::string("plant sim: MuJoCo refused the model: ") + error);
  return m;
}

Vector3 toVector(const mjtNum* v) { return Vector3(v[0], v[1], v[2]); }

Matrix3 toMatrix(const mjtNum* rowmajor) {
  Matrix3 R;
  R << rowmajor[0], rowmajor[1], rowmajor[2], rowmajor[3], rowmajor[4], rowmajor[5], rowmajor[6], rowmajor[7],
      rowmajor[8];
  return R;
}

}  // namespace

double Disturbance::scale(double t_s) const {
  const double tau = t_s - start_s;
  if (tau < 0.0) return 0.0;
  if (tau < ramp_s) return tau / ramp_s;  // ramp up (ramp_s > 0 here)
  if (tau < ramp_s + hold_s) return 1.0;
  if (tau < 2.0 * ramp_s + hold_s) return (2.0 * ramp_s + hold_s - tau) / ramp_s;  // ramp down
  return 0.0;
}

ActuatorState nominalHoverCommand(const VehicleModel& vehicle) {
  ActuatorState s;
  s.rotor_speed_rad_s.setConstant(
      std::sqrt(vehicle.mass_kg * vehicle.gravity_m_s2 / (kNumRotors * vehicle.thrust_coefficient_n_s2)));
  s.tilt_rad.setZero();
  return s;
}

PlantSim::PlantSim(const VehicleModel& vehicle, const PlantParams& params, const Scene& scene)
    : vehicle_(vehicle), params_(params), noise_(params.odometry_noise, params.seed) {
  vehicle_.validate();
  params_.validateFor(vehicle_);
  scene.validate();
  m_ = compileXml(buildMjcf(vehicle_, params_, scene));
  d_ = mj_makeData(m_);
  body_id_ = mj_name2id(m_, mjOBJ_BODY, kVehicleBodyName);
  tip_geom_id_ = mj_name2id(m_, mjOBJ_GEOM, kToolTipGeomName);
  if (body_id_ < 0 || tip_geom_id_ < 0 || m_->nv != 6) throw std::logic_error("plant sim: MJCF lacks the vehicle");
  dt_s_ = m_->opt.timestep;
  surface_friction_.assign(static_cast<std::size_t>(m_->ngeom), -1.0);
  for (const SceneSurface& surface : scene.surfaces) {
    const int g = mj_name2id(m_, mjOBJ_GEOM, surface.name.c_str());
    if (g < 0) throw std::logic_error("plant sim: MJCF lacks the scene surface '" + surface.name + "'");
    surface_friction_[static_cast<std::size_t>(g)] = surface.friction;
  }
  thrust_coefficient_ = params_.rotorThrustCoefficients(vehicle_);
  rotor_alpha_ = 1.0 - std::exp(-dt_s_ / params_.rotorTimeConstant_s(vehicle_));
  TiltServoParams servo;
  servo.dt_s = dt_s_;
  servo.rate_max_rad_s = params_.tiltRateMax_rad_s(vehicle_);
  servo.bandwidth_hz = params_.tilt_bandwidth_hz;
  servo.damping_ratio = params_.tilt_damping_ratio;
  servo.deadband_rad = params_.tilt_deadband_deg * kDeg;
  servo.min_rad = vehicle_.tilt_min_rad;
  servo.max_rad = vehicle_.tilt_max_rad;
  servos_ = TiltServos(servo);
  delay_steps_ = std::max(1L, std::lround(params_.commandDelay_s(vehicle_) / dt_s_));
  queue_.resize(static_cast<std::size_t>(delay_steps_ + 2));
  reset(scene.start_position_W_m, scene.start_yaw_rad, nominalHoverCommand(vehicle_));
}

PlantSim::~PlantSim() {
  mj_deleteData(d_);
  mj_deleteModel(m_);
}

void PlantSim::reset(const Vector3& position_W, double yaw_rad, const ActuatorState& actuators) {
  mj_resetData(m_, d_);
  const Quaternion q_WB(Eigen::AngleAxisd(yaw_rad, Vector3::UnitZ()));
  const int a = m_->jnt_qposadr[m_->body_jntadr[body_id_]];
  d_->qpos[a + 0] = position_W.x();
  d_->qpos[a + 1] = position_W.y();
  d_->qpos[a + 2] = position_W.z();
  d_->qpos[a + 3] = q_WB.w();
  d_->qpos[a + 4] = q_WB.x();
  d_->qpos[a + 5] = q_WB.y();
  d_->qpos[a + 6] = q_WB.z();
  mju_zero(d_->qvel, m_->nv);
  mj_forward(m_, d_);
  actual_ = clampCommand(actuators);
  active_ = actual_;
  servos_.reset(actual_.tilt_rad);  // at rest
  queue_head_ = queue_len_ = 0;
  clearDisturbances();
  rotor_fails_at_s_.fill(std::numeric_limits<double>::infinity());
  step_count_ = 0;
  target_time_s_ = 0.0;
  computeRotorLoads(bodyPosition_W(), bodyRotation_W(), loads_);
  disturbance_W_.setZero();
  drag_W_.setZero();
  R_WB_applied_ = bodyRotation_W();
  num_friction_next_ = num_friction_applied_ = 0;
  noise_.reset(params_.seed);
}

ActuatorState PlantSim::clampCommand(const ActuatorState& c) const {
  ActuatorState out;
  for (int i = 0; i < kNumRotors; ++i) {
    const double w = std::isfinite(c.rotor_speed_rad_s[i]) ? c.rotor_speed_rad_s[i] : vehicle_.rotor_speed_min_rad_s;
    out.rotor_speed_rad_s[i] = std::clamp(w, vehicle_.rotor_speed_min_rad_s, vehicle_.rotor_speed_max_rad_s);
  }
  for (int g = 0; g < kNumGroups; ++g) {
    const double t = std::isfinite(c.tilt_rad[g]) ? c.tilt_rad[g] : actual_.tilt_rad[g];
    out.tilt_rad[g] = std::clamp(t, vehicle_.tilt_min_rad, vehicle_.tilt_max_rad);
  }
  return out;
}

void PlantSim::setCommand(const ActuatorState& command) {
  const long activation = step_count_ + delay_steps_;
  const std::size_t cap = queue_.size();
  if (queue_len_ > 0) {
    QueuedCommand& newest = queue_[(queue_head_ + queue_len_ - 1) % cap];
    if (newest.activation_step == activation) {
      newest.command = clampCommand(command);
      return;
    }
  }
  if (queue_len_ == cap) {  // cannot happen with one command per step; keep the order anyway
    active_ = queue_[queue_head_].command;
    queue_head_ = (queue_head_ + 1) % cap;
    --queue_len_;
  }
  QueuedCommand& slot = queue_[(queue_head_ + queue_len_) % cap];
  slot.activation_step = activation;
  slot.command = clampCommand(command);
  ++queue_len_;
}

void PlantSim::step(double duration_s) {
  if (!(duration_s > 0.0)) return;
  target_time_s_ += duration_s;
  while ((static_cast<double>(step_count_) + 0.5) * dt_s_ < target_time_s_) physicsStep();
}

double PlantSim::time() const { return static_cast<double>(step_count_) * dt_s_; }

void PlantSim::activateDueCommands() {
  const std::size_t cap = queue_.size();
  while (queue_len_ > 0 && queue_[queue_head_].activation_step <= step_count_) {
    active_ = queue_[queue_head_].command;
    queue_head_ = (queue_head_ + 1) % cap;
    --queue_len_;
  }
}

namespace {
std::size_t checkedRotor(int rotor) {
  if (rotor < 0 || rotor >= kNumRotors)
    throw std::invalid_argument("plant: rotor = " + std::to_string(rotor) + " is not a rotor index (0..11)");
  return static_cast<std::size_t>(rotor);
}
}  // namespace

void PlantSim::failRotor(int rotor, double at_s) {
  const std::size_t i = checkedRotor(rotor);
  if (!std::isfinite(at_s)) throw std::invalid_argument("plant: rotor failure time must be finite");
  rotor_fails_at_s_[i] = at_s;
}

void PlantSim::restoreRotor(int rotor) {
  rotor_fails_at_s_[checkedRotor(rotor)] = std::numeric_limits<double>::infinity();
}

bool PlantSim::rotorFailed(int rotor) const {
  return rotor >= 0 && rotor < kNumRotors && time() >= rotor_fails_at_s_[static_cast<std::size_t>(rotor)];
}

void PlantSim::updateActuators() {
  // exact discretisation of dw/dt = (w_cmd - w) / tau over one step; a failed rotor spins down to 0
  const double t = time();
  for (int i = 0; i < kNumRotors; ++i) {
    const double target = t >= rotor_fails_at_s_[static_cast<std::size_t>(i)] ? 0.0 : active_.rotor_speed_rad_s[i];
    actual_.rotor_speed_rad_s[i] += rotor_alpha_ * (target - actual_.rotor_speed_rad_s[i]);
  }
  servos_.step(active_.tilt_rad);
  actual_.tilt_rad = servos_.angle_rad();
}

void PlantSim::physicsStep() {
  activateDueCommands();
  updateActuators();
  mj_step1(m_, d_);  // kinematics, collisions at the current state
  mju_zero(d_->qfrc_applied, m_->nv);
  const Vector3 p_WB = toVector(d_->xpos + 3 * body_id_);
  const Matrix3 R_WB = toMatrix(d_->xmat + 9 * body_id_);
  applyLoads(p_WB, R_WB);
  mj_step2(m_, d_);  // constraint forces and integration
  computeSurfaceFriction();
  ++step_count_;
}

// Coulomb friction of the scene surfaces (condim 1 in the MJCF: MuJoCo gives only their normal force). MuJoCo's
// own friction cone, at the tool's light push (1.8 N) and a slide of 0.1 m/s, resolved each touch as an impact:
// the friction that stops the slip within solref's time constant needs far more than mu N, the solver bought it
// with normal force, and the tip bounced off, touching one physics step in ten with 30 N (test: a free body in
// MuJoCo alone, any cone, impratio, solref or time step). Here, per contact of a vehicle geom with a surface:
// the force that takes kFrictionSlipRemoval of the contact point's slip out in one step (from the point's 2x2
// tangential inverse inertia), capped at mu N of the step just solved: sliding it is mu N against the slip,
// sticking it is what holds the point. Applied during the next step and reported in the ground-truth contact
// wrench.
void PlantSim::computeSurfaceFriction() {
  num_friction_next_ = 0;
  mjtNum jacp[3 * 6], jacr[3 * 6];
  mjtNum vel[6];  // rot:lin at the body's centre of mass, world orientation
  mj_objectVelocity(m_, d_, mjOBJ_BODY, body_id_, vel, 0);
  const Vector3 omega_W(vel[0], vel[1], vel[2]), v_com_W(vel[3], vel[4], vel[5]);
  const Vector3 com_W = toVector(d_->xipos + 3 * body_id_);
  for (int i = 0; i < d_->ncon && num_friction_next_ < kMaxFrictionContacts; ++i) {
    const mjContact& c = d_->contact[i];
    if (c.efc_address < 0) continue;
    const bool vehicle1 = m_->geom_bodyid[c.geom1] == body_id_, vehicle2 = m_->geom_bodyid[c.geom2] == body_id_;
    if (vehicle1 == vehicle2) continue;
    const double mu = surface_friction_[static_cast<std::size_t>(vehicle1 ? c.geom2 : c.geom1)];
    if (!(mu > 0.0)) continue;
    mjtNum f_C[6];
    mj_contactForce(m_, d_, i, f_C);
    const double normal_n = f_C[0];
    if (!(normal_n > 0.0)) continue;
    const Vector3 n_W(c.frame[0], c.frame[1], c.frame[2]);
    const Vector3 point_W = toVector(c.pos);
    const Vector3 v_W = v_com_W + omega_W.cross(point_W - com_W);
    const Vector3 slip_W = v_W - v_W.dot(n_W) * n_W;
    if (slip_W.norm() < 1e-9) continue;
    // the point's tangential inverse inertia A = T^T J M^-1 J^T T in the contact's tangent basis T (2x2: along
    // the two tangents the point is not equally heavy, the arm's lever makes it lighter across the pitch axis)
    const Vector3 t1(c.frame[3], c.frame[4], c.frame[5]), t2(c.frame[6], c.frame[7], c.frame[8]);
    mj_jac(m_, d_, jacp, jacr, point_W.data(), body_id_);
    mjtNum jt[2][6], minv_jt[2][6];
    for (int k = 0; k < 6; ++k) {
      jt[0][k] = jacp[k] * t1.x() + jacp[6 + k] * t1.y() + jacp[12 + k] * t1.z();
      jt[1][k] = jacp[k] * t2.x() + jacp[6 + k] * t2.y() + jacp[12 + k] * t2.z();
    }
    mj_solveM(m_, d_, minv_jt[0], jt[0], 2);
    Eigen::Matrix2d A;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        A(a, b) = 0.0;
        for (int k = 0; k < 6; ++k) A(a, b) += jt[a][k] * minv_jt[b][k];
      }
    if (!(A.determinant() > 0.0)) continue;
    // the force that takes kFrictionSlipRemoval of the slip out in one step; beyond mu N the point slides and
    // the friction is mu N against the slip (Coulomb)
    const Eigen::Vector2d slip_T(slip_W.dot(t1), slip_W.dot(t2));
    Eigen::Vector2d f_T = -kFrictionSlipRemoval / dt_s_ * A.ldlt().solve(slip_T);
    const double cap = mu * normal_n;
    if (f_T.norm() > cap) f_T = -cap * slip_T.normalized();
    SurfaceFriction& f = friction_next_[static_cast<std::size_t>(num_friction_next_++)];
    f.point_W = point_W;
    f.force_W = f_T.x() * t1 + f_T.y() * t2;
    f.on_tip = c.geom1 == tip_geom_id_ || c.geom2 == tip_geom_id_;
    f.surface_geom = vehicle1 ? c.geom2 : c.geom1;
  }
}

void PlantSim::computeRotorLoads(const Vector3& p_WB, const Matrix3& R_WB, RotorLoads& loads) const {
  for (int g = 0; g < kNumGroups; ++g) {
    const Vector3 axis_W = R_WB * vehicle_.thrustAxis_B(g, actual_.tilt_rad[g]);
    for (int r = 0; r < kRotorsPerGroup; ++r) {
      const int i = kRotorsPerGroup * g + r;
      const double w2 = actual_.rotor_speed_rad_s[i] * actual_.rotor_speed_rad_s[i];
      loads.force_W[i] = thrust_coefficient_[static_cast<std::size_t>(i)] * w2 * axis_W;
      // reaction torque of the spinning rotor on the body
      loads.torque_W[i] = -vehicle_.rotor_spin_direction[r] * vehicle_.drag_coefficient_nm_s2 * w2 * axis_W;
      loads.point_W[i] = p_WB + R_WB * vehicle_.rotorPosition_B(g, r, actual_.tilt_rad[g]);
    }
  }
}

void PlantSim::applyLoads(const Vector3& p_WB, const Matrix3& R_WB) {
  computeRotorLoads(p_WB, R_WB, loads_);
  for (int i = 0; i < kNumRotors; ++i)
    mj_applyFT(m_, d_, loads_.force_W[i].data(), loads_.torque_W[i].data(), loads_.point_W[i].data(), body_id_,
               d_->qfrc_applied);
  // body drag on the air-relative velocity of O_b (free joint: qvel[0:3] = world velocity of the body origin)
  const double t = time();
  const Vector3 wind_W = params_.wind_mean_W_m_s +
                         std::sin(kTwoPi * params_.wind_gust_frequency_hz * t) * params_.wind_gust_amplitude_W_m_s;
  const Vector3 v_air_W = toVector(d_->qvel) - wind_W;
  const Vector3 drag_W = -(params_.drag_linear_n_s_m + params_.drag_quadratic_n_s2_m2 * v_air_W.norm()) * v_air_W;
  const Vector3 zero = Vector3::Zero();
  mj_applyFT(m_, d_, drag_W.data(), zero.data(), p_WB.data(), body_id_, d_->qfrc_applied);
  drag_W_ << drag_W, Vector3::Zero();
  // the scene surfaces' friction, from the last step's contacts
  for (int k = 0; k < num_friction_next_; ++k) {
    SurfaceFriction& f = friction_next_[static_cast<std::size_t>(k)];
    mj_applyFT(m_, d_, f.force_W.data(), zero.data(), f.point_W.data(), body_id_, d_->qfrc_applied);
    friction_applied_[static_cast<std::size_t>(k)] = f;
  }
  num_friction_applied_ = num_friction_next_;
  // disturbances
  disturbance_W_.setZero();
  for (int k = 0; k < num_disturbances_; ++k) {
    const Disturbance& dist = disturbances_[k];
    applied_force_W_[k].setZero();
    const double s = dist.scale(t);
    if (s == 0.0) continue;
    Vector3 f_W, tau_W, point_W;
    if (dist.frame == Disturbance::kRope) {
      point_W = p_WB + R_WB * vehicle_.toolTip_B();
      const Vector3 rope_W = dist.anchor_W - point_W;  // tip to anchor
      const double length_m = rope_W.norm();
      const double tension_n = length_m > kRopeMinLength_m ? ropeTension_n(k, t) : 0.0;
      if (tension_n == 0.0) continue;
      f_W = (tension_n / length_m) * rope_W;
      tau_W.setZero();
    } else {
      const Matrix3 R = dist.frame == Disturbance::kBody ? R_WB : Matrix3::Identity();
      f_W = s * (R * dist.force);
      tau_W = s * (R * dist.torque);
      point_W = p_WB + R_WB * (dist.at_tool_tip ? vehicle_.toolTip_B() : dist.point_B);
    }
    mj_applyFT(m_, d_, f_W.data(), tau_W.data(), point_W.data(), body_id_, d_->qfrc_applied);
    applied_force_W_[k] = f_W;
    disturbance_W_.head<3>() += f_W;
    disturbance_W_.tail<3>() += tau_W + (point_W - p_WB).cross(f_W);
  }
  R_WB_applied_ = R_WB;
}

Vector3 PlantSim::bodyPosition_W() const { return toVector(d_->qpos + m_->jnt_qposadr[m_->body_jntadr[body_id_]]); }

Matrix3 PlantSim::bodyRotation_W() const {
  const mjtNum* q = d_->qpos + m_->jnt_qposadr[m_->body_jntadr[body_id_]] + 3;
  return Quaternion(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

OdometrySample PlantSim::groundTruth() const {
  OdometrySample s;
  s.t = time();
  const mjtNum* qpos = d_->qpos + m_->jnt_qposadr[m_->body_jntadr[body_id_]];
  const mjtNum* qvel = d_->qvel + m_->jnt_dofadr[m_->body_jntadr[body_id_]];
  s.position_W = toVector(qpos);
  s.q_WB = Quaternion(qpos[3], qpos[4], qpos[5], qpos[6]).normalized();
  // free joint: linear velocity of the body origin in world, angular velocity in the body frame
  s.velocity_B = s.q_WB.toRotationMatrix().transpose() * toVector(qvel);
  s.omega_B = toVector(qvel + 3);
  return s;
}

OdometrySample PlantSim::measureOdometry() { return noise_.apply(groundTruth(), 1.0 / params_.odometry_rate_hz); }

void PlantSim::drawTremor(const Disturbance& d, RopeTremor& tremor) {
  // Frequencies uniform in the band, redrawn (bounded) until no two are closer than a kMinTremorSeparation of it:
  // two nearly equal ones beat so slowly that the RMS over seconds departs from the long-run value.
  SeededStream stream(d.tremor_seed, kRopeTremorStream);
  const double width_hz = d.tremor_max_hz - d.tremor_min_hz;
  std::array<double, kRopeTremorComponents> f_hz{};
  for (int attempt = 0; attempt < 64; ++attempt) {
    for (double& f : f_hz) f = d.tremor_min_hz + width_hz * stream.uniform();
    bool separated = true;
    for (int i = 0; i < kRopeTremorComponents; ++i)
      for (int j = 0; j < i; ++j)
        separated = separated && std::abs(f_hz[i] - f_hz[j]) >= kMinTremorSeparation * width_hz;
    if (separated) break;
    if (attempt == 63)  // practically never ((3/4)^3 of the draws pass): evenly spread
      for (int i = 0; i < kRopeTremorComponents; ++i)
        f_hz[i] = d.tremor_min_hz + width_hz * (i + 0.5) / kRopeTremorComponents;
  }
  for (int c = 0; c < kRopeTremorComponents; ++c) {
    tremor.omega_rad_s[c] = kTwoPi * f_hz[c];
    tremor.phase_rad[c] = kTwoPi * stream.uniform();
  }
  // RMS of a sum of K unit-amplitude sinusoids of distinct frequencies: sqrt(K / 2)
  tremor.amplitude_n = d.tremor_rms_n * std::sqrt(2.0 / kRopeTremorComponents);
}

int PlantSim::addDisturbance(const Disturbance& d) {
  if (!d.force.allFinite() || !d.torque.allFinite() || !d.point_B.allFinite() || !std::isfinite(d.start_s) ||
      !(d.ramp_s >= 0.0) || !(d.hold_s >= 0.0) || !std::isfinite(d.ramp_s + d.hold_s))
    throw std::invalid_argument("plant sim: disturbance needs finite force, torque, point and ramp_s, hold_s >= 0");
  if (d.frame != Disturbance::kBody && d.frame != Disturbance::kWorld && d.frame != Disturbance::kRope)
    throw std::invalid_argument("plant sim: disturbance frame " + std::to_string(static_cast<int>(d.frame)) +
                                " is not kBody, kWorld or kRope");
  if (!d.anchor_W.allFinite() || !(d.tension_n >= 0.0) || !std::isfinite(d.tension_n) || !(d.tremor_rms_n >= 0.0) ||
      !std::isfinite(d.tremor_rms_n) || !(d.tremor_min_hz > 0.0) || !(d.tremor_max_hz >= d.tremor_min_hz) ||
      !std::isfinite(d.tremor_max_hz))
    throw std::invalid_argument(
        "plant sim: rope disturbance needs a finite anchor_W, tension_n = " + std::to_string(d.tension_n) +
        " >= 0, tremor_rms_n = " + std::to_string(d.tremor_rms_n) + " >= 0 and 0 < tremor_min_hz = " +
        std::to_string(d.tremor_min_hz) + " <= tremor_max_hz = " + std::to_string(d.tremor_max_hz) + " (finite)");
  if (num_disturbances_ >= kMaxDisturbances) throw std::length_error("plant sim: too many disturbances");
  const auto k = static_cast<std::size_t>(num_disturbances_);
  disturbances_[k] = d;
  applied_force_W_[k].setZero();
  RopeTremor& tremor = tremors_[k];
  tremor = RopeTremor();
  if (d.frame == Disturbance::kRope) drawTremor(d, tremor);
  return num_disturbances_++;
}

void PlantSim::clearDisturbances() { num_disturbances_ = 0; }

Vector3 PlantSim::disturbanceForce_W(int id) const {
  return id >= 0 && id < num_disturbances_ ? applied_force_W_[static_cast<std::size_t>(id)] : Vector3::Zero();
}

double PlantSim::ropeTension_n(int id, double t_s) const {
  if (id < 0 || id >= num_disturbances_) return 0.0;
  const Disturbance& d = disturbances_[static_cast<std::size_t>(id)];
  if (d.frame != Disturbance::kRope) return 0.0;
  const RopeTremor& tremor = tremors_[static_cast<std::size_t>(id)];
  double tremor_n = 0.0;
  for (int c = 0; c < kRopeTremorComponents; ++c)
    tremor_n += tremor.amplitude_n * std::sin(tremor.omega_rad_s[c] * t_s + tremor.phase_rad[c]);
  return d.scale(t_s) * std::max(0.0, d.tension_n + tremor_n);
}

Wrench PlantSim::disturbanceWrench_B() const {
  Wrench w;
  w << R_WB_applied_.transpose() * disturbance_W_.head<3>(), R_WB_applied_.transpose() * disturbance_W_.tail<3>();
  return w;
}

Wrench PlantSim::contactWrenchAt_W(const Vector3& point_W, bool tip_only) const {
  Wrench w = Wrench::Zero();
  for (int i = 0; i < d_->ncon; ++i) {
    const mjContact& c = d_->contact[i];
    if (c.efc_address < 0) continue;  // excluded or not in the constraint set
    const bool on1 = tip_only ? c.geom1 == tip_geom_id_ : m_->geom_bodyid[c.geom1] == body_id_;
    const bool on2 = tip_only ? c.geom2 == tip_geom_id_ : m_->geom_bodyid[c.geom2] == body_id_;
    if (on1 == on2) continue;
    mjtNum f_C[6];
    mj_contactForce(m_, d_, i, f_C);  // contact frame (rows of c.frame; normal first), force on geom2 from geom1
    const Matrix3 frame = toMatrix(c.frame);
    Vector3 force_W = frame.transpose() * toVector(f_C);
    Vector3 torque_W = frame.transpose() * toVector(f_C + 3);
    if (on1) {
      force_W = -force_W;
      torque_W = -torque_W;
    }
    w.head<3>() += force_W;
    w.tail<3>() += torque_W + (toVector(c.pos) - point_W).cross(force_W);
  }
  for (int k = 0; k < num_friction_applied_; ++k) {  // the surfaces' friction the last step applied
    const SurfaceFriction& f = friction_applied_[static_cast<std::size_t>(k)];
    if (tip_only && !f.on_tip) continue;
    w.head<3>() += f.force_W;
    w.tail<3>() += (f.point_W - point_W).cross(f.force_W);
  }
  return w;
}

Vector3 PlantSim::forceOnSurface_W(int surface_geom) const {
  Vector3 force_W = Vector3::Zero();
  for (int i = 0; i < d_->ncon; ++i) {
    const mjContact& c = d_->contact[i];
    if (c.efc_address < 0) continue;
    const bool vehicle1 = m_->geom_bodyid[c.geom1] == body_id_, vehicle2 = m_->geom_bodyid[c.geom2] == body_id_;
    if (vehicle1 == vehicle2 || (vehicle1 ? c.geom2 : c.geom1) != surface_geom) continue;
    mjtNum f_C[6];
    mj_contactForce(m_, d_, i, f_C);  // contact frame, force on geom2 from geom1
    const Vector3 on_geom2 = toMatrix(c.frame).transpose() * toVector(f_C);
    force_W += vehicle1 ? on_geom2 : Vector3(-on_geom2);  // on the surface: geom2 if the vehicle is geom1
  }
  for (int k = 0; k < num_friction_applied_; ++k) {  // the friction on the vehicle there, reacted by the surface
    const SurfaceFriction& f = friction_applied_[static_cast<std::size_t>(k)];
    if (f.surface_geom == surface_geom) force_W -= f.force_W;
  }
  return force_W;
}

int PlantSim::surfaceGeomId(const std::string& name) const {
  const int id = mj_name2id(m_, mjOBJ_GEOM, name.c_str());
  if (id < 0 || m_->geom_bodyid[id] == body_id_)
    throw std::invalid_argument("plant: the scene has no surface named '" + name + "'");
  return id;
}

Wrench PlantSim::contactWrench_T() const {
  // contacts and body pose of d_ both belong to the state at the start of the last step
  const Vector3 p_WB = toVector(d_->xpos + 3 * body_id_);
  const Matrix3 R_WT = toMatrix(d_->xmat + 9 * body_id_) * vehicle_.R_BT();
  const Vector3 tip_W = p_WB + toMatrix(d_->xmat + 9 * body_id_) * vehicle_.toolTip_B();
  const Wrench w_W = contactWrenchAt_W(tip_W, true);
  Wrench w_T;
  w_T << R_WT.transpose() * w_W.head<3>(), R_WT.transpose() * w_W.tail<3>();
  return w_T;
}

Wrench PlantSim::externalWrench_B() const {
  const Vector3 p_WB = toVector(d_->xpos + 3 * body_id_);
  const Wrench w_W = contactWrenchAt_W(p_WB, false) + disturbance_W_ + drag_W_;
  Wrench w_B;
  w_B << R_WB_applied_.transpose() * w_W.head<3>(), R_WB_applied_.transpose() * w_W.tail<3>();
  return w_B;
}

Wrench PlantSim::actuatorWrench_B() const {
  const Vector3 p_WB = bodyPosition_W();
  const Matrix3 R_WB = bodyRotation_W();
  RotorLoads loads;
  computeRotorLoads(p_WB, R_WB, loads);
  Vector3 force_W = Vector3::Zero(), torque_W = Vector3::Zero();
  for (int i = 0; i < kNumRotors; ++i) {
    force_W += loads.force_W[i];
    torque_W += loads.torque_W[i] + (loads.point_W[i] - p_WB).cross(loads.force_W[i]);
  }
  Wrench w_B;
  w_B << R_WB.transpose() * force_W, R_WB.transpose() * torque_W;
  return w_B;
}

Wrench PlantSim::modelErrorWrench_B() const {
  const Matrix3 R_WB = bodyRotation_W();
  const Vector3 down_B = -(R_WB.transpose() * Vector3::UnitZ());     // unit gravity direction in base_link
  const double weight_n = vehicle_.mass_kg * vehicle_.gravity_m_s2;  // the model's m g
  Wrench w;
  w.head<3>() = params_.mass_error * weight_n * down_B;
  w.tail<3>() = params_.com_offset_m.cross((1.0 + params_.mass_error) * weight_n * down_B);
  for (int g = 0; g < kNumGroups; ++g) {
    const double tilt = actual_.tilt_rad[g];
    const Vector3 axis_B = vehicle_.thrustAxis_B(g, tilt);
    for (int r = 0; r < kRotorsPerGroup; ++r) {
      const int i = kRotorsPerGroup * g + r;
      const double w2 = actual_.rotor_speed_rad_s[i] * actual_.rotor_speed_rad_s[i];
      const Vector3 df_B =
          (thrust_coefficient_[static_cast<std::size_t>(i)] - vehicle_.thrust_coefficient_n_s2) * w2 * axis_B;
      w.head<3>() += df_B;
      w.tail<3>() += vehicle_.rotorPosition_B(g, r, tilt).cross(df_B);
    }
  }
  return w;
}

void PlantSim::tofPose_W(Vector3& p_WC, Matrix3& R_WC) const {
  const Matrix3 R_WB = bodyRotation_W();
  p_WC = bodyPosition_W() + R_WB * vehicle_.tofPosition_B();
  R_WC = R_WB * vehicle_.R_BT();
}

}  // namespace omav_inspection
