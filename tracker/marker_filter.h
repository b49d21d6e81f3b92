// Constant-velocity Kalman filter of one marker's image position (cv::KalmanFilter), with the
// time step taken from the frames' timestamps. State (x, y, vx, vy) in px and px/s; the process
// noise is white acceleration of spectral density `accel_psd` (px^2/s^3).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>

namespace sagitta {

class MarkerFilter {
 public:
  MarkerFilter() = default;
  // Starts at `p` (px) at time `t` (s) with an unknown velocity of spread `velocity_sigma` px/s.
  void Init(const cv::Point2d& p, double t, double accel_psd, double measurement_sigma,
            double velocity_sigma);
  // Initialises the velocity too (e.g. from two labelled frames).
  void SetVelocity(const cv::Point2d& v);
  // Predicts to time `t` (> the last time). Returns the predicted position.
  cv::Point2d Predict(double t);
  // Innovation covariance of the last prediction (2 x 2, px^2).
  cv::Matx22d InnovationCovariance() const;
  // Squared Mahalanobis distance of `z` from the last prediction.
  double Mahalanobis2(const cv::Point2d& z) const;
  void Correct(const cv::Point2d& z);

  cv::Point2d position() const;
  cv::Point2d velocity() const;
  double time() const { return t_; }

 private:
  cv::KalmanFilter kf_;
  double t_ = 0.0;
  double accel_psd_ = 0.0;
  double meas_var_ = 0.0;
};

}  // namespace sagitta
