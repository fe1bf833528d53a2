#include "topspin/ros/converters.h"

#include <cmath>

#include <Eigen/Cholesky>

#include "topspin/io/printable.h"

namespace topspin {
namespace bridge {

namespace {

/// A message with x, y, z fields (geometry_msgs Point, Vector3) of an Eigen vector.
template <typename Msg>
Msg xyzMsg(const Eigen::Vector3d& v) {
  Msg m;
  m.x = v.x();
  m.y = v.y();
  m.z = v.z();
  return m;
}

}  // namespace

geometry_msgs::Point toPointMsg(const Eigen::Vector3d& v) {
  return xyzMsg<geometry_msgs::Point>(v);
}
geometry_msgs::Vector3 toVector3Msg(const Eigen::Vector3d& v) {
  return xyzMsg<geometry_msgs::Vector3>(v);
}

namespace {

template <int N, typename Array>
Eigen::Matrix<double, N, N> matFrom(const Array& a) {
  Eigen::Matrix<double, N, N> m;
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) m(r, c) = a[r * N + c];
  return m;
}

template <int N, typename Array>
void matTo(const Eigen::Matrix<double, N, N>& m, Array* a) {
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) (*a)[r * N + c] = m(r, c);
}

Eigen::Vector3d eig(const geometry_msgs::Point& p) { return Eigen::Vector3d(p.x, p.y, p.z); }
Eigen::Vector3d eig(const geometry_msgs::Vector3& p) { return Eigen::Vector3d(p.x, p.y, p.z); }

/// "" when symmetric and positive (semi-)definite with finite entries.
template <int N>
std::string checkCovariance(const Eigen::Matrix<double, N, N>& m, const std::string& name,
                            bool strict) {
  if (!m.allFinite()) return name + " has a non-finite entry";
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + m.cwiseAbs().maxCoeff()))
    return name + " is not symmetric";
  Eigen::LDLT<Eigen::Matrix<double, N, N>> ldlt(m);
  if (ldlt.info() != Eigen::Success) return name + " is not positive definite";
  const auto d = ldlt.vectorD();
  for (int i = 0; i < N; ++i)
    if (strict ? !(d(i) > 0) : !(d(i) >= 0)) return name + " is not positive definite";
  return "";
}

}  // namespace

ros::Time toRosTime(double t) {
  ros::Time r;
  r.fromSec(std::max(0.0, t));
  return r;
}

double toSec(const ros::Time& t) { return t.toSec(); }

topspin::BallObservation toMsg(const Observation& o, const std::string& source) {
  topspin::BallObservation m;
  m.header.stamp = toRosTime(o.t);
  m.header.frame_id = o.frame;
  m.position = toPointMsg(o.p);
  matTo<3>(o.R, &m.position_covariance);
  m.source = source;
  return m;
}

std::string fromMsg(const topspin::BallObservation& m, Observation* o) {
  if (m.header.stamp.isZero()) return "header.stamp is zero";
  if (m.header.frame_id.empty()) return "header.frame_id is empty";
  const Eigen::Vector3d p = eig(m.position);
  if (!p.allFinite()) return "position has a non-finite coordinate";
  const Eigen::Matrix3d R = matFrom<3>(m.position_covariance);
  const std::string err = checkCovariance<3>(R, "position_covariance", true);
  if (!err.empty()) return err;
  if (m.pixel_u.size() != m.pixel_v.size() ||
      (!m.camera_frames.empty() && m.camera_frames.size() != m.pixel_u.size()))
    return "pixel_u, pixel_v and camera_frames differ in length";
  o->t = toSec(m.header.stamp);
  o->p = p;
  o->R = R;
  o->frame = m.header.frame_id;
  return "";
}

topspin::BallState toMsg(const physics::BallState& s, const estimation::StateCovariance& cov,
                         const StateInfo& info, const std::string& frame) {
  topspin::BallState m;
  m.header.stamp = toRosTime(s.t);
  m.header.frame_id = frame;
  m.position = toPointMsg(s.p);
  m.velocity = toVector3Msg(s.v);
  m.spin = toVector3Msg(s.w);
  m.spin_valid = info.spin_valid;
  matTo<estimation::kStateSize>(cov, &m.covariance);
  m.phase = info.phase;
  m.trajectory_id = info.trajectory_id;
  m.bounces = info.bounces;
  m.nis = info.nis;
  return m;
}

