#include "core/subject.h"

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/io.h"

namespace sagitta {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path Write(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("sagitta_subject_" + name + ".yml");
  AtomicWriteFile(p, text);
  return p;
}

std::string ErrorOf(const fs::path& p) {
  try {
    ReadSubjectYaml(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Subject, RoundTripWithSegments) {
  Subject s;
  s.mass_kg = 56.7;
  s.segments["thigh"] = {"trochanter", "condyle", 0.45, 6.85, 0.195, 0.145};
  const fs::path p = fs::temp_directory_path() / "sagitta_subject_rt.yml";
  WriteSubjectYaml(p, s);
  const Subject r = ReadSubjectYaml(p);
  EXPECT_DOUBLE_EQ(r.mass_kg, 56.7);
  ASSERT_EQ(r.segments.count("thigh"), 1u);
  EXPECT_EQ(r.segments.at("thigh").distal, "condyle");
  EXPECT_DOUBLE_EQ(*r.segments.at("thigh").com_from_proximal_m, 0.195);
  EXPECT_FALSE(r.height_m.has_value());
}

TEST(Subject, AcceptsCmAtOrBeyondTheProximalEnd) {
  const Subject s = ReadSubjectYaml(Write("cm", "mass_kg: 56.7\nsegments:\n  hat: {proximal: trochanter, distal: shoulder, com_from_proximal_m: -0.0355}\n  foot: {proximal: malleolus, distal: metatarsal, com_from_proximal_m: 0}\n"));
  EXPECT_DOUBLE_EQ(*s.segments.at("hat").com_from_proximal_m, -0.0355);
  EXPECT_DOUBLE_EQ(*s.segments.at("foot").com_from_proximal_m, 0.0);
}

TEST(Subject, BadFieldsNameFileFieldAndValue) {
  EXPECT_THAT(ErrorOf(Write("neg", "mass_kg: -5\n")), HasSubstr("field 'mass_kg' = -5: must be > 0"));
  EXPECT_THAT(ErrorOf(Write("nan", "mass_kg: heavy\n")), HasSubstr("field 'mass_kg': 'heavy' is not a number"));
  EXPECT_THAT(ErrorOf(Write("none", "height_m: 1.7\n")), HasSubstr("missing field 'mass_kg'"));
  EXPECT_THAT(ErrorOf(Write("seg", "mass_kg: 60\nsegments: {leg: {proximal: condyle, distal: malleolus, mass_kg: 0}}\n")),
              HasSubstr("field 'segments.leg.mass_kg' = 0: must be > 0"));
  EXPECT_THAT(ErrorOf(Write("seg2", "mass_kg: 60\nsegments: {leg: {proximal: condyle}}\n")),
              HasSubstr("missing field 'segments.leg.distal'"));
  EXPECT_THAT(ErrorOf(Write("seg3", "mass_kg: 60\nsegments: {foot: {proximal: ankle, distal: toe, inertia_kgm2: -1}}\n")),
              HasSubstr("field 'segments.foot.inertia_kgm2' = -1: must be >= 0"));
  EXPECT_THAT(ErrorOf("/nonexistent/subject.yml"), HasSubstr("/nonexistent/subject.yml: cannot open file"));
}

}  // namespace
}  // namespace sagitta
