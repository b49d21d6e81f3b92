// Placeholder translation unit until the calibration library lands.
