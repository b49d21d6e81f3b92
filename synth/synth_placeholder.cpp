// Placeholder translation unit until the synth library lands.
