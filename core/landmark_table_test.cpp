#include "core/landmark_table.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/csv.h"
#include "core/error.h"

namespace sagitta {
namespace {

using ::testing::HasSubstr;

TEST(LandmarkTable, ReadsPresentLandmarksAndRoundTrips) {
  const std::string text =
      "frame,time_s,heel_x_px,heel_y_px,heel_status,condyle_x_px,condyle_y_px\n"
      "0,0,10,20,tracked,30,40\n1,0.04,,,lost,31,41\n";
  CsvReadOptions opt;
  opt.require_frame = true;
  const LandmarkTable t = LandmarkTableFromTimeSeries(ParseTimeSeriesCsv(text, "l.csv", opt), "l.csv");
  EXPECT_EQ(t.unit, "px");
  EXPECT_TRUE(t.Present(Landmark::kHeel));
  EXPECT_TRUE(t.Present(Landmark::kCondyle));
  EXPECT_FALSE(t.Present(Landmark::kShoulder));
  EXPECT_DOUBLE_EQ(t.y[LandmarkIndex(Landmark::kCondyle)][1], 41.0);
  EXPECT_TRUE(std::isnan(t.x[LandmarkIndex(Landmark::kHeel)][1]));
  const TimeSeries back = LandmarkTableToTimeSeries(t);
  EXPECT_EQ(back.ColumnNames(),
            (std::vector<std::string>{"condyle_x_px", "condyle_y_px", "heel_x_px", "heel_y_px"}));
}

TEST(LandmarkTable, RejectsMixedUnitsAndHalfLandmarks) {
  auto err = [](const std::string& text) {
    try {
      LandmarkTableFromTimeSeries(ParseTimeSeriesCsv(text, "l.csv"), "l.csv");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_THAT(err("frame,time_s,heel_x_px,heel_y_px,condyle_x_m,condyle_y_m\n0,0,1,2,3,4\n"),
              HasSubstr("is in px but other landmarks are in m"));
  EXPECT_THAT(err("frame,time_s,heel_x_px\n0,0,1\n"), HasSubstr("'heel_x_px' without 'heel_y_px'"));
  EXPECT_THAT(err("frame,time_s,foo\n0,0,1\n"), HasSubstr("no landmark columns"));
  EXPECT_THAT(err("time_s,heel_x_px,heel_y_px\n0,1,2\n"), HasSubstr("missing required column 'frame'"));
}

}  // namespace
}  // namespace sagitta
