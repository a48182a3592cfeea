#include "common/perception/pag_kf.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "common/util/check.h"

namespace dtd3::perception {
namespace {

using Matrix2 = Eigen::Matrix2d;
using Gain = Eigen::Matrix<double, 6, 2>;

Eigen::Vector2d ToVector(env::Vec2 v) { return {v.x, v.y}; }

// H P H' for H = [I2 0 0]: the position block.
Matrix2 PositionBlock(const StateMatrix& P) { return P.topLeftCorner<2, 2>(); }

// Clamps the eigenvalues of the symmetric `m` to >= floor.
Matrix2 FloorEigenvalues(const Matrix2& m, double floor) {
  const Matrix2 sym = 0.5 * (m + m.transpose());
  Eigen::SelfAdjointEigenSolver<Matrix2> eig;
  eig.computeDirect(sym);  // closed form for 2 x 2, no allocation
  const Eigen::Vector2d values = eig.eigenvalues().cwiseMax(floor);
  return eig.eigenvectors() * values.asDiagonal() * eig.eigenvectors().transpose();
}

// Scales (x, y) back onto length <= max_len (0 = unbounded).
void ClampLength(double* x, double* y, double max_len) {
  if (max_len <= 0) return;
  const double len = std::hypot(*x, *y);
  if (len > max_len) {
    *x *= max_len / len;
    *y *= max_len / len;
  }
}

}  // namespace

PagKfParams PagKfParams::FromConfig(const config::PagKfConfig& c, const config::EnvConfig& env) {
  PagKfParams p;
  p.dt_s = env.dt_s();
  p.isotropic_r = c.isotropic_r();
  p.max_speed_mps = env.threat().max_speed_mps();
  p.max_accel_mps2 = env.threat().max_accel_mps2();
  p.jerk_psd_m2ps5 = c.jerk_psd_m2ps5();
  p.window = c.window();
  p.r_floor_m2 = c.r_floor_m2();
  p.gate_eta = c.gate_eta();
  p.initial_r_m2 = c.initial_r_m2();
  p.initial_pos_var_m2 = c.initial_pos_var_m2();
  p.initial_vel_var_m2ps2 = c.initial_vel_var_m2ps2();
  p.initial_acc_var_m2ps4 = c.initial_acc_var_m2ps4();
  return p;
}

double StateEstimate::position_std_m() const { return std::sqrt(0.5 * (P(0, 0) + P(1, 1))); }

UpdateInfo GatedUpdate(env::Vec2 z, const Matrix2& r, double gate_eta, StateEstimate* e) {
  UpdateInfo info;
  const Eigen::Vector2d y = ToVector(z) - e->x.head<2>();
  const Matrix2 S = PositionBlock(e->P) + r;
  const Matrix2 S_inv = S.inverse();  // closed form for 2 x 2
  info.innovation = {y(0), y(1)};
  info.d2 = y.dot(S_inv * y);
  if (gate_eta > 0.0 && info.d2 > gate_eta) info.gamma = gate_eta / info.d2;
  // P H' is the first two columns of P.
  const Gain K = info.gamma * (e->P.leftCols<2>() * S_inv);
  e->x += K * y;
  // Joseph form with A = I - K H: A P A' + K R K'.
  StateMatrix A = StateMatrix::Identity();
  A.leftCols<2>() -= K;
  const StateMatrix P = A * e->P * A.transpose() + K * r * K.transpose();
  e->P = 0.5 * (P + P.transpose());
  return info;
}

PagKalmanFilter::PagKalmanFilter(const PagKfParams& params) : p_(params) {
  DTD3_CHECK(std::isfinite(p_.dt_s) && p_.dt_s > 0) << "dt_s " << p_.dt_s;
  DTD3_CHECK(std::isfinite(p_.jerk_psd_m2ps5) && p_.jerk_psd_m2ps5 > 0) << "jerk_psd_m2ps5 " << p_.jerk_psd_m2ps5;
  DTD3_CHECK(p_.window >= 2 && p_.window <= PagKfParams::kMaxWindow) << "window " << p_.window;
  DTD3_CHECK(std::isfinite(p_.r_floor_m2) && p_.r_floor_m2 > 0) << "r_floor_m2 " << p_.r_floor_m2;
  DTD3_CHECK(std::isfinite(p_.gate_eta) && p_.gate_eta > 0) << "gate_eta " << p_.gate_eta;
  DTD3_CHECK(std::isfinite(p_.initial_r_m2) && p_.initial_r_m2 >= p_.r_floor_m2)
      << "initial_r_m2 " << p_.initial_r_m2 << " below r_floor_m2 " << p_.r_floor_m2;
  DTD3_CHECK(p_.initial_pos_var_m2 > 0 && p_.initial_vel_var_m2ps2 > 0 && p_.initial_acc_var_m2ps4 > 0)
      << "initial variances must be > 0";
  const double dt = p_.dt_s, q = p_.jerk_psd_m2ps5;
  const double f[3][3] = {{1, dt, 0.5 * dt * dt}, {0, 1, dt}, {0, 0, 1}};
  const double dt2 = dt * dt, dt3 = dt2 * dt;
  const double qb[3][3] = {
      {dt3 * dt2 / 20, dt2 * dt2 / 8, dt3 / 6}, {dt2 * dt2 / 8, dt3 / 3, dt2 / 2}, {dt3 / 6, dt2 / 2, dt}};
  F_.setZero();
  Q_.setZero();
  // State order [px, py, vx, vy, ax, ay]: derivative order i of axis a sits at 2 i + a.
  for (int a = 0; a < 2; ++a) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        F_(2 * i + a, 2 * j + a) = f[i][j];
        Q_(2 * i + a, 2 * j + a) = q * qb[i][j];
      }
    }
  }
  DTD3_CHECK(p_.max_speed_mps >= 0 && p_.max_accel_mps2 >= 0) << "negative physical limits";
  window_.fill(Matrix2::Zero());
  window_sum_.setZero();
}

