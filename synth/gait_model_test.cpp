// The periodic gait model against Winter's raw Table A.1 and his published figures.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/csv.h"
#include "synth/gait_model.h"

namespace sagitta::synth {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(GaitModel, FitsWinterRawMarkersWithinDigitisingNoise) {
  const GaitModel model;
  // Winter's A.2 (filtered) differs from A.1 by 2-3 mm rms per coordinate (README_upstream.txt);
  // a smooth periodic fit over 1.5 strides should stay within twice that.
  for (int m = 0; m < kNumWinterMarkers; ++m) {
    EXPECT_LT(model.FitRms(static_cast<WinterMarker>(m)), 0.008) << kWinterMarkerNames[m];
    EXPECT_GT(model.FitRms(static_cast<WinterMarker>(m)), 0.0005) << kWinterMarkerNames[m] << " (not interpolating)";
  }
}

TEST(GaitModel, PeriodAndSpeedAreWinters) {
  const GaitModel model;
  EXPECT_NEAR(model.period_s(), 69 * 1.501 / 105, 1e-12);
  // Hip (trochanter) progression from frame 1 to 70: (185.67 - 44.94) cm over 69 dt.
  EXPECT_NEAR(model.speed_mps(), 1.4073 / model.period_s(), 0.02);
}

TEST(GaitModel, IsPeriodicWithProgression) {
  const GaitModel model;
  const double T = model.period_s(), v = model.speed_mps();
  for (int m = 0; m < kNumWinterMarkers; ++m) {
    for (double tau : {0.0, 0.1234, 0.77}) {
      const Eigen::Vector2d a = model.Position(static_cast<WinterMarker>(m), tau);
      const Eigen::Vector2d b = model.Position(static_cast<WinterMarker>(m), tau + 3 * T);
      EXPECT_NEAR(b.x() - a.x(), 3 * v * T, 1e-9);
      EXPECT_NEAR(b.y(), a.y(), 1e-9);
    }
  }
}

TEST(GaitModel, SegmentLengthsKeepSkinMarkerVariation) {
  const GaitModel model;
  std::vector<double> thigh, leg;
  for (int i = 0; i < 200; ++i) {
    const double tau = model.period_s() * i / 200.0;
    thigh.push_back((model.Position(WinterMarker::kHip, tau) - model.Position(WinterMarker::kKnee, tau)).norm());
    leg.push_back((model.Position(WinterMarker::kKnee, tau) - model.Position(WinterMarker::kAnkle, tau)).norm());
  }
  // Medians seen in Winter's filtered data (README_upstream.txt): hip-knee 0.314 m, knee-ankle 0.421 m.
  EXPECT_NEAR(Median(thigh), 0.314, 0.005);
  EXPECT_NEAR(Median(leg), 0.421, 0.005);
  // Not rigid: the length ranges over the stride are those of Winter's own filtered markers
  // (Table A.2), within a factor 1.5.
  CsvReadOptions read;
  read.text_suffixes = {"state"};
  const TimeSeries a2 =
      ReadTimeSeriesCsv(std::string(SAGITTA_TESTDATA_DIR) + "/winter/winter_A2_filtered_marker_kinematics.flat.csv", read);
  auto range = [](const std::vector<double>& v) {
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return *hi - *lo;
  };
  auto a2_length = [&](const std::string& p, const std::string& d) {
    std::vector<double> v;
    for (std::size_t r = 0; r < a2.rows(); ++r) {
      v.push_back(std::hypot(a2.Column(p + "_x_m")[r] - a2.Column(d + "_x_m")[r],
                             a2.Column(p + "_y_m")[r] - a2.Column(d + "_y_m")[r]));
    }
    return v;
  };
  const double a2_thigh = range(a2_length("hip_greater_trochanter", "knee_lat_femoral_epicondyle"));
  const double a2_leg = range(a2_length("knee_lat_femoral_epicondyle", "ankle_lat_malleolus"));
  EXPECT_GT(a2_thigh, 0.005);  // 8.0 mm in A.2
  EXPECT_GT(a2_leg, 0.030);    // 35.4 mm in A.2
  EXPECT_GT(range(thigh), a2_thigh / 1.5);
  EXPECT_LT(range(thigh), a2_thigh * 1.5);
  EXPECT_GT(range(leg), a2_leg / 1.5);
  EXPECT_LT(range(leg), a2_leg * 1.5);
}

TEST(GaitModel, HeelContactIsOnTheGroundAndToeOffAtTheToe) {
  const GaitModel model;
  // Heel marker is lowest near heel contact; the toe is lowest around toe-off (tau = 0).
  const double heel_hc = model.Position(WinterMarker::kHeel, model.heel_contact_s()).y();
  const double heel_swing = model.Position(WinterMarker::kHeel, 0.1).y();
  EXPECT_LT(heel_hc, 0.05);
  EXPECT_GT(heel_swing, heel_hc + 0.05);
  EXPECT_LT(model.Position(WinterMarker::kToe, 0.0).y(), 0.06);
}

TEST(GaitModel, RejectsBadHarmonics) {
  GaitModelOptions o;
  o.harmonics = 0;
  EXPECT_ANY_THROW(o.Check());
}

}  // namespace
}  // namespace sagitta::synth
