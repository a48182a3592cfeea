// PagKalmanFilter: the paper's PAG-KF for one dynamic-obstacle track
// (docs/PERCEPTION.md): a constant-acceleration Kalman filter whose
// measurement noise R is estimated from a window of recent innovations and
// whose gain is shrunk by a Mahalanobis gate when a report looks anomalous.
//
// State x = [px, py, vx, vy, ax, ay] (m, m/s, m/s^2), covariance P (6 x 6).
// Measurement z = H x + v, H = [I2 0 0] (reported position, m).
//
// Predict (step dt):
//   x <- F x,  P <- F P F' + Q,  F = blockwise [[1, dt, dt^2/2], [0, 1, dt], [0, 0, 1]] per axis;
//   Q = q [[dt^5/20, dt^4/8, dt^3/6], [dt^4/8, dt^3/3, dt^2/2], [dt^3/6, dt^2/2, dt]] per axis,
//   the exact discretisation of a continuous white jerk of spectral density
//   q (jerk_psd_m2ps5), the axes independent.
//
// Update with a report z (after Predict):
//   y = z - H x,            innovation
//   R = adaptive measurement covariance (below),
//   S = H P H' + R,  d^2 = y' S^-1 y,
//   gamma = eta / d^2 if d^2 > eta else 1            (the gate),
//   K = gamma P H' S^-1,  x <- x + K y,
//   P <- (I - K H) P (I - K H)' + K R K'             (Joseph form: valid, and
//                                                     positive definite, for
//                                                     the shrunk gain too),
//   then the physical prior: the velocity and acceleration estimates are
//   scaled back onto |v| <= max_speed_mps and |a| <= max_accel_mps2 (the
//   threats' limits; the mean only, P is left as it is).
//
// Adaptive R (the innovation-covariance estimate, Mehra / Mohamed-Schwarz):
//   C = (1/N) sum_{j = t-N}^{t-1} gamma_j y_j y_j'
//   the mean outer product of the innovations of the N = window updates
//   before this one (uncentred: a biased innovation is noise to the filter),
//   each shrunk by its own gate coefficient gamma_j, so a gated report
//   counts as an innovation of Mahalanobis size eta, not its full size (one
//   10 m outlier would otherwise inflate R for N steps). The price: after a
//   jump of the noise level R grows by at most about eta / 2 per window
//   instead of following at once (gated_window = false enters raw
//   innovations; docs/PERCEPTION.md measures both); then
//   isotropic_r (default): R = max(r_floor, (tr C - tr H P H') / 2) I
//   full:                  R = floor(C - H P H'), each eigenvalue of the
//                          symmetric 2 x 2 matrix clamped to >= r_floor
//   with P the predicted covariance of this update; either way R, and S,
//   stay positive definite. The sensor's noise is isotropic, and the
//   isotropic estimate pools both axes (2N samples instead of N per
//   eigenvalue), which is far less noisy with N = 10 (docs/PERCEPTION.md). A new track's window starts full of N
//   virtual innovations of covariance initial_r_m2 I + H P0 H' (P0 its initial covariance), so R starts at initial_r_m2
//   I; real innovations replace the virtual ones one by one.
// With adaptation off R stays initial_r_m2 I; with the gate off gamma = 1.
//
// Track confirmation: when the first kConfirmUpdates updates after Start are
// all gated, the first report was the outlier (the later ones agree with
// each other, not with it); the track restarts at the latest report.
//
// A missed observation is a Predict without an Update; R and the window are
// unchanged. PredictAhead propagates a copy h steps (prediction for fusion),
// and PseudoUpdate applies one gated update with a given R to such a copy
// (paper eq. 11), both leaving the filter itself unchanged.
//
// Not thread-safe; cheap to copy (fixed-size members only, no heap). Every
// call is O(1) (a few hundred multiply-adds; PredictAhead O(h)) and never
// allocates. Parameters are checked at construction (a broken parameter set
// is a programming error: configurations are validated by config::Validate).
#ifndef DTD3_COMMON_PERCEPTION_PAG_KF_H_
#define DTD3_COMMON_PERCEPTION_PAG_KF_H_

#include <Eigen/Core>
#include <array>

#include "common/env/types.h"
#include "idl/config.pb.h"

