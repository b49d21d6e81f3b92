// Placeholder translation unit until the tracker library lands.
