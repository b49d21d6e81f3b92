// Placeholder translation unit until the dynamics library lands.
