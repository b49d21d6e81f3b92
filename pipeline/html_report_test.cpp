// Figures the report computes: cycle normalisation (linear data: exact), temporal-spatial
// parameters of a constructed walk with known stride, cadence, speed and stance, and the
// missing-Chart.js message.
#include "pipeline/html_report.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "pipeline/pipeline.h"
#include "tracker/tracker.h"

namespace sagitta {
namespace {

TEST(HtmlReport, NormaliseToCycleIsExactOnLinearData) {
  std::vector<double> t, v;
  for (int i = 0; i <= 100; ++i) {
    t.push_back(0.02 * i);
    v.push_back(3.0 - 2.0 * t.back());
  }
  const auto c = NormaliseToCycle(t, v, 0.3, 1.4, 101);
  ASSERT_EQ(c.size(), 101u);
  for (int i = 0; i <= 100; ++i) EXPECT_NEAR(c[static_cast<std::size_t>(i)], 3.0 - 2.0 * (0.3 + 1.1 * i / 100.0), 1e-12);
  v[50] = NAN;  // t = 1.0: the neighbours of 1.0 +- are NaN-bounded
  const auto d = NormaliseToCycle(t, v, 0.3, 1.4, 101);
  EXPECT_TRUE(std::isnan(d[static_cast<std::size_t>(std::lround((1.01 - 0.3) / 1.1 * 100))]));
  const auto e = NormaliseToCycle(t, v, 1.5, 2.5, 11);
  EXPECT_TRUE(std::isnan(e.back()));  // past the data
}

TEST(HtmlReport, GaitParametersOfAConstructedWalk) {
  std::mt19937 rng(std::random_device{}());
  const double speed = std::uniform_real_distribution<double>(0.8, 1.6)(rng);
  const double T = std::uniform_real_distribution<double>(0.9, 1.3)(rng);
  const double stance = std::uniform_real_distribution<double>(0.55, 0.65)(rng);
  KinematicsResult k;
  k.landmarks_m.unit = "m";
  for (int i = 0; i < 400; ++i) k.landmarks_m.time_s.push_back(i / 100.0);
  auto& hx = k.landmarks_m.x[LandmarkIndex(Landmark::kHeel)];
  auto& hy = k.landmarks_m.y[LandmarkIndex(Landmark::kHeel)];
  for (double t : k.landmarks_m.time_s) {
    hx.push_back(speed * t);  // the heel's position at each heel strike advances by speed * T
    hy.push_back(0.05);
  }
  k.time_s = k.landmarks_m.time_s;
  for (int c = 0; c < 2; ++c) {
    KinematicsResult::Cycle cy;
    cy.start_s = 0.4 + c * T;
    cy.end_s = cy.start_s + T;
    k.cycles.push_back(cy);
    k.events.push_back({"heel_strike", "near", "kinematics", cy.start_s, 0});
    k.events.push_back({"toe_off", "near", "kinematics", cy.start_s + stance * T, 0});
  }
  const GaitParameters g = ComputeGaitParameters(k);
  EXPECT_EQ(g.cycles, 2);
  EXPECT_NEAR(g.stride_time_s, T, 1e-12);
  EXPECT_NEAR(g.cadence_steps_per_min, 120.0 / T, 1e-9);
  EXPECT_NEAR(g.stride_length_m, speed * T, 1e-9);
  EXPECT_NEAR(g.speed_mps, speed, 1e-9);
  EXPECT_NEAR(g.stance_percent, 100 * stance, 1e-9);
  EXPECT_TRUE(std::isnan(g.step_length_m));  // no far foot
  EXPECT_THAT(g.notes, ::testing::Contains(::testing::HasSubstr("far foot")));
}

// A clip tracked without the shoulder: the report's warnings say so, and why the tracker asks
// for a review, in its own words.
TEST(HtmlReport, WarningsCarryTheTrackersVerdictReasonsAndWarnings) {
  PipelineReport rep;
  rep.out = std::filesystem::path(::testing::TempDir()) / "report_warnings";
  std::filesystem::create_directories(rep.out / "track");
  {
    std::ofstream(rep.out / "track" / "track.json") << R"({"verdict": "review"})";
  }
  rep.track.landmarks = {false, true, true, true, true, true};
  rep.track.landmarks_not_found[LandmarkIndex(Landmark::kShoulder)] = true;
  rep.track.verdict = TrackVerdict::kReview;
  rep.track.verdict_reasons = {kShoulderNotFound, "heel tracked or filled in 85 % of the frames"};
  const auto w = ReportWarnings(rep, nullptr, dynamics::ForceOptions{});
  // (The reason that is also a tracker warning is listed once, as the warning.)
  EXPECT_THAT(w, ::testing::Contains(::testing::HasSubstr("verdict 'review': heel tracked or filled in 85 %")));
  EXPECT_THAT(w, ::testing::Contains(std::string("Tracking: ") + kShoulderNotFound + "."));
}

TEST(HtmlReport, MissingChartJsIsNamed) {
  HtmlReportOptions o;
  o.chart_js = "/nonexistent/chart.min.js";
  try {
    o.Check();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("/nonexistent/chart.min.js"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("libjs-chart.js"));
  }
}

}  // namespace
}  // namespace sagitta