namespace dtd3::perception {

using StateVector = Eigen::Matrix<double, 6, 1>;
using StateMatrix = Eigen::Matrix<double, 6, 6>;

struct PagKfParams {
  double dt_s = 0.5;
  double jerk_psd_m2ps5 = 0.05;  // q of Q, per axis
  int window = 10;               // N, in [2, kMaxWindow]
  double r_floor_m2 = 0.04;      // smallest eigenvalue of the adapted R
  double gate_eta = 9.21;        // chi-square 2 dof, 99 %
  double initial_r_m2 = 0.25;
  double initial_pos_var_m2 = 1.0;
  double initial_vel_var_m2ps2 = 1.0;
  double initial_acc_var_m2ps4 = 0.5;
  bool isotropic_r = true;
  // Innovations enter the window shrunk by their gamma (below); false = raw.
  bool gated_window = true;
  double max_speed_mps = 0.0;   // physical prior; 0 = unbounded
  double max_accel_mps2 = 0.0;  // physical prior; 0 = unbounded
  // Ablation and test switches (not in the configuration: the paper's
  // filter has both on).
  bool adaptive_r = true;
  bool gate = true;

  static constexpr int kMaxWindow = 64;
  static constexpr int kConfirmUpdates = 2;

  // The filter of `perception` for the arena `env` (dt, threat limits).
  static PagKfParams FromConfig(const config::PagKfConfig& perception, const config::EnvConfig& env);
};

// A Gaussian over the state: a filter's estimate or a propagated copy of it.
struct StateEstimate {
  StateVector x = StateVector::Zero();
  StateMatrix P = StateMatrix::Identity();

  env::Vec2 position() const { return {x(0), x(1)}; }
  env::Vec2 velocity() const { return {x(2), x(3)}; }
  env::Vec2 acceleration() const { return {x(4), x(5)}; }
  // sqrt(trace of the position block / 2): per-axis RMS position std (m).
  double position_std_m() const;
};

// What one (pseudo-)measurement update did.
struct UpdateInfo {
  env::Vec2 innovation;  // y (m)
  double d2 = 0.0;       // Mahalanobis distance squared
  double gamma = 1.0;    // gain scale (1 = not gated)
  bool gated() const { return gamma < 1.0; }
};

class PagKalmanFilter {
 public:
  explicit PagKalmanFilter(const PagKfParams& params = {});

  // Starts the track at its first report `z` (m), at rest, with the initial
  // covariances; the innovation window restarts (see the header comment).
  void Start(env::Vec2 z);

  // Advances the estimate one step dt (also the whole step of a missed
  // observation). Check failure before Start.
  void Predict();

  // Gated, adaptive update with report `z` (m); call after Predict.
  UpdateInfo Update(env::Vec2 z);

  // The estimate propagated `steps` >= 0 steps ahead; the filter is unchanged.
  StateEstimate PredictAhead(int steps) const;

  // One gated update of `estimate` with pseudo-measurement `z` of covariance
  // `r` (positive definite), gate threshold and switch as this filter's.
  UpdateInfo PseudoUpdate(env::Vec2 z, const Eigen::Matrix2d& r, StateEstimate* estimate) const;

  bool started() const { return started_; }
  const StateEstimate& estimate() const { return est_; }
  env::Vec2 position() const { return est_.position(); }
  env::Vec2 velocity() const { return est_.velocity(); }
  env::Vec2 acceleration() const { return est_.acceleration(); }
  // R the next Update will use, computed for the current P (after Predict:
  // exactly the R of that Update).
  Eigen::Matrix2d measurement_covariance() const;
  const PagKfParams& params() const { return p_; }

 private:
  PagKfParams p_;
  StateMatrix F_;
  StateMatrix Q_;
  StateEstimate est_;
  std::array<Eigen::Matrix2d, PagKfParams::kMaxWindow> window_;  // gamma y y' ring, N used
  Eigen::Matrix2d window_sum_;                                   // sum of the ring, recomputed when it moves
  int window_next_ = 0;                                          // ring slot the next innovation replaces
  bool started_ = false;
  int updates_ = 0;       // since Start
  int gated_in_row_ = 0;  // gated updates since Start, while all were gated
};

// The gated update shared by Update and PseudoUpdate: `r` is the
// measurement covariance, `gate_eta` <= 0 disables the gate.
UpdateInfo GatedUpdate(env::Vec2 z, const Eigen::Matrix2d& r, double gate_eta, StateEstimate* estimate);

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_PAG_KF_H_