std::string fromMsg(const topspin::BallState& m, physics::BallState* s,
                    estimation::StateCovariance* cov, StateInfo* info) {
  if (m.header.frame_id.empty()) return "header.frame_id is empty";
  const Eigen::Vector3d p = eig(m.position), v = eig(m.velocity), w = eig(m.spin);
  if (!p.allFinite()) return "position has a non-finite coordinate";
  if (!v.allFinite()) return "velocity has a non-finite coordinate";
  if (!w.allFinite()) return "spin has a non-finite coordinate";
  const estimation::StateCovariance P = matFrom<estimation::kStateSize>(m.covariance);
  const std::string err = checkCovariance<estimation::kStateSize>(P, "covariance", false);
  if (!err.empty()) return err;
  if (m.phase > topspin::BallState::PHASE_AFTER_BOUNCE) return "phase is not a known value";
  s->t = toSec(m.header.stamp);
  s->p = p;
  s->v = v;
  s->w = w;
  *cov = P;
  info->trajectory_id = m.trajectory_id;
  info->bounces = m.bounces;
  info->phase = m.phase;
  info->spin_valid = m.spin_valid;
  info->nis = m.nis;
  return "";
}

topspin::BrandObservation toMsg(const BrandReading& b) {
  topspin::BrandObservation m;
  m.header.stamp = toRosTime(b.t);
  m.header.frame_id = b.camera_frame;
  m.direction = toVector3Msg(b.direction);
  m.direction_frame = b.direction_frame;
  m.pixel_u = b.pixel_u;
  m.pixel_v = b.pixel_v;
  m.ball_u = b.ball_u;
  m.ball_v = b.ball_v;
  m.ball_radius_px = b.ball_radius_px;
  m.confidence = b.confidence;
  return m;
}

std::string fromMsg(const topspin::BrandObservation& m, BrandReading* b) {
  if (m.header.stamp.isZero()) return "header.stamp is zero";
  if (m.header.frame_id.empty()) return "header.frame_id is empty";
  if (m.direction_frame.empty()) return "direction_frame is empty";
  const Eigen::Vector3d d = eig(m.direction);
  if (!d.allFinite()) return "direction has a non-finite coordinate";
  if (std::abs(d.norm() - 1.0) > 1e-3) return "direction is not a unit vector";
  if (!std::isfinite(m.pixel_u) || !std::isfinite(m.pixel_v)) return "pixel_u/pixel_v not finite";
  if (!std::isfinite(m.ball_u) || !std::isfinite(m.ball_v)) return "ball_u/ball_v not finite";
  if (!(m.ball_radius_px > 0.0 && std::isfinite(m.ball_radius_px)))
    return "ball_radius_px is not positive";
  if (!(m.confidence >= 0.0 && m.confidence <= 1.0)) return "confidence is not in [0, 1]";
  b->t = toSec(m.header.stamp);
  b->camera_frame = m.header.frame_id;
  b->direction = d.normalized();
  b->direction_frame = m.direction_frame;
  b->pixel_u = m.pixel_u;
  b->pixel_v = m.pixel_v;
  b->ball_u = m.ball_u;
  b->ball_v = m.ball_v;
  b->ball_radius_px = m.ball_radius_px;
  b->confidence = m.confidence;
  return "";
}

topspin::BallSpin toMsg(const Spin& s, const std::string& frame) {
  topspin::BallSpin m;
  m.header.stamp = toRosTime(s.t);
  m.header.frame_id = frame;
  m.spin = toVector3Msg(s.w);
  matTo<3>(s.cov, &m.spin_covariance);
  m.method = s.method;
  m.confidence = s.confidence;
  m.trajectory_id = s.trajectory_id;
  return m;
}

std::string fromMsg(const topspin::BallSpin& m, Spin* s) {
  if (m.header.frame_id.empty()) return "header.frame_id is empty";
  const Eigen::Vector3d w = eig(m.spin);
  if (!w.allFinite()) return "spin has a non-finite coordinate";
  if (w.norm() > 2000.0) return "spin is above 2000 rad/s";
  const Eigen::Matrix3d C = matFrom<3>(m.spin_covariance);
  const std::string err = checkCovariance<3>(C, "spin_covariance", true);
  if (!err.empty()) return err;
  if (m.method > topspin::BallSpin::METHOD_GIVEN) return "method is not a known value";
  if (!(m.confidence >= 0.0 && m.confidence <= 1.0)) return "confidence is not in [0, 1]";
  s->t = toSec(m.header.stamp);
  s->w = w;
  s->cov = C;
  s->method = m.method;
  s->confidence = m.confidence;
  s->trajectory_id = m.trajectory_id;
  return "";
}

