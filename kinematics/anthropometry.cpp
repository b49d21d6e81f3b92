#include "kinematics/anthropometry.h"

#include "core/error.h"

namespace sagitta {

AnthropometricTable ParseAnthropometricTable(std::string_view name) {
  if (name == "winter2009") return AnthropometricTable::kWinter2009;
  if (name == "winter_appendix_a") return AnthropometricTable::kWinterAppendixA;
  throw InputError(Cat("option anthropometry = ", name, ": must be winter2009 or winter_appendix_a"));
}

std::string_view AnthropometricTableName(AnthropometricTable table) {
  return table == AnthropometricTable::kWinter2009 ? "winter2009" : "winter_appendix_a";
}

namespace {

std::map<std::string, SegmentFractions> MakeTable(double leg_mass, double foot_mass) {
  std::map<std::string, SegmentFractions> t;
  // Winter (2009) Table 4.1 (BSP_DempsterWinter.txt): HAT GTR-SJC 0.678 / 0.626 / 0.496, halved
  // in mass for the one-sided ½HAT.
  t["hat"] = {"trochanter", "shoulder", 0.678 / 2.0, 0.626, 0.496};
  // Thigh GTR-KJC 0.100 / 0.433 / 0.323.
  t["thigh"] = {"trochanter", "condyle", 0.100, 0.433, 0.323};
  // Leg KJC-MMAL 0.0465 (0.047 in Appendix A) / 0.433 / 0.302.
  t["leg"] = {"condyle", "malleolus", leg_mass, 0.433, 0.302};
  // Foot LMAL-MT2 0.0145 (0.014 in Appendix A) / 0.500 / 0.475; the CM line is malleolus -> 5th
  // metatarsal as in Winter's Appendix A (foot CM at 0.50 of ankle -> MT5).
  t["foot"] = {"malleolus", "metatarsal", foot_mass, 0.500, 0.475};
  t["far_thigh"] = {"trochanter", "far_condyle", 0.100, 0.433, 0.323};
  t["far_leg"] = {"far_condyle", "far_malleolus", leg_mass, 0.433, 0.302};
  t["far_foot"] = {"far_malleolus", "far_metatarsal", foot_mass, 0.500, 0.475};
  return t;
}

}  // namespace

const std::map<std::string, SegmentFractions>& WinterSegmentTable(AnthropometricTable table) {
  static const std::map<std::string, SegmentFractions> book = MakeTable(0.0465, 0.0145);
  static const std::map<std::string, SegmentFractions> appendix = MakeTable(0.047, 0.014);
  return table == AnthropometricTable::kWinter2009 ? book : appendix;
}

SegmentInertia ScaleSegment(const SegmentFractions& f, double body_mass_kg, double length_m) {
  SegmentInertia s;
  s.mass_kg = f.mass_fraction * body_mass_kg;
  s.com_from_proximal_m = f.com_fraction * length_m;
  const double k = f.gyration_fraction * length_m;
  s.inertia_kgm2 = s.mass_kg * k * k;
  return s;
}

}  // namespace sagitta