void PagKalmanFilter::Start(env::Vec2 z) {
  est_.x.setZero();
  est_.x(0) = z.x;
  est_.x(1) = z.y;
  est_.P.setZero();
  est_.P.diagonal() << p_.initial_pos_var_m2, p_.initial_pos_var_m2, p_.initial_vel_var_m2ps2, p_.initial_vel_var_m2ps2,
      p_.initial_acc_var_m2ps4, p_.initial_acc_var_m2ps4;
  const Matrix2 virtual_cov = p_.initial_r_m2 * Matrix2::Identity() + PositionBlock(est_.P);
  for (int i = 0; i < p_.window; ++i) window_[i] = virtual_cov;
  window_sum_ = p_.window * virtual_cov;
  window_next_ = 0;
  started_ = true;
  updates_ = 0;
  gated_in_row_ = 0;
}

void PagKalmanFilter::Predict() {
  DTD3_CHECK(started_) << "Predict before Start";
  est_.x = F_ * est_.x;
  est_.P = F_ * est_.P * F_.transpose() + Q_;
}

Matrix2 PagKalmanFilter::measurement_covariance() const {
  if (!p_.adaptive_r) return p_.initial_r_m2 * Matrix2::Identity();
  const Matrix2 c = window_sum_ / p_.window;
  const Matrix2 hph = PositionBlock(est_.P);
  if (p_.isotropic_r) {
    const double r = 0.5 * (c.trace() - hph.trace());
    return std::max(r, p_.r_floor_m2) * Matrix2::Identity();
  }
  return FloorEigenvalues(c - hph, p_.r_floor_m2);
}

UpdateInfo PagKalmanFilter::Update(env::Vec2 z) {
  DTD3_CHECK(started_) << "Update before Start";
  const UpdateInfo info = GatedUpdate(z, measurement_covariance(), p_.gate ? p_.gate_eta : 0.0, &est_);
  ClampLength(&est_.x(2), &est_.x(3), p_.max_speed_mps);
  ClampLength(&est_.x(4), &est_.x(5), p_.max_accel_mps2);
  const Eigen::Vector2d y = ToVector(info.innovation);
  window_[window_next_] = (p_.gated_window ? info.gamma : 1.0) * (y * y.transpose());
  window_next_ = (window_next_ + 1) % p_.window;
  window_sum_.setZero();  // re-summed, not updated, so rounding cannot drift
  for (int i = 0; i < p_.window; ++i) window_sum_ += window_[i];
  ++updates_;
  if (info.gated() && gated_in_row_ == updates_ - 1) ++gated_in_row_;
  if (updates_ == PagKfParams::kConfirmUpdates && gated_in_row_ == updates_) Start(z);
  return info;
}

StateEstimate PagKalmanFilter::PredictAhead(int steps) const {
  DTD3_CHECK(started_ && steps >= 0) << "PredictAhead(" << steps << ")";
  StateEstimate e = est_;
  for (int i = 0; i < steps; ++i) {
    e.x = F_ * e.x;
    e.P = F_ * e.P * F_.transpose() + Q_;
  }
  return e;
}

UpdateInfo PagKalmanFilter::PseudoUpdate(env::Vec2 z, const Matrix2& r, StateEstimate* estimate) const {
  return GatedUpdate(z, r, p_.gate ? p_.gate_eta : 0.0, estimate);
}

}  // namespace dtd3::perception
