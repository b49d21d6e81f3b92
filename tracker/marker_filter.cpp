#include "tracker/marker_filter.h"

#include "core/error.h"

namespace sagitta {

void MarkerFilter::Init(const cv::Point2d& p, double t, double accel_psd,
                        double measurement_sigma, double velocity_sigma) {
  kf_.init(4, 2, 0, CV_64F);
  kf_.statePost = (cv::Mat_<double>(4, 1) << p.x, p.y, 0.0, 0.0);
  kf_.errorCovPost = cv::Mat::zeros(4, 4, CV_64F);
  kf_.errorCovPost.at<double>(0, 0) = kf_.errorCovPost.at<double>(1, 1) =
      measurement_sigma * measurement_sigma;
  kf_.errorCovPost.at<double>(2, 2) = kf_.errorCovPost.at<double>(3, 3) =
      velocity_sigma * velocity_sigma;
  kf_.measurementMatrix = (cv::Mat_<double>(2, 4) << 1, 0, 0, 0, 0, 1, 0, 0);
  meas_var_ = measurement_sigma * measurement_sigma;
  kf_.measurementNoiseCov = cv::Mat::eye(2, 2, CV_64F) * meas_var_;
  accel_psd_ = accel_psd;
  t_ = t;
  kf_.statePre = kf_.statePost.clone();
  kf_.errorCovPre = kf_.errorCovPost.clone();
}

void MarkerFilter::SetVelocity(const cv::Point2d& v) {
  kf_.statePost.at<double>(2) = v.x;
  kf_.statePost.at<double>(3) = v.y;
}

cv::Point2d MarkerFilter::Predict(double t) {
  const double dt = t - t_;
  SAGITTA_CHECK(dt > 0.0, "MarkerFilter::Predict needs increasing time, dt = ", dt);
  kf_.transitionMatrix = (cv::Mat_<double>(4, 4) << 1, 0, dt, 0, 0, 1, 0, dt, 0, 0, 1, 0, 0, 0, 0, 1);
  const double q = accel_psd_;
  const double a = q * dt * dt * dt / 3.0, b = q * dt * dt / 2.0, c = q * dt;
  kf_.processNoiseCov = (cv::Mat_<double>(4, 4) << a, 0, b, 0, 0, a, 0, b, b, 0, c, 0, 0, b, 0, c);
  kf_.predict();
  // Without a correction the prediction must become the posterior (coasting through a gap).
  kf_.statePre.copyTo(kf_.statePost);
  kf_.errorCovPre.copyTo(kf_.errorCovPost);
  t_ = t;
  return {kf_.statePre.at<double>(0), kf_.statePre.at<double>(1)};
}

cv::Matx22d MarkerFilter::InnovationCovariance() const {
  const cv::Mat& P = kf_.errorCovPre;
  return {P.at<double>(0, 0) + meas_var_, P.at<double>(0, 1), P.at<double>(1, 0),
          P.at<double>(1, 1) + meas_var_};
}

double MarkerFilter::Mahalanobis2(const cv::Point2d& z) const {
  const cv::Matx22d S = InnovationCovariance();
  const cv::Vec2d d(z.x - kf_.statePre.at<double>(0), z.y - kf_.statePre.at<double>(1));
  const cv::Vec2d s = S.inv() * d;
  return d.dot(s);
}

void MarkerFilter::Correct(const cv::Point2d& z) {
  kf_.correct((cv::Mat_<double>(2, 1) << z.x, z.y));
}

cv::Point2d MarkerFilter::position() const {
  return {kf_.statePost.at<double>(0), kf_.statePost.at<double>(1)};
}
cv::Point2d MarkerFilter::velocity() const {
  return {kf_.statePost.at<double>(2), kf_.statePost.at<double>(3)};
}

}  // namespace sagitta
