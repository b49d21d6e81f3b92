// Winter (2009) Appendix A tables compiled into the library (testdata/winter/, see its README.md
// for provenance). The text is the flat CSV verbatim: one header line of snake_case names.
#pragma once

namespace sagitta::synth {

// Table A.1: raw marker coordinates, cm; frame,time_s,ribcage_x_cm,... (106 frames, ~69.95 Hz).
const char* WinterTableA1Csv();
// Table A.5: reaction forces, COP and moments; foot_ground_Rx_N, foot_ground_Ry_N,
// foot_ground_copx_m are the force-plate ground reaction on the right foot.
const char* WinterTableA5Csv();

}  // namespace sagitta::synth
