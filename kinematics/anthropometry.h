// Body-segment parameters of the sagittal model: Winter's anthropometric table scaled by body
// mass and segment length, or explicit per-segment values from the subject file.
//
// Sources (documented per number in docs/kinematics.md):
//   Winter, "Biomechanics and Motor Control of Human Movement", 4th ed. (2009), Table 4.1, as
//   transcribed in testdata/winter/BSP_DempsterWinter.txt (BMClab/BMC):
//     segment  definition (proximal -> distal)   mass/M   CM from proximal /L   radius of gyration about CM /L
//     HAT      greater trochanter -> glenohumeral 0.678    0.626                 0.496
//     thigh    greater trochanter -> knee centre  0.100    0.433                 0.323
//     leg      knee centre -> medial malleolus    0.0465   0.433                 0.302
//     foot     lateral malleolus -> 2nd metatarsal 0.0145  0.500                 0.475
//   ½HAT (the trunk of a one-sided sagittal model) carries half the HAT mass, 0.339 M, with the
//   HAT's CM and radius-of-gyration fractions.
//   Winter's Appendix A tables themselves were computed with leg 0.047 M and foot 0.014 M
//   (testdata/winter/README_upstream.txt: least-squares fits of A.3/A.5/A.6); kWinterAppendixA
//   selects those two fractions so that results reproduce the appendix.
//
// Landmarks: sagitta's tracked points stand in for Winter's joint centres: trochanter (greater
// trochanter), shoulder (glenohumeral), condyle (knee), malleolus (ankle), metatarsal (5th
// metatarsal head; Winter's appendix foot CM lies at 0.5 of ankle -> MT5).
#pragma once

#include <map>
#include <string>
#include <string_view>

namespace sagitta {

enum class AnthropometricTable {
  kWinter2009,        // Winter Table 4.1: leg 0.0465, foot 0.0145 (default)
  kWinterAppendixA,   // the fractions Winter's Appendix A tables use: leg 0.047, foot 0.014
};

// Parses "winter2009" | "winter_appendix_a"; InputError naming the option otherwise.
AnthropometricTable ParseAnthropometricTable(std::string_view name);
std::string_view AnthropometricTableName(AnthropometricTable table);

// One row of the table: fractions of body mass and of segment length.
struct SegmentFractions {
  std::string proximal;        // landmark at the proximal end of the CM line
  std::string distal;          // landmark at the distal end
  double mass_fraction;        // of body mass
  double com_fraction;         // CM distance from proximal / segment length
  double gyration_fraction;    // radius of gyration about the CM / segment length
};

// Rows for the segments hat (½HAT), thigh, leg, foot (and the same for far_thigh, far_leg,
// far_foot with far_* landmark names).
const std::map<std::string, SegmentFractions>& WinterSegmentTable(AnthropometricTable table);

// Scaled parameters of one segment (SI).
struct SegmentInertia {
  double mass_kg;
  double com_from_proximal_m;
  double inertia_kgm2;  // about the CM, sagittal axis: m (k L)^2
};
SegmentInertia ScaleSegment(const SegmentFractions& f, double body_mass_kg, double length_m);

}  // namespace sagitta
