// Placeholder translation unit until the kinematics library lands.