topspin::PredictedTrajectory toMsg(const estimation::Prediction& p,
                                   const topspin::BallState& start,
                                   const physics::HitPlane& plane, const std::string& frame) {
  topspin::PredictedTrajectory m;
  m.header.stamp = start.header.stamp;
  m.header.frame_id = frame;
  m.trajectory_id = start.trajectory_id;
  m.start = start;
  m.positions.reserve(p.arc.size());
  m.times.reserve(p.arc.size());
  for (const auto& s : p.arc) {
    m.positions.push_back(toPointMsg(s.p));
    m.times.push_back(toRosTime(s.t));
  }
  const estimation::StateCovariance zero = estimation::StateCovariance::Zero();
  StateInfo info;
  info.trajectory_id = start.trajectory_id;
  info.spin_valid = start.spin_valid;
  m.has_bounce = p.has_bounce;
  m.bounce_on_table = p.bounce_on_table;
  if (p.has_bounce) {
    estimation::StateCovariance c = zero;
    c.topLeftCorner<3, 3>() = p.bounce_cov;
    m.bounce = toMsg(p.bounce, c, info, frame);
    matTo<3>(p.bounce_cov, &m.bounce_covariance);
    m.bounce_time_sigma = p.bounce_time_sigma;
  }
  m.has_hit = p.has_hit;
  if (p.has_hit) {
    estimation::StateCovariance c = zero;
    c.topLeftCorner<3, 3>() = p.hit_cov;
    info.phase = topspin::BallState::PHASE_AFTER_BOUNCE;
    m.hit = toMsg(p.hit, c, info, frame);
    matTo<3>(p.hit_cov, &m.hit_covariance);
    m.hit_time_sigma = p.hit_time_sigma;
  }
  m.net_contact_probability = p.net.contact_probability;
  m.stopped_at_net = p.stopped_at_net;
  m.plane_axis = plane.axis == physics::HitPlane::Axis::kX ? topspin::PredictedTrajectory::PLANE_X
                                                           : topspin::PredictedTrajectory::PLANE_Z;
  m.plane_value = plane.value;
  return m;
}

topspin::ReboundParameters toMsg(const rebound::ReboundParams& p, int samples, double rms,
                                 bool learnt, double stamp) {
  topspin::ReboundParameters m;
  m.header.stamp = toRosTime(stamp);
  m.header.frame_id = "table";
  m.model = rebound::toString(p.kind);
  m.restitution = p.restitution;
  m.friction = p.friction;
  const double b[10] = {p.b1.x(), p.b1.y(), p.b2.x(), p.b2.y(), p.b3,
                        p.b4.x(), p.b4.y(), p.b5.x(), p.b5.y(), p.b6};
  for (int i = 0; i < 10; ++i) m.linear_coefficients[i] = b[i];
  m.samples = samples;
  m.rms_residual = rms;
  m.learnt = learnt;
  return m;
}

std::string fromMsg(const topspin::ReboundParameters& m, rebound::ReboundParams* p) {
  rebound::ReboundParams q = *p;
  if (!rebound::parseReboundKind(m.model, &q.kind))
    return "model '" + io::printable(m.model) + "' is unknown";  // no raw bytes echoed
  q.restitution = m.restitution;
  q.friction = m.friction;
  const auto& b = m.linear_coefficients;
  q.b1 = Eigen::Vector2d(b[0], b[1]);
  q.b2 = Eigen::Vector2d(b[2], b[3]);
  q.b3 = b[4];
  q.b4 = Eigen::Vector2d(b[5], b[6]);
  q.b5 = Eigen::Vector2d(b[7], b[8]);
  q.b6 = b[9];
  const std::string err = rebound::validate(q);
  if (!err.empty()) return err;
  *p = q;
  return "";
}

std::string fromMsg(const topspin::RacketCommand& m, sim::ReturnCommandRecord* out) {
  sim::ReturnCommandRecord c;
  c.planned_at = m.header.stamp.toSec();
  c.hit_time = m.hit_time.toSec();
  c.feasible = m.feasible;
  c.racket.normal = Eigen::Vector3d(m.racket_normal.x, m.racket_normal.y, m.racket_normal.z);
  c.racket.velocity = Eigen::Vector3d(m.racket_velocity.x, m.racket_velocity.y, m.racket_velocity.z);
  c.expected = Eigen::Vector2d(m.landing.x, m.landing.y);
  c.covariance << m.landing_covariance[0], m.landing_covariance[1], m.landing_covariance[2],
      m.landing_covariance[3];
  c.plan_time = m.plan_time;
  c.target = Eigen::Vector2d(m.target.x, m.target.y);
  if (c.feasible && (!c.racket.normal.allFinite() || !c.racket.velocity.allFinite() ||
                     std::abs(c.racket.normal.norm() - 1.0) > 1e-3))
    return "a feasible racket command needs a finite unit normal and a finite velocity";
  // The landing, its covariance and the target are scored against the executed return: a
  // non-finite one would become a non-finite figure (found by Fuzz.MessageChecksOfTheConverters).
  if (c.feasible && (!c.expected.allFinite() || !c.covariance.allFinite() ||
                     !c.target.allFinite() || c.covariance(0, 0) < 0.0 ||
                     c.covariance(1, 1) < 0.0))
    return "a feasible racket command needs a finite landing, target and landing_covariance "
           "(variances >= 0)";
  if (!std::isfinite(c.plan_time) || c.plan_time < 0.0)
    return "plan_time is not finite and >= 0";
  *out = c;
  return "";
}

}  // namespace bridge
}  // namespace topspin
